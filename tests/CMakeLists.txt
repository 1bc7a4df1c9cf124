# SPDX-License-Identifier: Apache-2.0
find_package(SQLite3 REQUIRED)  # the store and API tests reach under the store

# The suites that run on both store backends find their store through
# tests/support/test_store.hpp: SQLite files by default; the same tests again as
# pg.<name>, with STARACC_TEST_POSTGRES set, against a throwaway PostgreSQL cluster
# that the fixture below starts before the first of them and stops after the last.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_LIBPQ REQUIRED IMPORTED_TARGET libpq)
add_library(staracc_test_support STATIC support/test_store.cpp support/test_missions.cpp)
target_include_directories(staracc_test_support PUBLIC support)
target_link_libraries(staracc_test_support PUBLIC PkgConfig::TEST_LIBPQ SQLite::SQLite3
                                                  staracc::mission)
staracc_target_settings(staracc_test_support)
# COST: the longest tests (a minute and more) start first, so that with two at a
# time none of them is left running alone at the end (ctest keeps measured costs in
# the build tree; a fresh clone has none).
set(STARACC_TEST_CLUSTER ${CMAKE_BINARY_DIR}/postgres-test)
add_test(NAME postgres_start
         COMMAND ${PROJECT_SOURCE_DIR}/tests/support/postgres_cluster.sh start ${STARACC_TEST_CLUSTER})
add_test(NAME postgres_stop
         COMMAND ${PROJECT_SOURCE_DIR}/tests/support/postgres_cluster.sh stop ${STARACC_TEST_CLUSTER})
set_tests_properties(postgres_start PROPERTIES FIXTURES_SETUP postgres LABELS postgres TIMEOUT 120)
set_tests_properties(postgres_stop PROPERTIES FIXTURES_CLEANUP postgres LABELS postgres)
function(staracc_test_on_postgres name)
  target_link_libraries(test_${name} PRIVATE staracc_test_support)
  gtest_discover_tests(test_${name} TEST_PREFIX "pg." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS postgres FIXTURES_REQUIRED postgres
                                  ENVIRONMENT STARACC_TEST_POSTGRES=${STARACC_TEST_CLUSTER})
endfunction()
staracc_test(core SOURCES core/time_test.cpp core/text_test.cpp DEPS staracc::core)
staracc_test(attitude SOURCES attitude/quaternion_test.cpp attitude/rotation_test.cpp
             DEPS staracc::attitude)
staracc_test(analysis
  SOURCES analysis/series_test.cpp analysis/spline_test.cpp analysis/nea_test.cpp
          analysis/total_error_test.cpp analysis/boresight_angle_test.cpp
          analysis/stars_test.cpp analysis/health_test.cpp analysis/interval_test.cpp analysis/coverage_test.cpp
          analysis/spectrum_test.cpp analysis/relative_test.cpp analysis/uncertainty_test.cpp
  DEPS staracc::analysis staracc::sim)
staracc_test(csv SOURCES csv/samples_csv_test.cpp DEPS staracc::csv staracc::sim)
staracc_test(report SOURCES report/json_test.cpp DEPS staracc::report staracc::sim)

