#include "cl/cl_objects.h"

#include <CL/cl_gl.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "cl/cl_runtime.h"

namespace bc {

const char* cl_error_name(cl_int code)
{
  switch (code) {
#define BC_CL_ERR(name) \
  case name: return #name;
    BC_CL_ERR(CL_SUCCESS)
    BC_CL_ERR(CL_DEVICE_NOT_FOUND)
    BC_CL_ERR(CL_DEVICE_NOT_AVAILABLE)
    BC_CL_ERR(CL_COMPILER_NOT_AVAILABLE)
    BC_CL_ERR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    BC_CL_ERR(CL_OUT_OF_RESOURCES)
    BC_CL_ERR(CL_OUT_OF_HOST_MEMORY)
    BC_CL_ERR(CL_PROFILING_INFO_NOT_AVAILABLE)
    BC_CL_ERR(CL_MEM_COPY_OVERLAP)
    BC_CL_ERR(CL_IMAGE_FORMAT_MISMATCH)
    BC_CL_ERR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    BC_CL_ERR(CL_BUILD_PROGRAM_FAILURE)
    BC_CL_ERR(CL_MAP_FAILURE)
    BC_CL_ERR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    BC_CL_ERR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    BC_CL_ERR(CL_COMPILE_PROGRAM_FAILURE)
    BC_CL_ERR(CL_LINKER_NOT_AVAILABLE)
    BC_CL_ERR(CL_LINK_PROGRAM_FAILURE)
    BC_CL_ERR(CL_DEVICE_PARTITION_FAILED)
    BC_CL_ERR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    BC_CL_ERR(CL_INVALID_VALUE)
    BC_CL_ERR(CL_INVALID_DEVICE_TYPE)
    BC_CL_ERR(CL_INVALID_PLATFORM)
    BC_CL_ERR(CL_INVALID_DEVICE)
    BC_CL_ERR(CL_INVALID_CONTEXT)
    BC_CL_ERR(CL_INVALID_QUEUE_PROPERTIES)
    BC_CL_ERR(CL_INVALID_COMMAND_QUEUE)
    BC_CL_ERR(CL_INVALID_HOST_PTR)
    BC_CL_ERR(CL_INVALID_MEM_OBJECT)
    BC_CL_ERR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    BC_CL_ERR(CL_INVALID_IMAGE_SIZE)
    BC_CL_ERR(CL_INVALID_SAMPLER)
    BC_CL_ERR(CL_INVALID_BINARY)
    BC_CL_ERR(CL_INVALID_BUILD_OPTIONS)
    BC_CL_ERR(CL_INVALID_PROGRAM)
    BC_CL_ERR(CL_INVALID_PROGRAM_EXECUTABLE)
    BC_CL_ERR(CL_INVALID_KERNEL_NAME)
    BC_CL_ERR(CL_INVALID_KERNEL_DEFINITION)
    BC_CL_ERR(CL_INVALID_KERNEL)
    BC_CL_ERR(CL_INVALID_ARG_INDEX)
    BC_CL_ERR(CL_INVALID_ARG_VALUE)
    BC_CL_ERR(CL_INVALID_ARG_SIZE)
    BC_CL_ERR(CL_INVALID_KERNEL_ARGS)
    BC_CL_ERR(CL_INVALID_WORK_DIMENSION)
    BC_CL_ERR(CL_INVALID_WORK_GROUP_SIZE)
    BC_CL_ERR(CL_INVALID_WORK_ITEM_SIZE)
    BC_CL_ERR(CL_INVALID_GLOBAL_OFFSET)
    BC_CL_ERR(CL_INVALID_EVENT_WAIT_LIST)
    BC_CL_ERR(CL_INVALID_EVENT)
    BC_CL_ERR(CL_INVALID_OPERATION)
    BC_CL_ERR(CL_INVALID_GL_OBJECT)
    BC_CL_ERR(CL_INVALID_BUFFER_SIZE)
    BC_CL_ERR(CL_INVALID_MIP_LEVEL)
    BC_CL_ERR(CL_INVALID_GLOBAL_WORK_SIZE)
    BC_CL_ERR(CL_INVALID_PROPERTY)
#undef BC_CL_ERR
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR";
  }
  return "unknown OpenCL error";
}

void cl_check(cl_int code, const char* call)
{
  if (code != CL_SUCCESS) fail("OpenCL: ", call, " failed with ", cl_error_name(code), " (", code, ")");
}

namespace {

void create_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                   size_t& total, bool read_write, bool wrap)
{
  cl_ulong max_alloc = 0, global = 0;
  cl_check(clGetDeviceInfo(rt.device(), CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof max_alloc, &max_alloc, nullptr),
           "clGetDeviceInfo(CL_DEVICE_MAX_MEM_ALLOC_SIZE)");
  cl_check(clGetDeviceInfo(rt.device(), CL_DEVICE_GLOBAL_MEM_SIZE, sizeof global, &global, nullptr),
           "clGetDeviceInfo(CL_DEVICE_GLOBAL_MEM_SIZE)");
  bool inject_alloc = false;
  if (const char* env = std::getenv("BLOBCAST_FAULT_INJECT")) {
    std::stringstream list(env);
    for (std::string f; std::getline(list, f, ',');) {
      auto limit = [&](const char* key, cl_ulong& value) {
        size_t n = std::strlen(key);
        if (f.compare(0, n, key) != 0) return false;
        char* end = nullptr;
        unsigned long long v = std::strtoull(f.c_str() + n, &end, 10);
        if (f.size() == n || *end) fail("BLOBCAST_FAULT_INJECT: '", f, "': expected ", key, "BYTES");
        value = std::min<cl_ulong>(value, v);
        return true;
      };
      if (f == "alloc") inject_alloc = true;
      else if (!limit("max-alloc=", max_alloc) && !limit("global-mem=", global) && !f.empty())
        fail("BLOBCAST_FAULT_INJECT: unknown fault '", f, "' (expected alloc, max-alloc=BYTES or global-mem=BYTES)");
    }
  }
  // An empty list still needs a valid buffer argument.
  static const uint32_t dummy[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (bytes == 0) {
    bytes = sizeof dummy;
    if (!read_write) data = dummy;
  }
  const std::string& device = rt.device_info().name;
  if (bytes > max_alloc)
    fail("OpenCL: ", what, ": ", bytes, " bytes exceed the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE of ", max_alloc,
         " bytes (", device, "); ", setting);
  total += bytes;
  if (total > global)
    fail("OpenCL: ", what, ": this frame's buffers need ", total, " bytes so far, more than the device's "
         "CL_DEVICE_GLOBAL_MEM_SIZE of ", global, " bytes (", device, "); ", setting);
  cl_int err = CL_SUCCESS;
  cl_mem_flags flags = read_write ? CL_MEM_READ_WRITE : data ? CL_MEM_READ_ONLY : CL_MEM_WRITE_ONLY;
  if (data) flags |= wrap ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR;
  if (inject_alloc) {  // a real failing call: more than the device allows in one buffer
    buf.h = clCreateBuffer(rt.context(), CL_MEM_READ_WRITE, max_alloc + 1, nullptr, &err);
    if (err == CL_SUCCESS) err = CL_MEM_OBJECT_ALLOCATION_FAILURE;  // a driver that does not check
    fail("OpenCL: clCreateBuffer for ", what, " (", bytes, " bytes) failed with ", cl_error_name(err), " (", err,
         ") [BLOBCAST_FAULT_INJECT=alloc asked for ", max_alloc + 1, " bytes]");
  }
  buf.reset();
  buf.h = clCreateBuffer(rt.context(), flags, bytes, const_cast<void*>(data), &err);
  if (err != CL_SUCCESS)
    fail("OpenCL: clCreateBuffer for ", what, " (", bytes, " bytes) failed with ", cl_error_name(err), " (", err, ")");
}

}  // namespace

void make_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                 size_t& total, bool read_write)
{
  create_buffer(rt, buf, bytes, data, what, setting, total, read_write, false);
}

