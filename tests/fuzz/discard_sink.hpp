// SPDX-License-Identifier: Apache-2.0
#pragma once
// A SampleSink that keeps nothing: the fuzz targets check that decoding survives,
// not what it decodes.

#include "staracc/link/decoder.hpp"

namespace staracc::fuzz {

struct DiscardSink : telemetry::SampleSink {
  void attitude(std::size_t, const telemetry::AttitudeSample&) override {}
  void aux(std::size_t, const telemetry::AuxSample&) override {}
  void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override {}
  void dual(const telemetry::DualSample&) override {}
};

}  // namespace staracc::fuzz
