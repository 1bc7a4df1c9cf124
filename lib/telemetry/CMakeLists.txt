# SPDX-License-Identifier: Apache-2.0
# The sample types, the sink they are given to and the link counters: what the
# decoder produces and the store, the methods and the alerts read.
staracc_module(telemetry SOURCES src/link_counters.cpp PUBLIC_DEPS staracc::attitude)
