// SPDX-License-Identifier: Apache-2.0
#pragma once
// Decoded samples gathered for one store transaction, and the sink that gathers them.
// A batch is a plain value: a link's thread fills it, the store's one writer thread
// stores it (service/src/store_writer.hpp), so the threads that read sockets never
// wait on the database.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "staracc/telemetry/link_counters.hpp"
#include "staracc/telemetry/sample_sink.hpp"

namespace staracc::store {

struct SampleBatch {
  // `first` indexes MissionDictionary::units.
  std::vector<std::pair<std::size_t, telemetry::AttitudeSample>> attitude;
  std::vector<std::pair<std::size_t, telemetry::AuxSample>> aux;
  std::vector<std::pair<std::size_t, telemetry::OrbitAngles>> orbit_angles;
  std::vector<telemetry::DualSample> dual;

  std::size_t size() const {
    return attitude.size() + aux.size() + orbit_angles.size() + dual.size();
  }
  bool empty() const { return size() == 0; }
  void clear() {
    attitude.clear();
    aux.clear();
    orbit_angles.clear();
    dual.clear();
  }
};

// Where a batch's raw archive stands: every sample decoded from `file` before
// `resume_offset` is stored with (or before) the batch. `closed`: the whole file is.
struct RawCheckpoint {
  std::string file;
  std::uint64_t resume_offset = 0;
  bool closed = false;
};

// A SampleSink that appends to a batch; take() hands the batch over and starts anew.
class BatchSink : public telemetry::SampleSink {
 public:
  void attitude(std::size_t unit, const telemetry::AttitudeSample& s) override {
    batch_.attitude.emplace_back(unit, s);
  }
  void aux(std::size_t unit, const telemetry::AuxSample& s) override {
    batch_.aux.emplace_back(unit, s);
  }
  void orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) override {
    batch_.orbit_angles.emplace_back(unit, s);
  }
  void dual(const telemetry::DualSample& s) override { batch_.dual.push_back(s); }

  std::size_t size() const { return batch_.size(); }
  SampleBatch take() { return std::exchange(batch_, {}); }

 private:
  SampleBatch batch_;
};

}  // namespace staracc::store
