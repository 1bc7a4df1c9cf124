// SPDX-License-Identifier: Apache-2.0
#pragma once
// Where a decoder's samples go: the link's decoder calls it, the store's ingest
// writers and batches implement it, so that neither needs the other.

#include <cstddef>

#include "staracc/telemetry/samples.hpp"

namespace staracc::telemetry {

// Receives the decoded samples, in stream order. `unit` indexes mission::MissionDictionary::units.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void attitude(std::size_t unit, const telemetry::AttitudeSample& s) = 0;
  virtual void aux(std::size_t unit, const telemetry::AuxSample& s) = 0;
  virtual void orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) = 0;
  virtual void dual(const telemetry::DualSample& s) = 0;
};

}  // namespace staracc::telemetry
