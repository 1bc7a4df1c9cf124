# SPDX-License-Identifier: Apache-2.0
# The one executable, `staracc`, with a subcommand per job. It lands at build/staracc
# (the top of the build tree) so that the README's commands find it.
find_package(Threads REQUIRED)
add_executable(staracc
  src/main.cpp src/options.cpp src/analyze_command.cpp src/simulate_command.cpp
  src/ingest_command.cpp src/process_command.cpp src/worker_command.cpp
  src/migrate_command.cpp src/serve_command.cpp src/check_store_command.cpp
  src/check_config_command.cpp)
target_include_directories(staracc PRIVATE src)
target_compile_definitions(staracc PRIVATE STARACC_VERSION="${PROJECT_VERSION}")
target_link_libraries(staracc PRIVATE staracc::daemon staracc::mission_methods staracc::csv staracc::sim Threads::Threads)
staracc_target_settings(staracc)
set_target_properties(staracc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
