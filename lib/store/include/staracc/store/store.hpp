#pragma once
// The store of decoded downlink and of what is made of it: one connection (SQLite in
// WAL mode, the schema in numbered migrations under schema/sql/) and a repository per
// concern over it. The repositories are the interface a second backend implements;
// SQL and its dialect stay behind them (lib/store/src/sqlite_*.cpp).

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "staracc/core/result.hpp"
#include "staracc/store/alert_repository.hpp"
#include "staracc/store/jobs.hpp"
#include "staracc/store/orbits.hpp"
#include "staracc/store/outbox.hpp"
#include "staracc/store/samples.hpp"

namespace staracc::store {

class Store {
 public:
  // Opens or creates the database and applies the migrations it lacks.
  static Result<Store> open(const std::string& path);
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  int schema_version() const;

  SampleRepository& samples();
  const SampleRepository& samples() const;
  OrbitRepository& orbits();
  const OrbitRepository& orbits() const;
  JobQueue& jobs();
  const JobQueue& jobs() const;
  AlertRepository& alerts();
  const AlertRepository& alerts() const;
  Outbox& outbox();
  const Outbox& outbox() const;

  // Row counts of the sample tables, for tests and summaries.
  Result<std::map<std::string, std::int64_t>> table_counts() const;

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace staracc::store
