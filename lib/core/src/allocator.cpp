// SPDX-License-Identifier: Apache-2.0
#include "staracc/core/allocator.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace staracc {

void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);   // blocks up to 64 MiB come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // and up to 256 MiB of free heap is kept
}

void prefer_huge_pages_for_heap(std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  // Every thread allocates from the main heap, so that threads started later (the
  // units' analyses) use the advised pages too, rather than arenas of their own.
  mallopt(M_ARENA_MAX, 1);
  // Grow the heap by `bytes` (below M_MMAP_THRESHOLD, malloc takes it from the heap)
  // and give it back to the heap's top, where M_TRIM_THRESHOLD keeps it; then advise
  // the whole 2 MiB pages of what it grew by. Nothing of it is touched yet but a
  // chunk header.
  const auto before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  void* grown = std::malloc(bytes);
  asm volatile("" : : "r"(grown) : "memory");  // a malloc and free of nothing used are elided
  const auto after = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::free(grown);
  const std::uintptr_t lo = (before + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = after & ~(kHuge - 1);
  // NOLINTNEXTLINE(performance-no-int-to-ptr): an address range of our own heap
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

}  // namespace staracc
