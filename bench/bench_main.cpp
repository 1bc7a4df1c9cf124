// SPDX-License-Identifier: Apache-2.0
// The benchmarks' main: Google Benchmark's, with the process's allocator set as
// staracc's is (staracc/core/allocator.hpp), so they time what the service runs.

#include <benchmark/benchmark.h>

#include "staracc/core/allocator.hpp"

int main(int argc, char** argv) {
  staracc::keep_freed_memory_for_reuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
