// SPDX-License-Identifier: Apache-2.0
#pragma once
// How the process's allocator treats freed memory; each executable calls this first.

#include <cstddef>

namespace staracc {

// The engine allocates the same temporaries for every orbit (series, splines,
// increments, residuals: a few MB). glibc hands blocks above 128 KiB back to the
// kernel when they are freed, and the next orbit faults them in again, 4 KiB at a
// time: measured, 320 page faults per orbit and a sixth of a year's reprocessing on a
// virtual machine. Kept in the heap, they are reused, and the process's memory stays
// at its largest orbit's working set.
void keep_freed_memory_for_reuse();

// Asks the kernel to back the next `bytes` of the heap with 2 MiB pages, for a command
// that reads a large interval once and ends (staracc analyze). Each 4 KiB page a
// process touches first is a page fault; on a virtual machine a stored day's analysis
// (35 MB) spent a third of its time in them, and with 2 MiB pages it takes two thirds
// as long. The memory is touched as before, so the resident size rounds up to whole
// 2 MiB pages; a long-running process (serve) does not call this. Every thread then
// allocates from that one heap (M_ARENA_MAX 1), so that threads started later share
// the pages. Where the kernel has transparent huge pages off, nothing changes.
void prefer_huge_pages_for_heap(std::size_t bytes);

}  // namespace staracc
