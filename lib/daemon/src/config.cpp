// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/config.hpp"

#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "staracc/alerts/rules.hpp"
#include "staracc/store/store.hpp"

namespace staracc::daemon {

Result<Endpoint> parse_endpoint(const std::string& text, const std::string& key) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0)
    return make_error(key + ": '" + text + "' is not HOST:PORT");
  unsigned port = 0;
  const char* b = text.data() + colon + 1;
  const char* e = text.data() + text.size();
  const auto [p, ec] = std::from_chars(b, e, port);
  if (ec != std::errc{} || p != e || port > 65535)
    return make_error(key + ": '" + text + "' has no valid port");
  std::string host = text.substr(0, colon);
  // "[::1]:8080": an IPv6 address in brackets, as in a URL.
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  return Endpoint{host, static_cast<unsigned short>(port)};
}

Result<ServeConfig> load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot open the config file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path);
}

namespace {

using nlohmann::json;

Error setting_error(const std::string& key, const std::string& why) {
  return Error{key + ": " + why};
}

Result<Endpoint> endpoint_of(const json& x, const std::string& key) {
  if (!x.is_string()) return setting_error(key, "must be a \"HOST:PORT\" string");
  return parse_endpoint(x.get<std::string>(), key);
}

// "tls": {"certificate": FILE, "key": FILE}.
Result<void> apply_tls(const json& v, ServeConfig& c) {
  if (!v.is_object()) return setting_error("tls", "must be {\"certificate\": FILE, \"key\": FILE}");
  for (const auto& t : v.items()) {
    if (t.key() != "certificate" && t.key() != "key")
      return setting_error("tls." + t.key(), "unknown setting");
    if (!t.value().is_string() || t.value().get<std::string>().empty())
      return setting_error("tls." + t.key(), "must name a file");
  }
  if (!v.contains("certificate") || !v.contains("key"))
    return setting_error("tls", "needs both certificate and key");
  c.tls_certificate = v["certificate"].get<std::string>();
  c.tls_key = v["key"].get<std::string>();
  return {};
}

// "alerts": checked here against the default dictionary's rules, so a bad setting
// stops the daemon with the file named; applied over the mission's own defaults at
// start.
Result<void> apply_alerts(const json& v, ServeConfig& c) {
  const std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  alerts::AlertConfig check = alerts::default_alert_config(mission::MissionDictionary{});
  if (auto r = alerts::apply_alert_config(text, check); !r) return r;
  c.alerts_json = text;
  return {};
}

// The settings that are one string each.
std::string* text_setting(const std::string& key, ServeConfig& c) {
  return key == "db"            ? &c.db
         : key == "read_db"     ? &c.read_db
         : key == "mission"     ? &c.mission
         : key == "drop_dir"    ? &c.drop_dir
         : key == "raw_dir"     ? &c.raw_dir
         : key == "tokens_file" ? &c.tokens_file
         : key == "log_level"   ? &c.log_level
         : key == "log_format"  ? &c.log_format
                                : nullptr;
}

Result<void> apply_setting(const std::string& key, const json& v, ServeConfig& c) {
  if (std::string* slot = text_setting(key, c)) {
    if (!v.is_string()) return setting_error(key, "must be a string");
    *slot = v.get<std::string>();
    return {};
  }
  if (key == "token") {
    return setting_error(key,
                         "tokens are no longer given here: name a tokens file in \"tokens_file\" "
                         "(docs/operations.md)");
  }
  if (key == "listen" || key == "tcp_listen" || key == "udp_listen") {
    auto e = endpoint_of(v, key);
    if (!e) return e.failure();
    if (key == "listen") c.listen = e.value();
    if (key == "tcp_listen") c.tcp_listen = e.value();
    if (key == "udp_listen") c.udp_listen = e.value();
    return {};
  }
  if (key == "tcp_connect") {
    if (!v.is_array()) return setting_error(key, "must be a list of \"HOST:PORT\" strings");
    for (const auto& x : v) {
      auto e = endpoint_of(x, key);
      if (!e) return e.failure();
      c.tcp_connect.push_back(e.value());
    }
    return {};
  }
  if (key == "cors_origins") {
    if (!v.is_array())
      return setting_error(key, "must be a list of origins such as \"https://grafana.example\"");
    for (const auto& x : v) {
      // An origin is scheme://host[:port], without a path (RFC 6454); "*" is any.
      const std::string o = x.is_string() ? x.get<std::string>() : "";
      const bool origin = (o.starts_with("http://") || o.starts_with("https://")) &&
                          o.find('/', o.find("//") + 2) == std::string::npos;
      if (o != "*" && !origin) {
        return setting_error(key,
                             "each must be \"*\" or an origin, scheme://host[:port] "
                             "without a path, such as \"https://grafana.example:3000\"");
      }
      c.cors_origins.push_back(o);
    }
    return {};
  }
  if (key == "create_dirs") {
    if (!v.is_boolean()) return setting_error(key, "must be true or false");
    c.create_dirs = v.get<bool>();
    return {};
  }
  if (key == "settle_s" || key == "drop_settle_s") {
    if (!v.is_number() || v.get<double>() < 0)
      return setting_error(key, "must be a number of seconds, 0 or more");
    (key == "settle_s" ? c.settle_s : c.drop_settle_s) = v.get<double>();
    return {};
  }
  if (key == "http_threads" || key == "workers") {
    const std::size_t least = key == "workers" ? 0 : 1;  // 0 workers: staracc worker runs them
    if (!v.is_number_unsigned() || v.get<std::size_t>() < least || v.get<std::size_t>() > 64)
      return setting_error(key, "must be a whole number from " + std::to_string(least) + " to 64");
    (key == "workers" ? c.workers : c.http_threads) = v.get<std::size_t>();
    return {};
  }
  if (key == "tls") return apply_tls(v, c);
  if (key == "alerts") return apply_alerts(v, c);
  return setting_error(key, "unknown setting");
}

// The key of the first string of `v` that holds a control character (a CR or LF would
// split a header the daemon writes from it, a log line, or a webhook request), if any.
std::optional<std::string> control_character_at(const json& v, const std::string& key) {
  if (v.is_string()) {
    for (const char ch : v.get_ref<const std::string&>()) {
      const auto byte = static_cast<unsigned char>(ch);
      if (byte < 0x20 || byte == 0x7f) return key;
    }
    return std::nullopt;
  }
  if (v.is_object()) {
    for (const auto& item : v.items()) {
      if (auto at =
              control_character_at(item.value(), key.empty() ? item.key() : key + "." + item.key()))
        return at;
    }
  }
  if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (auto at = control_character_at(v[i], key + "[" + std::to_string(i) + "]")) return at;
    }
  }
  return std::nullopt;
}

}  // namespace

