// SPDX-License-Identifier: Apache-2.0
#pragma once
// The repositories over one connection, SQLite or PostgreSQL (one SQL for both,
// sql.hpp): the store's private classes, one per public interface
// (lib/store/include/staracc/store/). Internal to the store.

#include <optional>
#include <string>
#include <string_view>

#include "sql.hpp"
#include "staracc/core/time.hpp"
#include "staracc/store/store.hpp"

namespace staracc::store {

// The wall clock as ISO 8601 UTC, for the store's *_at columns.
inline std::string now_iso() { return format_iso8601(unix_now()); }

// One mission's SQL: each `{mission}` in the text becomes the mission's id. The id is
// the store's own integer (the mission table's), never text from outside, so it is
// written into the statement rather than bound: each statement keeps its parameter
// numbers, and each mission's statements are prepared apart. Every query of a
// mission's rows (units, dual samples, orbits, jobs, commit log, alerts) goes
// through it.
std::string scoped(std::string_view text, std::int64_t mission);

// A statement prepared on first use and kept for the connection's life.
class CachedStatement {
 public:
  explicit CachedStatement(std::string text) : text_(std::move(text)) {}
  Result<sql::Statement*> get(const sql::Database& db);

 private:
  std::string text_;
  std::optional<sql::Statement> statement_;
};

// An orbit row in the column order of kOrbitColumns.
inline constexpr const char* kOrbitColumns =
    "id, number, start, \"end\", first_arg_lat_deg, partial, complete, data_mark, changed_at";
OrbitRecord orbit_of(const sql::Statement& s);

class SqlSamples final : public SampleRepository {
 public:
  SqlSamples(sql::Database& db, std::int64_t mission);
  Result<std::unique_ptr<IngestWriter>> begin_ingest(const mission::MissionDictionary& mission,
                                                     const std::string& source_name,
                                                     const std::string& kind,
                                                     std::optional<std::int64_t> size_bytes,
                                                     std::size_t batch_rows) override;
  using SampleRepository::begin_ingest;
  Result<std::vector<SourceInfo>> sources() const override;
  Result<std::vector<RawCheckpoint>> raw_checkpoints() const override;
  Result<void> load_interval(std::optional<double> from, std::optional<double> to,
                             analysis::IntervalInput& into) const override;
  using SampleRepository::load_interval;
  Result<std::vector<telemetry::AttitudeSample>> attitude_page(const std::string& unit,
                                                               std::optional<double> from,
                                                               std::optional<double> to,
                                                               std::optional<double> after,
                                                               std::size_t limit) const override;
  Result<std::vector<std::pair<std::string, std::int64_t>>> units() const override;

 private:
  sql::Database& db_;
  std::int64_t mission_;
  // load_interval's queries, prepared once per connection: a year's reprocessing runs
  // them 5 500 times.
  mutable CachedStatement unit_list_, attitude_of_unit_, aux_of_unit_, attitude_size_, aux_size_,
      dual_in_interval_;
};

class SqlOrbits final : public OrbitRepository {
 public:
  SqlOrbits(sql::Database& db, std::int64_t mission);
  Result<std::size_t> refresh(const OrbitRules& rules, double now_unix) override;
  Result<std::vector<OrbitRecord>> all() const override;
  Result<std::optional<OrbitRecord>> find(OrbitId id) const override;
  Result<std::vector<OrbitRecord>> numbered(std::uint32_t number) const override;
  Result<std::vector<OrbitRecord>> page(std::optional<double> from, std::optional<double> to,
                                        std::optional<double> after_start, std::size_t limit,
                                        bool newest_first) const override;
  Result<std::vector<CounterEvent>> counter_events() const override;

 private:
  sql::Database& db_;
  std::int64_t mission_;
  mutable CachedStatement by_id_;  // the API's hot path
};

class SqlJobs final : public JobQueue {
 public:
  SqlJobs(sql::Database& db, std::int64_t mission);
  Result<std::size_t> queue_settled(double settle_s, double now_unix) override;
  Result<std::size_t> queue_all_settled(double settle_s, double now_unix) override;
  Result<std::optional<JobRecord>> queue(OrbitId orbit) override;
  Result<std::size_t> requeue_interrupted() override;
  Result<std::optional<JobRecord>> claim(double lease_s) override;
  using JobQueue::claim;
  Result<std::size_t> renew_leases(double lease_s) override;
  Result<void> finish(const JobRecord& claimed, std::int64_t data_mark,
                      const std::string& result_json, double duration_s) override;
  Result<void> fail(const JobRecord& claimed, const std::string& reason,
                    double duration_s) override;
  Result<std::vector<JobRecord>> all() const override;
  Result<std::optional<JobRecord>> find(OrbitId orbit) const override;
  Result<std::vector<JobRecord>> unevaluated() const override;
  Result<std::vector<JobRecord>> latest_done(std::size_t limit) const override;
  Result<std::map<JobState, std::int64_t>> counts() const override;

