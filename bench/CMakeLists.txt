add_executable(bench_analysis analysis_bench.cpp)
target_link_libraries(bench_analysis PRIVATE staracc::analysis staracc::sim benchmark::benchmark)
staracc_target_settings(bench_analysis)
