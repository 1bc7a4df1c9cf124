// SPDX-License-Identifier: Apache-2.0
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
#include <vector>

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

// How Store::open takes the mission it is asked for.
enum class MissionUse : std::uint8_t {
  kCreate,   // a process that writes the mission's data: the mission is made if new
  kExisting  // a reader: the mission must be in the store
};

// A store holds one or several missions (a constellation's satellites); each Store
// object reads and writes one of them, and every repository it hands out sees only
// that mission's units, samples, orbits, jobs and alerts. A mission is named by its
// dictionary's "mission" (mission::MissionDictionary::mission).
class Store {
 public:
  // Opens or creates the database (an SQLite path, or a postgresql:// URI of a database
  // that exists), applies the migrations it lacks, and takes the mission named:
  // - none (""): the store's only mission; an error when it holds several;
  // - a name: that mission. A store whose only mission has no name yet (made before
  //   missions were, or by a process that named none) is that one's, and kCreate
  //   gives it the name. Otherwise kCreate makes the mission and kExisting is an
  //   error naming the missions there are.
  static Result<Store> open(const std::string& location, const std::string& mission = {},
                            MissionUse use = MissionUse::kCreate);
  // For a process that writes a mission's data (ingest, serve, process, worker): the
  // mission the dictionary names, by `use`, with the dictionary recorded.
  static Result<Store> open(const std::string& location,
                            const mission::MissionDictionary& dictionary,
                            MissionUse use = MissionUse::kCreate);
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  int schema_version() const;
  // Whether the store's file is sound: SQLite's PRAGMA quick_check (the pages and the
  // tables' structure, in about the time of reading the file once) or with `full`
  // PRAGMA integrity_check (every index against its table too). A damaged store is a
  // kCorrupt error naming the first problems and what to do. PostgreSQL checks its own
  // pages (data checksums, when the cluster has them): nothing to do here.
  Result<void> check(bool full = false) const;
  // The same of a store's file, whatever its missions, without migrating it.
  static Result<void> check_location(const std::string& location, bool full);
  // The connection is known to be lost (a PostgreSQL server that restarted): open a
  // new Store to go on. Costs no round trip; an SQLite store is never lost.
  bool connection_lost() const;
  // The mission this object reads and writes ('' while unnamed).
  const std::string& mission() const;
  // Every mission of the store, by name, sorted.
  Result<std::vector<std::string>> missions() const;
  // The dictionary JSON the mission's writer last registered (kCreate with
  // `dictionary_json`), or '' when none did.
  Result<std::string> mission_dictionary(const std::string& mission) const;
  // Records the dictionary the mission is written with, so that a reader without it
  // (the API of another mission's daemon) can describe the mission.
  Result<void> register_dictionary(const std::string& dictionary_json);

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
