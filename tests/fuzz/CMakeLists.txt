# SPDX-License-Identifier: Apache-2.0
# Fuzz targets for every parser of outside input (STYLE.md): the CADU decoder, the
# mission dictionary, the CSV readers, the config file, the query string, the whole
# of handle_request, the HTTP server's session over an in-memory stream (plain and
# TLS), and the store's sample blocks as a damaged file holds them. With STARACC_FUZZ (the asan
# preset, clang) they are libFuzzer programs, run by tests/fuzz/run.sh; in every build
# each is also a test that replays its committed seeds and regressions
# (tests/fuzz/{seeds,regressions}/).
set(targets decoder mission csv config query request http blocks)
set(deps_decoder staracc::link)
set(deps_mission staracc::link)
set(deps_csv staracc::csv)
set(deps_config staracc::alerts)
set(deps_query staracc::api)
set(deps_request staracc::api staracc::jobs staracc::sim)
set(deps_blocks staracc::store)
find_package(OpenSSL REQUIRED)  # the TLS client and test certificate of fuzz_http
set(deps_http staracc::api OpenSSL::SSL)

foreach(t ${targets})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  if(STARACC_FUZZ)
    # A libFuzzer program; as a test it runs each seed and regression once (-runs=0).
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    staracc_fuzz_coverage(${exe})
    add_test(NAME fuzz_replay.${t} COMMAND ${exe} -runs=0 ${inputs})
  else()
    set(exe replay_${t})
    add_executable(${exe} fuzz_${t}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay.${t} COMMAND ${exe} ${inputs})
  endif()
  set_tests_properties(fuzz_replay.${t} PROPERTIES LABELS fuzz)
  target_link_libraries(${exe} PRIVATE ${deps_${t}})
  staracc_target_settings(${exe})
endforeach()

# The config parser is the daemon library's; the query parser and the HTTP session are
# internal to the API, and the sample blocks to the store.
if(STARACC_FUZZ)
  set(prefix fuzz)
else()
  set(prefix replay)
endif()
target_link_libraries(${prefix}_config PRIVATE staracc::daemon)
target_include_directories(${prefix}_query PRIVATE ${PROJECT_SOURCE_DIR}/lib/api/src)
target_include_directories(${prefix}_http PRIVATE ${PROJECT_SOURCE_DIR}/lib/api/src)
target_include_directories(${prefix}_blocks PRIVATE ${PROJECT_SOURCE_DIR}/lib/store/src)
# The decoder target reads the shipped CYGNSS NST dictionary: bit fields, calendar times.
target_compile_definitions(${prefix}_decoder PRIVATE
                           STARACC_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema/missions")
