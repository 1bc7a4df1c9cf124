# SPDX-License-Identifier: Apache-2.0
staracc_module(jobs SOURCES src/orbit_jobs.cpp src/lease_keeper.cpp src/worker_pool.cpp
  PUBLIC_DEPS staracc::store staracc::report staracc::alerts staracc::mission_methods)
