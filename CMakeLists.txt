# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(staracc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "In-flight star tracker accuracy service")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STARACC_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(STARACC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STARACC_BUILD_TESTS "Build the GoogleTest executables" ON)
option(STARACC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(STARACC_FUZZ "Build the fuzz targets as libFuzzer programs (clang; the asan preset)" OFF)

# ccache halves rebuild times on the 2-core build machines.
# With base_dir at the source tree and the build directory left out of the hash, a
# fresh clone elsewhere (CI's) hits the cache of the last build on the machine.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
endif()

include(cmake/StaraccWarnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(web)  # the console's bundle, compiled into lib/api
add_subdirectory(lib)
add_subdirectory(service)
include(cmake/Packaging.cmake)

if(STARACC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(STARACC_FUZZ OR STARACC_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

if(STARACC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
