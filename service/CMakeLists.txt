# SPDX-License-Identifier: Apache-2.0
# The one executable, `staracc`, with a subcommand per job. It lands at build/staracc
# (the top of the build tree) so that the README's commands find it.
find_package(Boost 1.74 REQUIRED)  # Asio for the links
find_package(Threads REQUIRED)
# sd_notify for systemd's Type=notify and watchdog (service/src/systemd.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET GLOBAL libsystemd)
add_executable(staracc
  src/main.cpp src/options.cpp src/analyze_command.cpp src/simulate_command.cpp
  src/ingest_command.cpp src/process_command.cpp src/worker_command.cpp src/migrate_command.cpp src/serve_command.cpp src/check_store_command.cpp src/config.cpp src/links.cpp src/raw_archive.cpp src/store_writer.cpp
  src/alert_threads.cpp src/systemd.cpp src/metrics.cpp src/log.cpp
  src/check_config_command.cpp src/settings.cpp src/start_checks.cpp)
target_include_directories(staracc PRIVATE src)
target_compile_definitions(staracc PRIVATE STARACC_VERSION="${PROJECT_VERSION}")
target_link_libraries(staracc PRIVATE staracc::mission_methods staracc::report staracc::csv staracc::sim staracc::store staracc::jobs staracc::alerts staracc::api Boost::headers Threads::Threads PkgConfig::LIBSYSTEMD)
staracc_target_settings(staracc)
set_target_properties(staracc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
