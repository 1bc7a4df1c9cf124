# SPDX-License-Identifier: Apache-2.0
add_executable(bench_analysis analysis_bench.cpp bench_main.cpp)
target_link_libraries(bench_analysis PRIVATE staracc::analysis staracc::sim benchmark::benchmark)
staracc_target_settings(bench_analysis)

add_executable(bench_link link_bench.cpp)
target_link_libraries(bench_link PRIVATE staracc::link staracc::sim benchmark::benchmark)
staracc_target_settings(bench_link)

add_executable(bench_alerts alerts_bench.cpp)
target_link_libraries(bench_alerts PRIVATE staracc::alerts staracc::jobs staracc::sim benchmark::benchmark)
staracc_target_settings(bench_alerts)

add_executable(bench_jobs jobs_bench.cpp bench_main.cpp)
target_link_libraries(bench_jobs PRIVATE staracc::jobs staracc::link staracc::sim benchmark::benchmark)
staracc_target_settings(bench_jobs)

# Not a benchmark: every figure against the simulator's per-orbit truth (docs/methods.md,
# "Validation").
add_executable(validate_intervals validate_intervals.cpp)
target_link_libraries(validate_intervals PRIVATE staracc::analysis staracc::sim)
staracc_target_settings(validate_intervals)
