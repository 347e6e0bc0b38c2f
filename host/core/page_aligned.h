#pragma once
// Host arrays that an OpenCL buffer can wrap in place instead of copying (CL_MEM_USE_HOST_PTR
// on a device that shares the host's memory, make_wrapping_buffer in cl/cl_objects.h): a
// page-aligned start satisfies every device's CL_DEVICE_MEM_BASE_ADDR_ALIGN (1024 bits on PoCL
// and Intel's CPU runtime), which Intel's runtime needs to skip its copy; malloc's large
// blocks start 16 bytes into a page.
// Arrays of kHugePage bytes and more get a mapping of their own, 2 MiB-aligned and advised for
// transparent huge pages (MADV_HUGEPAGE; a system with them off keeps 4 KiB pages): a frame's
// arrays are written once, right after they are made, and first touches of fresh 4 KiB pages
// cost ~2.5 us each on the 2-core VM (writing a new 4.4 MB array: 2.7-4.2 ms in 4 KiB pages,
// 0.5-0.9 ms in 2 MiB pages; the bunny frame's tile lists and masks are 4.2 MB).
#include <cstddef>
#include <new>
#include <vector>

namespace bc {

constexpr std::size_t kPageAlignment = 4096;
constexpr std::size_t kHugePage = std::size_t(2) << 20;

// A mapping of at least `bytes` (>= kHugePage), kHugePage-aligned, advised for huge pages;
// throws std::bad_alloc. free_huge_pages takes the same `bytes`.
void* allocate_huge_pages(std::size_t bytes);
void free_huge_pages(void* p, std::size_t bytes) noexcept;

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
    if (n * sizeof(T) >= kHugePage) return static_cast<T*>(allocate_huge_pages(n * sizeof(T)));
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kPageAlignment}));
  }
  void deallocate(T* p, std::size_t n) noexcept
  {
    if (n * sizeof(T) >= kHugePage) return free_huge_pages(p, n * sizeof(T));
    ::operator delete(p, std::align_val_t{kPageAlignment});
  }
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
