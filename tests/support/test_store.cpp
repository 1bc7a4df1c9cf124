// SPDX-License-Identifier: Apache-2.0
#include "test_store.hpp"

#include <libpq-fe.h>
#include <sqlite3.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>

namespace staracc::testing {
namespace {

std::string cluster_socket() {
  const char* dir = std::getenv("STARACC_TEST_POSTGRES");
  if (dir == nullptr || *dir == '\0') return "";
  std::ifstream in(std::filesystem::path(dir) / "socket");
  std::string socket;
  std::getline(in, socket);
  if (socket.empty()) {
    throw std::runtime_error(std::string("STARACC_TEST_POSTGRES=") + dir +
                             ", but no cluster runs there (postgres_cluster.sh start)");
  }
  return socket;
}

void run(PGconn* c, const std::string& sql) {
  PGresult* r = PQexec(c, sql.c_str());
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
  std::string error = ok ? "" : PQresultErrorMessage(r);
  PQclear(r);
  if (!ok) throw std::runtime_error(sql + ": " + error);
}

}  // namespace

bool testing_postgres() {
  const char* dir = std::getenv("STARACC_TEST_POSTGRES");
  return dir != nullptr && *dir != '\0';
}

std::string postgres_uri(const std::string& database) {
  return "postgresql:///" + database + "?host=" + cluster_socket() + "&user=staracc";
}

namespace {

// A connection to the cluster's database `database`; throws when there is none.
PGconn* connect(const std::string& database) {
  PGconn* c = PQconnectdb(postgres_uri(database).c_str());
  if (PQstatus(c) != CONNECTION_OK) {
    std::string error = PQerrorMessage(c);
    PQfinish(c);
    throw std::runtime_error("cannot reach the test cluster: " + error);
  }
  PQsetNoticeProcessor(
      c, [](void*, const char*) {}, nullptr);
  return c;
}

// The database `dir / name` stands for, made by `make` (given the connection and the
// new database's name) on the first call.
template <class Make>
std::string database_for(const std::filesystem::path& dir, const std::string& name, Make make) {
  const std::string path = (dir / name).string();
  static std::mutex mutex;
  static std::map<std::string, std::string> made;
  std::lock_guard lock(mutex);
  if (auto it = made.find(path); it != made.end()) return it->second;
  // The path names the database: the tests' directories are unique per process.
  const std::string database = "t_" + std::to_string(std::hash<std::string>{}(path));
  PGconn* c = connect("postgres");
  try {
    run(c, "DROP DATABASE IF EXISTS " + database);
    make(c, database);
  } catch (...) {
    PQfinish(c);
    throw;
  }
  PQfinish(c);
  return made.emplace(path, postgres_uri(database)).first->second;
}

std::string database_of(const std::string& uri) {
  const auto from = uri.find(":///") + 4;
  return uri.substr(from, uri.find('?') - from);
}

}  // namespace

std::string store_location(const std::filesystem::path& dir, const std::string& name) {
  if (!testing_postgres()) return (dir / name).string();
  return database_for(dir, name, [](PGconn* c, const std::string& database) {
    run(c, "CREATE DATABASE " + database);
  });
}

std::string copy_store(const std::string& from, const std::filesystem::path& dir,
                       const std::string& name) {
  if (!testing_postgres()) {
    std::filesystem::copy_file(from, dir / name, std::filesystem::copy_options::overwrite_existing);
    return (dir / name).string();
  }
  return database_for(dir, name, [&](PGconn* c, const std::string& database) {
    run(c, "CREATE DATABASE " + database + " TEMPLATE " + database_of(from));
  });
}

std::string absent_store_location(const std::filesystem::path& dir, const std::string& name) {
  if (!testing_postgres()) return (dir / name).string();
  // database_for's name, dropped should an earlier run have left it.
  const std::string database =
      "t_" + std::to_string(std::hash<std::string>{}((dir / name).string()));
  PGconn* c = connect("postgres");
  try {
    run(c, "DROP DATABASE IF EXISTS " + database);
  } catch (...) {
    PQfinish(c);
    throw;
  }
  PQfinish(c);
  return postgres_uri(database);
}

void execute_sql(const std::string& location, const std::string& sql) {
  if (!testing_postgres()) {
    sqlite3* db = nullptr;
    if (sqlite3_open(location.c_str(), &db) != SQLITE_OK ||
        sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) {
      std::string error = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close(db);
      throw std::runtime_error(location + ": " + sql + ": " + error);
    }
    sqlite3_close(db);
    return;
  }
  PGconn* c = connect(database_of(location));
  try {
    run(c, sql);
  } catch (...) {
    PQfinish(c);
    throw;
  }
  PQfinish(c);
}

}  // namespace staracc::testing