 private:
  sql::Database& db_;
  std::int64_t mission_;
  mutable CachedStatement by_orbit_;  // the API's hot path
};

class SqlAlerts final : public AlertRepository {
 public:
  SqlAlerts(sql::Database& db, std::int64_t mission) : db_(db), mission_(mission) {}
  Result<std::unique_ptr<AlertEvaluation>> begin_evaluation(
      std::optional<std::uint32_t> orbit, const std::vector<std::string>& webhook_urls,
      double now_unix) override;
  Result<void> save_link_window(const std::string& link, const telemetry::LinkCounters& counters,
                                double now_unix) override;
  Result<std::map<std::string, telemetry::LinkCounters>> link_windows() const override;
  Result<std::vector<AlertRecord>> list(const AlertFilter& filter) const override;
  Result<std::optional<AlertRecord>> find(std::int64_t id) const override;
  Result<std::vector<AlertEvent>> events(std::int64_t alert_id) const override;
  Result<std::optional<AlertEvent>> event(std::int64_t event_id) const override;
  Result<std::optional<AlertRecord>> ack(std::int64_t id, const std::string& by,
                                         const std::string& comment) override;
  Result<std::optional<AlertRecord>> shelve(std::int64_t id, const std::string& by,
                                            double until_unix, const std::string& comment,
                                            double now_unix) override;
  Result<std::map<Severity, std::int64_t>> open_counts() const override;

 private:
  template <class Act>
  Result<std::optional<AlertRecord>> on_open_alert(std::int64_t id, Act act);

  sql::Database& db_;
  std::int64_t mission_;
};

class SqlOutbox final : public Outbox {
 public:
  SqlOutbox(sql::Database& db, std::int64_t mission) : db_(db), mission_(mission) {}
  Result<std::vector<Delivery>> of_alert(std::int64_t alert_id) const override;
  Result<std::vector<Delivery>> due(double now_unix, const std::string& url) const override;
  Result<void> succeeded(std::int64_t id) override;
  Result<void> failed(std::int64_t id, const std::string& error, double next_attempt_unix) override;
  Result<std::size_t> expire(double created_before_unix) override;
  Result<std::map<DeliveryState, std::int64_t>> counts() const override;

 private:
  sql::Database& db_;
  std::int64_t mission_;
};

// Rows of a query as a vector, each read by `of`; `bind` binds its parameters.
template <class T, class Of, class Bind>
Result<std::vector<T>> all_rows(const sql::Database& db, const std::string& text, Of of,
                                Bind bind) {
  auto s = sql::Statement::prepare(db, text);
  if (!s) return s.failure();
  bind(s.value());
  std::vector<T> out;
  if (auto r = s.value().each_row([&](const sql::Statement& row) { out.push_back(of(row)); }); !r) {
    return r.failure();
  }
  return out;
}
template <class T, class Of>
Result<std::vector<T>> all_rows(const sql::Database& db, const std::string& text, Of of) {
  return all_rows<T>(db, text, of, [](sql::Statement&) {});
}

// The id an INSERT … RETURNING id gave (on both backends, no last_insert_rowid()).
inline Result<std::int64_t> inserted_id(sql::Statement& insert) {
  auto id = insert.first_row([](const sql::Statement& row) { return row.column_int(0); });
  if (!id) return id.failure();
  if (!id.value()) return make_error("the insert returned no id");
  return *id.value();
}

// "SELECT key, count(*) ... GROUP BY key" as a map.
Result<std::map<std::string, std::int64_t>> counts_of(const sql::Database& db,
                                                      const std::string& text);

// The same with the keys an enum's names: `parse` is the enum's parse_… function. A
// name the enum does not know is left out (the schema's CHECKs admit none).
template <class Enum>
Result<std::map<Enum, std::int64_t>> counts_of(const sql::Database& db, const std::string& text,
                                               std::optional<Enum> (*parse)(std::string_view)) {
  const auto by_name = counts_of(db, text);
  if (!by_name) return by_name.failure();
  std::map<Enum, std::int64_t> out;
  for (const auto& [name, n] : by_name.value()) {
    if (const auto key = parse(name)) out[*key] = n;
  }
  return out;
}

}  // namespace staracc::store
