#pragma once
// How the process's allocator treats freed memory; each executable calls this first.

namespace staracc {

// The engine allocates the same temporaries for every orbit (series, splines,
// increments, residuals: a few MB). glibc hands blocks above 128 KiB back to the
// kernel when they are freed, and the next orbit faults them in again, 4 KiB at a
// time: measured, 320 page faults per orbit and a sixth of a year's reprocessing on a
// virtual machine. Kept in the heap, they are reused, and the process's memory stays
// at its largest orbit's working set.
void keep_freed_memory_for_reuse();

}  // namespace staracc
