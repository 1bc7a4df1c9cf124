# SPDX-License-Identifier: Apache-2.0
staracc_module(report SOURCES src/json.cpp src/table.cpp
  PUBLIC_DEPS staracc::analysis nlohmann_json::nlohmann_json)
