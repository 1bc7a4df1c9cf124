# SPDX-License-Identifier: Apache-2.0
# The sample types only: what the decoder produces and the methods read.
staracc_module(telemetry PUBLIC_DEPS staracc::attitude)
