#pragma once
// Host arrays that an OpenCL buffer can wrap in place instead of copying (CL_MEM_USE_HOST_PTR
// on a device that shares the host's memory, make_wrapping_buffer in cl/cl_objects.h): a
// page-aligned start satisfies every device's CL_DEVICE_MEM_BASE_ADDR_ALIGN (1024 bits on PoCL
// and Intel's CPU runtime), which Intel's runtime needs to skip its copy; malloc's large
// blocks start 16 bytes into a page.
#include <cstddef>
#include <new>
#include <vector>

namespace bc {

constexpr std::size_t kPageAlignment = 4096;

template <typename T>
struct PageAlignedAllocator {
  using value_type = T;
  PageAlignedAllocator() = default;
  template <typename U>
  PageAlignedAllocator(const PageAlignedAllocator<U>&) noexcept
  {
  }
  T* allocate(std::size_t n)
  {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kPageAlignment}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kPageAlignment}); }
  template <typename U>
  bool operator==(const PageAlignedAllocator<U>&) const noexcept
  {
    return true;
  }
  template <typename U>
  bool operator!=(const PageAlignedAllocator<U>&) const noexcept
  {
    return false;
  }
};

template <typename T>
using PageAlignedVector = std::vector<T, PageAlignedAllocator<T>>;

}  // namespace bc
