// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's configuration: a JSON file (docs/operations.md, deploy/staracc.json)
// whose settings the command line overrides. Every default works with no file.

#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::daemon {

struct Endpoint {
  std::string host;
  unsigned short port = 0;
  bool operator==(const Endpoint&) const = default;
};

struct ServeConfig {
  std::string db = "staracc.db";
  // Where the API reads (a PostgreSQL streaming replica of db); empty: db. Its writes
  // (acknowledge, shelve, reprocess) and everything else go to db.
  std::string read_db;
  std::string mission;  // empty: the default dictionary
  Endpoint listen{"127.0.0.1", 8080};
  std::optional<Endpoint> tcp_listen;  // stations connect and stream CADUs
  std::vector<Endpoint> tcp_connect;   // stations whose servers we connect to
  std::optional<Endpoint> udp_listen;
  std::string drop_dir;
  bool create_dirs = false;  // make drop_dir if missing (else a missing one is an error)
  // A dropped file is taken once its size and time have not changed for this long.
  double drop_settle_s = 5;
  // Every byte of every live link is archived here before it is decoded; empty for
  // the default, "<db>.raw" beside the database (docs/store.md, "Raw archives").
  std::string raw_dir;
  double settle_s = 300;
  std::size_t http_threads = 2;
  std::size_t workers = 1;  // job threads (each ~5 ms per orbit)
  // The API's tokens, each with a name and a role (lib/api/include/staracc/api/auth.hpp);
  // empty: the API is read-only.
  std::string tokens_file;
  // HTTPS for the API: PEM certificate (chain after it) and key files; empty: HTTP.
  std::string tls_certificate, tls_key;
  std::string log_level = "info";
  std::string log_format = "text";  // or "json": one object per line (journald, Loki)
  // Web origins whose pages may call the API from a browser (CORS), e.g.
  // "https://grafana.example:3000"; "*" for any; none by default.
  std::vector<std::string> cors_origins;
  // The "alerts" object (docs/alerts.md), checked on load and applied over the
  // mission's defaults at start; empty for the defaults.
  std::string alerts_json;
};

// "HOST:PORT" with a port of 0 to 65535; an IPv6 host may be in brackets, "[::1]:8080".
Result<Endpoint> parse_endpoint(const std::string& text, const std::string& key);

// Reads a config file; unknown keys and wrong types are refused with the key named.
Result<ServeConfig> load_config(const std::string& path);
// The same from the file's text; `path` names it in the errors.
Result<ServeConfig> parse_config(const std::string& text, const std::string& path);

// What serve checks of the config's paths before it creates or opens anything, and
// check-config the same: db names a file that is or can be made (or a PostgreSQL
// URI), the drop and raw directories are directories.
Result<void> check_paths(const ServeConfig& config);

}  // namespace staracc::daemon
