#pragma once
// The store of decoded downlink and of what is made of it: one connection and a
// repository per concern over it. The connection is an SQLite file in WAL mode (the
// embedded default) or a PostgreSQL database (a postgresql:// URI), each with its
// schema in numbered migrations under schema/sql/ and schema/postgresql/. SQL and its
// dialects stay behind the repositories (lib/store/src/).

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

// Whether a --db value names a PostgreSQL database (a postgresql:// or postgres://
// URI, as libpq reads them) rather than an SQLite file.
bool is_postgres_location(const std::string& location);
// The location for messages and logs: a URI's password replaced by ***.
std::string redacted_location(const std::string& location);

class Store {
 public:
  // Opens or creates the database (an SQLite path, or a postgresql:// URI of a database
  // that exists) and applies the migrations it lacks.
  static Result<Store> open(const std::string& location);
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