# The command line as a user meets it: runs the built staracc executable.
staracc_test(cli SOURCES cli/cli_test.cpp DEPS nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(test_cli PRIVATE STARACC_BINARY="$<TARGET_FILE:staracc>"
                           STARACC_MISSION_FILE="${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json"
                           STARACC_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema/missions"
                           STARACC_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_cli staracc)
# The daemon's library: its config parser, its settings, its systemd side and the
# Daemon itself.
staracc_test(daemon SOURCES daemon/config_test.cpp daemon/settings_test.cpp
                            daemon/heartbeats_test.cpp daemon/daemon_test.cpp
             DEPS staracc::daemon)
staracc_test(sim SOURCES sim/scenario_test.cpp DEPS staracc::sim)
staracc_test(mission SOURCES mission/mission_test.cpp DEPS staracc::mission_methods nlohmann_json::nlohmann_json)
target_compile_definitions(test_mission PRIVATE
                           STARACC_MISSION_FILE="${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json"
                           STARACC_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema/missions")
staracc_test(link SOURCES link/decoder_test.cpp link/faults_test.cpp link/fields_test.cpp link/missions_test.cpp
                    link/aos_rs_test.cpp
             DEPS staracc::link staracc::sim staracc::mission_methods)
target_compile_definitions(test_link PRIVATE STARACC_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema/missions"
                           STARACC_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
staracc_test(store SOURCES store/store_test.cpp store/missions_test.cpp store/sql_test.cpp store/sample_blocks_test.cpp store/orbit_identity_test.cpp DEPS staracc::store staracc::sim SQLite::SQLite3)
staracc_test_on_postgres(store)
# The SQLite layer is internal to the store; its test reads the private header.
target_include_directories(test_store PRIVATE ${PROJECT_SOURCE_DIR}/lib/store/src)
staracc_test(jobs SOURCES jobs/orbit_jobs_test.cpp jobs/worker_pool_test.cpp DEPS staracc::jobs staracc::sim SQLite::SQLite3)
target_compile_definitions(test_jobs PRIVATE STARACC_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema/missions")
staracc_test_on_postgres(jobs)
staracc_test(api SOURCES api/handler_test.cpp api/prometheus_test.cpp DEPS staracc::api staracc::sim staracc::csv SQLite::SQLite3)
target_include_directories(test_api PRIVATE ${PROJECT_SOURCE_DIR}/lib/api/src)
staracc_test_on_postgres(api)

# The daemon, started for real on loopback ports (tests/integration).
staracc_test(integration SOURCES integration/serve_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_integration PRIVATE STARACC_BINARY="$<TARGET_FILE:staracc>"
                           STARACC_MISSION_FILE="${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json")
if(STARACC_SANITIZE)
  target_compile_definitions(test_integration PRIVATE STARACC_SANITIZED)
endif()
add_dependencies(test_integration staracc)
staracc_test_on_postgres(integration)
find_package(Boost 1.74 REQUIRED)  # Beast, for the loopback webhook receiver
find_package(Threads REQUIRED)
staracc_test(alerts SOURCES alerts/rules_test.cpp alerts/evaluate_test.cpp alerts/engine_test.cpp
             alerts/webhook_test.cpp
             DEPS staracc::alerts staracc::jobs staracc::sim Boost::headers Threads::Threads)
staracc_test_on_postgres(alerts)
# Alert decisions over 100 simulated orbits, without a store (so not again on PostgreSQL).
staracc_test(alert_rates SOURCES alerts/decision_rates_test.cpp
             DEPS staracc::alerts staracc::sim)

# Worker processes, overlapping ingests and a killed worker on one PostgreSQL store,
# over 60 orbits (four days): enough jobs for four workers to race over and an
# archive an ingest is killed in the middle of. The month the issue measured (455
# orbits, 9 minutes here) is `tests/integration/workers_test.sh build/staracc 455`.
# Under the sanitizers 20 orbits (still more jobs than four workers): the same code
# paths, a third of the three minutes 60 take there.
set(STARACC_WORKERS_ORBITS 60)
if(STARACC_SANITIZE)
  set(STARACC_WORKERS_ORBITS 20)
endif()
add_test(NAME workers_on_postgres
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/workers_test.sh $<TARGET_FILE:staracc>
                 ${STARACC_WORKERS_ORBITS})
set_tests_properties(workers_on_postgres PROPERTIES TIMEOUT 600 LABELS postgres COST 900
                     FIXTURES_REQUIRED postgres
                     ENVIRONMENT STARACC_TEST_POSTGRES=${STARACC_TEST_CLUSTER})

# The API on a real streaming replica, and the replica promoted (its own clusters).
add_test(NAME replica_on_postgres
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/replica_test.sh $<TARGET_FILE:staracc>)
set_tests_properties(replica_on_postgres PROPERTIES TIMEOUT 300 LABELS postgres COST 500)

# The daemon under storage faults (a full disk, a store read-only, deleted, damaged,
# a PostgreSQL restart), the drop directory's bytes and the HTTP limits: the real
# daemon each time (tests/integration/storage_faults_test.sh; its mounts need root).
add_test(NAME storage_faults
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/storage_faults_test.sh $<TARGET_FILE:staracc>)
set_tests_properties(storage_faults PROPERTIES TIMEOUT 600 LABELS postgres COST 1000)

# docs/architecture.md's module table names every public header, and only those.
add_test(NAME architecture_doc
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/docs/architecture_headers.py ${PROJECT_SOURCE_DIR})

# METHODS.md implemented twice: the engine against the numpy/scipy reference
# (bench/reference), on a simulated pass with gaps, slow errors and a swinging rate.
add_test(NAME reference_agrees
         COMMAND ${PROJECT_SOURCE_DIR}/tests/reference/reference_agrees.sh $<TARGET_FILE:staracc>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(reference_agrees PROPERTIES TIMEOUT 300)

# The console in Debian's chromium, headless, against a real daemon (web/test/); its
# screenshots land in build/console-screenshots (docs/console.md).
add_test(NAME console_browser
         COMMAND node ${PROJECT_SOURCE_DIR}/web/test/console_test.cjs $<TARGET_FILE:staracc>
                 ${CMAKE_BINARY_DIR}/console-screenshots)
set_tests_properties(console_browser PROPERTIES TIMEOUT 300 COST 600
                     ENVIRONMENT NODE_PATH=${CMAKE_BINARY_DIR}/web/node_modules)

# The Debian package: made, checked by lintian, unpacked and run outside the checkout
# (deploy/package_test.sh). Not under the sanitizers: the package is a release artefact.
if(NOT STARACC_SANITIZE)
  add_test(NAME package COMMAND ${PROJECT_SOURCE_DIR}/deploy/package_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(package PROPERTIES TIMEOUT 300)
endif()
