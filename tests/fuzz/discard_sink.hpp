#pragma once
// A SampleSink that keeps nothing: the fuzz targets check that decoding survives,
// not what it decodes.

#include "staracc/link/decoder.hpp"

namespace staracc::fuzz {

struct DiscardSink : link::SampleSink {
  void attitude(std::size_t, const analysis::AttitudeSample&) override {}
  void aux(std::size_t, const analysis::AuxSample&) override {}
  void orbit_angles(std::size_t, const link::OrbitAngles&) override {}
  void dual(const analysis::DualSample&) override {}
};

}  // namespace staracc::fuzz
