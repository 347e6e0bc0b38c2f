#pragma once
// OpenCL objects: owning handles for contexts, queues, programs, kernels and buffers, and the
// one place they are created, so that every failure names the call and the cause. Only host/cl/
// calls clCreate* and clRelease*; everything above goes through these helpers.
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <cstddef>
#include <utility>

#include "core/error.h"

namespace bc {

class ClRuntime;

const char* cl_error_name(cl_int code);

// Throws bc::Error naming the OpenCL call and the error code by name.
void cl_check(cl_int code, const char* call);

// Releases an OpenCL object on scope exit; movable, not copyable.
template <typename T, cl_int (*Retain)(T), cl_int (*Release)(T)>
struct ClHandle {
  T h = nullptr;
  ClHandle() = default;
  explicit ClHandle(T handle) : h(handle) {}
  ClHandle(ClHandle&& o) noexcept : h(std::exchange(o.h, nullptr)) {}
  ClHandle& operator=(ClHandle&& o) noexcept
  {
    if (this != &o) {
      reset();
      h = std::exchange(o.h, nullptr);
    }
    return *this;
  }
  ClHandle(const ClHandle&) = delete;
  ClHandle& operator=(const ClHandle&) = delete;
  ~ClHandle() { reset(); }
  void reset()
  {
    if (h) Release(h);
    h = nullptr;
  }
  // A handle of its own on an object someone else holds (one more reference).
  static ClHandle shared(T handle)
  {
    if (handle) Retain(handle);
    return ClHandle(handle);
  }
};
using ClContext = ClHandle<cl_context, clRetainContext, clReleaseContext>;
using ClQueue = ClHandle<cl_command_queue, clRetainCommandQueue, clReleaseCommandQueue>;
using ClProgram = ClHandle<cl_program, clRetainProgram, clReleaseProgram>;
using ClKernel = ClHandle<cl_kernel, clRetainKernel, clReleaseKernel>;
using ClBuffer = ClHandle<cl_mem, clRetainMemObject, clReleaseMemObject>;  // images too

// Creates a device buffer: with data, a copy of it (read-only unless read_write); without, an
// output buffer (write-only, or read-write when the device both writes and reads it). Before
// clCreateBuffer the size is checked against CL_DEVICE_MAX_MEM_ALLOC_SIZE, and `total` (this
// job's buffers so far: a frame, a grid, a simulation) against CL_DEVICE_GLOBAL_MEM_SIZE; a
// failure names `what`, the limit and `setting` (what to change). An empty buffer is made
// 32 bytes: a kernel argument needs a valid buffer.
// BLOBCAST_FAULT_INJECT is read here and only here (tests, docs/reliability.md): "alloc"
// makes clCreateBuffer itself fail; "max-alloc=BYTES", "global-mem=BYTES" lower the limits
// the checks use; several are separated by commas.
void make_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                 size_t& total, bool read_write = false);

// A read-only buffer of `data` as make_buffer makes it, except that on a device sharing the
// host's memory (a CPU) it wraps `data` in place (CL_MEM_USE_HOST_PTR) where `data` is aligned
// as the device needs (CL_DEVICE_MEM_BASE_ADDR_ALIGN; core/page_aligned.h): no copy, which for
// a frame's tile lists was 15-18 ms of a 10^5-node render on PoCL and Intel's runtime alike.
// `data` must outlive the buffer and stay unchanged while commands that read it may run.
// Returns true where it wrapped.
bool make_wrapping_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what,
                          const char* setting, size_t& total);

// An output buffer as make_buffer(..., nullptr, ..., read_write = true) makes it, except that on a
// device sharing the host's memory it is `host` itself where that is aligned as
// make_wrapping_buffer needs: the device's results land in `host` (12.6 MB of pixel results at
// 512^2 that are then neither allocated by the driver nor copied back). `host` (null: never
// wrapped) must hold `bytes` and outlive the buffer; read it after read_wrapped_output. Returns
// true where it wrapped; else the buffer is the device's own and `host` is left alone.
bool make_wrapping_output_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, void* host, const char* what,
                                 const char* setting, size_t& total);
// Waits for the commands before it and makes the device's writes to a wrapped output buffer
// visible in its host array (a blocking map, which on a CPU device copies nothing, and unmap).
void read_wrapped_output(ClRuntime& rt, cl_mem buf, size_t bytes, void* host, const char* what);

ClKernel make_kernel(cl_program program, const char* name);

// The OpenCL image that shares a GL texture's storage (cl_khr_gl_sharing; the context must
// be shared with the GL context). `target` and `texture` are a GLenum and a GLuint.
ClBuffer make_image_from_gl_texture(ClRuntime& rt, cl_mem_flags flags, cl_uint target, cl_uint texture);

template <typename T>
inline constexpr bool is_cl_handle = false;
template <typename T, cl_int (*Retain)(T), cl_int (*Release)(T)>
inline constexpr bool is_cl_handle<ClHandle<T, Retain, Release>> = true;

template <typename T>
void set_arg(cl_kernel k, cl_uint index, const T& value)
{
  static_assert(!is_cl_handle<T>, "pass handle.h, not the owning handle");
  cl_check(clSetKernelArg(k, index, sizeof(T), &value), "clSetKernelArg");
}

// Sets arguments 0, 1, ... of kernel `name` in order; a failure names the kernel and the argument.
template <typename... Args>
void set_args(cl_kernel k, const char* name, const Args&... args)
{
  static_assert((!is_cl_handle<Args> && ...), "pass handle.h, not the owning handle");
  cl_uint index = 0;
  auto one = [&](size_t size, const void* value) {
    cl_int err = clSetKernelArg(k, index, size, value);
    if (err != CL_SUCCESS)
      fail("OpenCL: clSetKernelArg(", name, ", argument ", index, ") failed with ", cl_error_name(err), " (", err, ")");
    ++index;
  };
  (one(sizeof(Args), &args), ...);
}

// Enqueues a 1-D range of at least `n` work-items in groups of `local` (0: the driver picks).
void enqueue_1d(ClRuntime& rt, cl_kernel k, size_t n, size_t local, const char* what);
// The same with the range rounded up to a multiple of `multiple` and the group size left to
// the driver (kernels that check their index against n).
void enqueue_1d_rounded(ClRuntime& rt, cl_kernel k, size_t n, size_t multiple, const char* what);

// Blocking reads of `bytes` from the start of a buffer; nothing is read for 0 bytes.
void read_buffer(ClRuntime& rt, cl_mem buffer, size_t bytes, void* out, const char* what);

}  // namespace bc
