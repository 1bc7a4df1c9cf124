#include "staracc/core/allocator.hpp"

#include <malloc.h>

namespace staracc {

void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);   // blocks up to 64 MiB come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // and up to 256 MiB of free heap is kept
}

}  // namespace staracc
