# SPDX-License-Identifier: Apache-2.0
staracc_module(sim SOURCES src/scenario.cpp src/simulate.cpp src/archive.cpp
  PUBLIC_DEPS staracc::analysis staracc::link)