namespace {

// Whether a buffer of `bytes` at `data` can be `data` itself on this device.
bool can_wrap(ClRuntime& rt, const void* data, size_t bytes)
{
  const size_t align_bytes = rt.base_address_alignment();
  return rt.device_info().type == "CPU" && data && bytes > 0 && align_bytes > 0 &&
         reinterpret_cast<uintptr_t>(data) % align_bytes == 0;
}

}  // namespace

bool make_wrapping_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what,
                          const char* setting, size_t& total)
{
  const bool wrap = can_wrap(rt, data, bytes);
  create_buffer(rt, buf, bytes, data, what, setting, total, false, wrap);
  return wrap;
}

bool make_wrapping_output_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, void* host, const char* what,
                                 const char* setting, size_t& total)
{
  const bool wrap = can_wrap(rt, host, bytes);
  create_buffer(rt, buf, bytes, wrap ? host : nullptr, what, setting, total, true, wrap);
  return wrap;
}

void read_wrapped_output(ClRuntime& rt, cl_mem buf, size_t bytes, void* host, const char* what)
{
  cl_int err = CL_SUCCESS;
  void* mapped = clEnqueueMapBuffer(rt.queue(), buf, CL_TRUE, CL_MAP_READ, 0, bytes, 0, nullptr, nullptr, &err);
  if (err != CL_SUCCESS)
    fail("OpenCL: clEnqueueMapBuffer(", what, ") failed with ", cl_error_name(err), " (", err, ")");
  if (mapped != host) std::memcpy(host, mapped, bytes);  // an implementation that mapped a copy
  cl_check(clEnqueueUnmapMemObject(rt.queue(), buf, mapped, 0, nullptr, nullptr), "clEnqueueUnmapMemObject");
  cl_check(clFinish(rt.queue()), "clFinish(unmap)");
}

