#include "core/page_aligned.h"

#include <sys/mman.h>

#include <cstdint>

namespace bc {
namespace {

std::size_t whole_huge_pages(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

}  // namespace

void* allocate_huge_pages(std::size_t bytes)
{
  const std::size_t size = whole_huge_pages(bytes);
  if (size < bytes || size > SIZE_MAX - kHugePage) throw std::bad_alloc();
  // One huge page more than needed, then the ends cut off: an aligned start.
  void* raw = mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (begin + kHugePage - 1) / kHugePage * kHugePage;
  if (aligned > begin) munmap(raw, aligned - begin);
  munmap(reinterpret_cast<void*>(aligned + size), begin + kHugePage - aligned);  // the tail: 4 KiB to a huge page
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, size, MADV_HUGEPAGE);  // advice only: where the kernel has none, 4 KiB pages
  return p;
}

void free_huge_pages(void* p, std::size_t bytes) noexcept { munmap(p, whole_huge_pages(bytes)); }

}  // namespace bc
