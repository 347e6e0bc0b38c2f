#include "render/device_buffers.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

namespace bc {

void make_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                 size_t& total, bool read_write)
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
  cl_mem_flags flags = data ? (CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR) : read_write ? CL_MEM_READ_WRITE : CL_MEM_WRITE_ONLY;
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

ClKernel make_kernel(cl_program program, const char* name)
{
  cl_int err = CL_SUCCESS;
  ClKernel k(clCreateKernel(program, name, &err));
  if (err != CL_SUCCESS) fail("OpenCL: clCreateKernel(", name, ") failed with ", cl_error_name(err), " (", err, ")");
  return k;
}

void enqueue_1d(ClRuntime& rt, cl_kernel k, size_t n, size_t local, const char* what)
{
  if (n == 0) return;
  size_t global = local ? (n + local - 1) / local * local : n;
  cl_int err = clEnqueueNDRangeKernel(rt.queue(), k, 1, nullptr, &global, local ? &local : nullptr, 0, nullptr, nullptr);
  if (err != CL_SUCCESS) fail("OpenCL: clEnqueueNDRangeKernel(", what, ") failed with ", cl_error_name(err), " (", err, ")");
}

}  // namespace bc
