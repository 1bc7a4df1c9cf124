# SPDX-License-Identifier: Apache-2.0
find_package(Boost 1.74 REQUIRED)  # Beast, for the webhook client
find_package(Threads REQUIRED)
staracc_module(alerts
  SOURCES src/rules.cpp src/evaluate.cpp src/engine.cpp src/alert_json.cpp src/webhook.cpp
  PUBLIC_DEPS staracc::store
  PRIVATE_DEPS Boost::headers Threads::Threads)
