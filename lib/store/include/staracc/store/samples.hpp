// SPDX-License-Identifier: Apache-2.0
#pragma once
// The samples of the store: ingesting decoded downlink, the sources it came from, the
// raw archive checkpoints, and reading intervals and pages back. Ingesting is
// idempotent (every sample has a unique key) and crash-safe (a killed ingest leaves
// whole transactions; ingesting the file again completes it and stores nothing twice).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "staracc/analysis/interval.hpp"
#include "staracc/core/result.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/sample_batch.hpp"
#include "staracc/telemetry/link_counters.hpp"
#include "staracc/telemetry/sample_sink.hpp"

namespace staracc::store {

// Samples stored and duplicates (already in the store) of one kind and unit.
struct StoreCount {
  std::uint64_t stored = 0;
  std::uint64_t duplicates = 0;
};
StoreCount& operator+=(StoreCount& a, const StoreCount& b);

struct IngestSummary {
  std::string source;
  telemetry::LinkCounters counters;
  // "attitude/APS", "aux/CCD", "orbit_angles/APS", "dual" → counts
  std::map<std::string, StoreCount> samples;
};

// An ingest source's state: running until it ends, complete or failed.
enum class SourceState : std::uint8_t { kRunning, kComplete, kFailed };
// "running", "complete", "failed": the names in the database.
std::string_view source_state_name(SourceState state);
std::optional<SourceState> parse_source_state(std::string_view name);

struct SourceInfo {
  std::int64_t id = 0;
  std::string name, kind;
  SourceState state = SourceState::kRunning;
  std::string started_at, finished_at, error;
  std::optional<std::int64_t> size_bytes;
  std::string counters_json, stored_json;
};

// Receives decoded samples and stores them in batched transactions. Made by
// SampleRepository::begin_ingest; finish() at the end (what is pending then is not
// stored). The sink calls gather `batch_rows` samples and store them in one
// transaction; a storing error then is kept (error()) and the rest is not stored.
// write() is the other way in, for a caller that gathers its own batches and retries.
class IngestWriter : public telemetry::SampleSink {
 public:
  // Stores a whole batch in one transaction, with its raw archive checkpoint when
  // given: all of it or, on an error, nothing (not even in the counts), so that the
  // caller can write the same batch again.
  virtual Result<void> write(const SampleBatch& batch,
                             const std::optional<RawCheckpoint>& checkpoint) = 0;
  Result<void> write(const SampleBatch& batch) { return write(batch, std::nullopt); }
  // Stores what the sink calls gathered now, so that readers see it without waiting
  // for a full batch.
  virtual Result<void> flush() = 0;
  // Ends the ingest: commits, records the counters and the state 'complete'.
  virtual Result<IngestSummary> finish(const telemetry::LinkCounters& counters) = 0;
  // Ends it as failed with the reason (what was committed stays).
  virtual void fail(const std::string& reason) = 0;
  // The first storage error, if any (the sink interface cannot return one).
  virtual const std::optional<std::string>& error() const = 0;
};

class SampleRepository {
 public:
  virtual ~SampleRepository() = default;

  // Starts (or restarts) the ingest of a source; samples go to the returned writer.
  // `batch_rows` samples are committed at a time.
  virtual Result<std::unique_ptr<IngestWriter>> begin_ingest(
      const mission::MissionDictionary& mission, const std::string& source_name,
      const std::string& kind, std::optional<std::int64_t> size_bytes, std::size_t batch_rows) = 0;
  Result<std::unique_ptr<IngestWriter>> begin_ingest(const mission::MissionDictionary& mission,
                                                     const std::string& source_name,
                                                     const std::string& kind,
                                                     std::optional<std::int64_t> size_bytes) {
    return begin_ingest(mission, source_name, kind, size_bytes, 20000);
  }

  virtual Result<std::vector<SourceInfo>> sources() const = 0;
  // The raw archive checkpoints, for the recovery at start.
  virtual Result<std::vector<RawCheckpoint>> raw_checkpoints() const = 0;

  // The stored samples of [from, to) (all when unset), ready for analyze_interval, into
  // `into`: its sample vectors are cleared, not freed, so a caller that loads interval
  // after interval (the job workers) allocates and touches new memory only for the
  // first. Its unit_a and unit_b are left as they are.
  virtual Result<void> load_interval(std::optional<double> from, std::optional<double> to,
                                     analysis::IntervalInput& into) const = 0;
  Result<analysis::IntervalInput> load_interval(std::optional<double> from,
                                                std::optional<double> to) const {
    analysis::IntervalInput in;
    if (auto r = load_interval(from, to, in); !r) return r.failure();
    return in;
  }
  // A unit's attitude samples in [from, to) with a time above `after`, at most `limit`.
  virtual Result<std::vector<telemetry::AttitudeSample>> attitude_page(const std::string& unit,
                                                                       std::optional<double> from,
                                                                       std::optional<double> to,
                                                                       std::optional<double> after,
                                                                       std::size_t limit) const = 0;
  // Each unit with its number of stored attitude samples.
  virtual Result<std::vector<std::pair<std::string, std::int64_t>>> units() const = 0;
};

}  // namespace staracc::store
