#pragma once
// The SQLite store of decoded downlink: WAL mode, the schema in numbered migrations
// (schema/sql/), prepared statements and batched transactions. Ingesting is
// idempotent (every sample has a unique key) and crash-safe (a killed ingest leaves
// whole transactions; ingesting the file again completes it and stores nothing twice).

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/interval.hpp"
#include "staracc/core/result.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/link/mission.hpp"

namespace staracc::store {

// Samples stored and duplicates (already in the store) of one kind and unit.
struct StoreCount {
  std::uint64_t stored = 0;
  std::uint64_t duplicates = 0;
};

struct IngestSummary {
  std::string source;
  link::LinkCounters counters;
  // "attitude/APS", "aux/CCD", "orbit_angles/APS", "dual" → counts
  std::map<std::string, StoreCount> samples;
};

struct SourceInfo {
  std::int64_t id = 0;
  std::string name, kind, state, started_at, finished_at, error;
  std::optional<std::int64_t> size_bytes;
  std::string counters_json, stored_json;
};

class Store;

// Receives decoded samples and stores them in batched transactions. Made by
// Store::begin_ingest; commit() at the end (the destructor rolls back an open batch).
class IngestWriter : public link::SampleSink {
 public:
  ~IngestWriter() override;
  void attitude(std::size_t unit, const analysis::AttitudeSample& s) override;
  void aux(std::size_t unit, const analysis::AuxSample& s) override;
  void orbit_angles(std::size_t unit, const link::OrbitAngles& s) override;
  void dual(const analysis::DualSample& s) override;

  // Ends the ingest: commits, records the counters and the state 'complete'.
  Result<IngestSummary> finish(const link::LinkCounters& counters);
  // Ends it as failed with the reason (what was committed stays).
  void fail(const std::string& reason);
  // The first storage error, if any (the sink interface cannot return one).
  const std::optional<std::string>& error() const;

 private:
  friend class Store;
  struct Impl;
  explicit IngestWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class Store {
 public:
  // Opens or creates the database and applies the migrations it lacks.
  static Result<Store> open(const std::string& path);
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  int schema_version() const;

  // Starts (or restarts) the ingest of a source; samples go to the returned writer.
  // `batch_rows` samples are committed at a time.
  Result<std::unique_ptr<IngestWriter>> begin_ingest(const link::MissionDictionary& mission,
                                                     const std::string& source_name,
                                                     const std::string& kind,
                                                     std::optional<std::int64_t> size_bytes,
                                                     std::size_t batch_rows = 20000);

  std::vector<SourceInfo> sources() const;

  // The stored samples of [from, to) (all when unset), ready for analyze_interval.
  Result<analysis::IntervalInput> load_interval(std::optional<double> from,
                                                std::optional<double> to) const;

  // Row counts per table, for tests and summaries.
  std::map<std::string, std::int64_t> table_counts() const;

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace staracc::store
