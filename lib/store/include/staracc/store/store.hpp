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
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/alert_records.hpp"
#include "staracc/store/sample_batch.hpp"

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

// An orbit as METHODS §5 defines it, found in the dual-unit samples.
struct OrbitRecord {
  std::uint32_t number = 0;
  double start = 0;
  std::optional<double> end;  // the next orbit's start, once it has arrived
  double first_arg_lat_deg = 0;
  bool partial = false;   // the start was not received
  bool complete = false;  // samples of a later orbit have arrived
  std::int64_t data_mark = 0;  // samples stored in the orbit; grows with late data
  double changed_at = 0;       // unix seconds
};

// The accuracy job of one orbit.
struct JobRecord {
  std::uint32_t orbit = 0;
  std::string state;  // queued, running, done, failed
  std::string reason, queued_at, started_at, finished_at;
  int runs = 0;
  std::optional<std::int64_t> data_mark;
  std::optional<double> duration_s;
  std::string result_json;
};

class Store;

StoreCount& operator+=(StoreCount& a, const StoreCount& b);

// Receives decoded samples and stores them in batched transactions. Made by
// Store::begin_ingest; finish() at the end (what is pending then is not stored).
// The sink calls gather `batch_rows` samples and store them in one transaction; a
// storing error then is kept (error()) and the rest is not stored. write() is the
// other way in, for a caller that gathers its own batches and retries them.
class IngestWriter : public link::SampleSink {
 public:
  ~IngestWriter() override;
  void attitude(std::size_t unit, const telemetry::AttitudeSample& s) override;
  void aux(std::size_t unit, const telemetry::AuxSample& s) override;
  void orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) override;
  void dual(const telemetry::DualSample& s) override;

  // Stores a whole batch in one transaction, with its raw archive checkpoint when
  // given: all of it or, on an error, nothing (not even in the counts), so that the
  // caller can write the same batch again.
  Result<bool> write(const SampleBatch& batch, const std::optional<RawCheckpoint>& checkpoint = std::nullopt);
  // Stores what the sink calls gathered now, so that readers see it without waiting
  // for a full batch.
  Result<bool> flush();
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
  Result<std::unique_ptr<IngestWriter>> begin_ingest(const mission::MissionDictionary& mission,
                                                     const std::string& source_name,
                                                     const std::string& kind,
                                                     std::optional<std::int64_t> size_bytes,
                                                     std::size_t batch_rows = 20000);

  std::vector<SourceInfo> sources() const;

  // The raw archive checkpoints (lib/store/src/store.cpp), for the recovery at start.
  Result<std::vector<RawCheckpoint>> raw_checkpoints() const;

  // The stored samples of [from, to) (all when unset), ready for analyze_interval.
  Result<analysis::IntervalInput> load_interval(std::optional<double> from,
                                                std::optional<double> to) const;

  // --- orbits and jobs (lib/store/src/orbits.cpp) ---

  // Finds the orbits in the dual-unit samples (METHODS §5) and records each with the
  // number of samples it holds; an orbit whose start lies at an argument of latitude
  // above `partial_above_deg` is partial. Returns how many orbits are new or changed.
  Result<std::size_t> refresh_orbits(double partial_above_deg = 5.0, double now_unix = 0);
  std::vector<OrbitRecord> orbits() const;
  std::optional<OrbitRecord> orbit(std::uint32_t number) const;

  // Queues the job of every complete orbit whose data has not changed for `settle_s`
  // and whose last run did not see its current data (new orbits, and late data).
  Result<std::size_t> queue_settled_jobs(double settle_s, double now_unix);
  // Queues one orbit's job again (reprocess); false when there is no such orbit.
  Result<bool> queue_job(std::uint32_t orbit);
  // Jobs that were running when the process died are queued again.
  Result<std::size_t> requeue_interrupted();
  // The oldest queued job, now marked running.
  std::optional<JobRecord> claim_job();
  Result<bool> finish_job(std::uint32_t orbit, std::int64_t data_mark, const std::string& result_json,
                          double duration_s);
  Result<bool> fail_job(std::uint32_t orbit, const std::string& reason, double duration_s);
  std::vector<JobRecord> jobs() const;
  // Jobs done or failed whose alert evaluation has not been stored, by orbit.
  Result<std::vector<JobRecord>> unevaluated_jobs() const;
  std::optional<JobRecord> job(std::uint32_t orbit) const;
  // How many jobs are in each state (without loading their results).
  std::map<std::string, std::int64_t> job_counts() const;

  // --- pages for the API (lib/store/src/pages.cpp) ---

  // Orbits starting in [from, to) with a number above `after`, at most `limit`.
  std::vector<OrbitRecord> orbits_page(std::optional<double> from, std::optional<double> to,
                                       std::optional<std::uint32_t> after, std::size_t limit) const;
  // A unit's attitude samples in [from, to) with a time above `after`, at most `limit`.
  std::vector<telemetry::AttitudeSample> samples_page(const std::string& unit, std::optional<double> from,
                                                     std::optional<double> to, std::optional<double> after,
                                                     std::size_t limit) const;
  // Each unit with its number of stored attitude samples.
  std::vector<std::pair<std::string, std::int64_t>> units() const;

  // --- alerts (lib/store/src/alerts.cpp; the rules are in lib/alerts) ---

  // For each request, reads the track and the open alert of its key, asks its
  // decision what to do, and writes the track, the alert, its event and (when the step
  // notifies) one outbox row per URL; all requests in one transaction, so an
  // evaluation is stored whole or not at all. Returns the transitions (none for kNone).
  // With `evaluated_job`, that orbit's job is marked evaluated in the same transaction.
  Result<std::vector<AlertTransition>> step_alerts(const std::vector<AlertRequest>& requests,
                                                   std::optional<std::uint32_t> orbit,
                                                   const std::vector<std::string>& webhook_urls, double now_unix,
                                                   std::optional<std::uint32_t> evaluated_job = std::nullopt);
  // The link alert rules' open window of each link (link::counters_json text).
  Result<bool> save_link_window(const std::string& link, const std::string& counters_json, double now_unix);
  Result<std::map<std::string, std::string>> link_windows() const;
  std::vector<AlertRecord> alerts(const AlertFilter& filter) const;
  std::optional<AlertRecord> alert(std::int64_t id) const;
  std::vector<AlertEvent> alert_events(std::int64_t alert_id) const;
  std::optional<AlertEvent> alert_event(std::int64_t event_id) const;
  std::vector<Delivery> deliveries(std::int64_t alert_id) const;
  // Acknowledges an open alert; false when there is no such alert, an error when it
  // has cleared.
  Result<bool> ack_alert(std::int64_t id, const std::string& by, const std::string& comment);
  // Shelves an open alert until `until_unix` (unshelves when that is not in the future).
  Result<bool> shelve_alert(std::int64_t id, const std::string& by, double until_unix,
                            const std::string& comment, double now_unix);
  // Open alerts by severity, and deliveries by state.
  std::map<std::string, std::int64_t> open_alert_counts() const;
  std::map<std::string, std::int64_t> delivery_counts() const;

  // The next delivery of each URL (or of `url` only) that is due: one at a time per
  // URL, oldest first, so a receiver sees the events of an alert in order.
  std::vector<Delivery> due_deliveries(double now_unix, const std::string& url = "") const;
  Result<bool> delivery_succeeded(std::int64_t id);
  Result<bool> delivery_failed(std::int64_t id, const std::string& error, double next_attempt_unix);
  // Pending deliveries created before `created_before_unix` are given up as expired.
  Result<std::size_t> expire_deliveries(double created_before_unix);

  // Row counts per table, for tests and summaries.
  std::map<std::string, std::int64_t> table_counts() const;

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace staracc::store
