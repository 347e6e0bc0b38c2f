#pragma once
// Device buffers for one frame: an owning handle, and the one place buffers are created,
// checked against the device's limits first so that a frame too big fails naming the
// setting that shrinks it.
#include <cstddef>
#include <utility>

#include "cl/cl_runtime.h"

namespace bc {

// Releases an OpenCL object on scope exit; movable, not copyable.
template <typename T, cl_int (*Release)(T)>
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
};
using ClBuffer = ClHandle<cl_mem, clReleaseMemObject>;
using ClKernel = ClHandle<cl_kernel, clReleaseKernel>;

// Creates a device buffer: with data, a read-only copy of it; without, an output buffer
// (write-only, or read-write when the device both writes and reads it). Before clCreateBuffer
// the size is checked against CL_DEVICE_MAX_MEM_ALLOC_SIZE, and `total` (this frame's buffers
// so far) against CL_DEVICE_GLOBAL_MEM_SIZE; a failure names `what`, the limit and `setting`.
// BLOBCAST_FAULT_INJECT is read here and only here (tests, docs/reliability.md): "alloc"
// makes clCreateBuffer itself fail; "max-alloc=BYTES", "global-mem=BYTES" lower the limits
// the checks use; several are separated by commas.
void make_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                 size_t& total, bool read_write = false);

ClKernel make_kernel(cl_program program, const char* name);

template <typename T>
void set_arg(cl_kernel k, cl_uint index, const T& value)
{
  cl_check(clSetKernelArg(k, index, sizeof(T), &value), "clSetKernelArg");
}

// Enqueues a 1-D range of at least `n` work-items in groups of `local` (0: the driver picks).
void enqueue_1d(ClRuntime& rt, cl_kernel k, size_t n, size_t local, const char* what);

}  // namespace bc