Result<void> check_paths(const ServeConfig& c) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (c.db.empty())
    return make_error(ErrorKind::kInvalidInput,
                      "db: must name an SQLite file or a postgresql:// URI");
  if (!store::is_postgres_location(c.db)) {
    if (fs::is_directory(c.db, ec))
      return make_error(ErrorKind::kInvalidInput,
                        "db: " + c.db + " is a directory, not an SQLite file");
    const fs::path parent = fs::absolute(fs::path(c.db), ec).parent_path();
    if (!fs::is_directory(parent, ec))
      return make_error(ErrorKind::kInvalidInput,
                        "db: " + c.db + ": its directory " + parent.string() + " does not exist");
    if (!fs::exists(c.db, ec) && ::access(parent.c_str(), W_OK) != 0)
      return make_error(ErrorKind::kInvalidInput, "db: " + c.db + ": cannot be made in " +
                                                      parent.string() + " (not writable)");
  }
  if (!c.drop_dir.empty()) {
    if (fs::exists(c.drop_dir, ec) && !fs::is_directory(c.drop_dir, ec))
      return make_error(ErrorKind::kInvalidInput,
                        "drop_dir: " + c.drop_dir + " is a file, not a directory");
    if (!c.create_dirs && !fs::is_directory(c.drop_dir, ec))
      return make_error(
          ErrorKind::kInvalidInput,
          "drop_dir: " + c.drop_dir + ": no such directory (make it, or give --create-dirs)");
  }
  if (!c.raw_dir.empty() && fs::exists(c.raw_dir, ec) && !fs::is_directory(c.raw_dir, ec))
    return make_error(ErrorKind::kInvalidInput,
                      "raw_dir: " + c.raw_dir + " is a file, not a directory");
  return {};
}

Result<ServeConfig> parse_config(const std::string& text, const std::string& path) {
  const auto j = json::parse(text, nullptr, false, /*ignore_comments=*/true);
  if (j.is_discarded() || !j.is_object()) return make_error(path + ": not a JSON object");
  if (auto key = control_character_at(j, ""))
    return make_error(ErrorKind::kInvalidInput,
                      path + ": " + *key + ": must not hold control characters (CR, LF, tab)");
  ServeConfig c;
  for (const auto& item : j.items()) {
    if (auto r = apply_setting(item.key(), item.value(), c); !r) return r.failure().in(path + ": ");
  }
  if (c.log_level != "debug" && c.log_level != "info" && c.log_level != "warning" &&
      c.log_level != "error") {
    return make_error(path + ": log_level: must be debug, info, warning or error");
  }
  if (c.log_format != "text" && c.log_format != "json") {
    return make_error(path + ": log_format: must be text or json");
  }
  return c;
}

}  // namespace staracc::daemon
