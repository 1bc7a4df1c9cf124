# SPDX-License-Identifier: Apache-2.0
staracc_module(jobs SOURCES src/orbit_jobs.cpp src/lease_keeper.cpp
  PUBLIC_DEPS staracc::store staracc::report staracc::alerts staracc::mission_methods)