ClKernel make_kernel(cl_program program, const char* name)
{
  cl_int err = CL_SUCCESS;
  ClKernel k(clCreateKernel(program, name, &err));
  if (err != CL_SUCCESS) fail("OpenCL: clCreateKernel(", name, ") failed with ", cl_error_name(err), " (", err, ")");
  return k;
}

ClBuffer make_image_from_gl_texture(ClRuntime& rt, cl_mem_flags flags, cl_uint target, cl_uint texture)
{
  cl_int err = CL_SUCCESS;
  ClBuffer image(clCreateFromGLTexture(rt.context(), flags, target, 0, texture, &err));
  cl_check(err, "clCreateFromGLTexture");
  return image;
}

namespace {

void enqueue_range(ClRuntime& rt, cl_kernel k, size_t global, size_t local, const char* what)
{
  cl_int err = clEnqueueNDRangeKernel(rt.queue(), k, 1, nullptr, &global, local ? &local : nullptr, 0, nullptr, nullptr);
  if (err != CL_SUCCESS) fail("OpenCL: clEnqueueNDRangeKernel(", what, ") failed with ", cl_error_name(err), " (", err, ")");
}

}  // namespace

void enqueue_1d(ClRuntime& rt, cl_kernel k, size_t n, size_t local, const char* what)
{
  if (n == 0) return;
  enqueue_range(rt, k, local ? (n + local - 1) / local * local : n, local, what);
}

void enqueue_1d_rounded(ClRuntime& rt, cl_kernel k, size_t n, size_t multiple, const char* what)
{
  if (n == 0) return;
  enqueue_range(rt, k, (n + multiple - 1) / multiple * multiple, 0, what);
}

void read_buffer(ClRuntime& rt, cl_mem buffer, size_t bytes, void* out, const char* what)
{
  if (bytes == 0) return;
  cl_int err = clEnqueueReadBuffer(rt.queue(), buffer, CL_TRUE, 0, bytes, out, 0, nullptr, nullptr);
  if (err != CL_SUCCESS) fail("OpenCL: clEnqueueReadBuffer(", what, ") failed with ", cl_error_name(err), " (", err, ")");
}

}  // namespace bc
