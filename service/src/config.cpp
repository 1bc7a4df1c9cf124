#include "config.hpp"

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "staracc/alerts/rules.hpp"

namespace staracc::service {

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
  return Endpoint{text.substr(0, colon), static_cast<unsigned short>(port)};
}

Result<ServeConfig> load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot open the config file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path);
}

Result<ServeConfig> parse_config(const std::string& text, const std::string& path) {
  const auto j = nlohmann::json::parse(text, nullptr, false, /*ignore_comments=*/true);
  if (j.is_discarded() || !j.is_object()) return make_error(path + ": not a JSON object");
  ServeConfig c;
  auto fail = [&](const std::string& key, const std::string& why) {
    return make_error(path + ": " + key + ": " + why);
  };
  for (const auto& item : j.items()) {
    // Named: lambdas below use them (clang 14 cannot capture structured bindings).
    const std::string& key = item.key();
    const nlohmann::json& v = item.value();
    auto text_of = [&]() -> Result<std::string> {
      if (!v.is_string()) return fail(key, "must be a string");
      return v.get<std::string>();
    };
    auto endpoint_of = [&](const nlohmann::json& x) -> Result<Endpoint> {
      if (!x.is_string()) return fail(key, "must be a \"HOST:PORT\" string");
      auto e = parse_endpoint(x.get<std::string>(), key);
      if (!e) return make_error(path + ": " + e.error());
      return e;
    };
    if (key == "db" || key == "mission" || key == "drop_dir" || key == "raw_dir" ||
        key == "tokens_file" || key == "log_level") {
      auto s = text_of();
      if (!s) return Error{s.error()};
      (key == "db"            ? c.db
       : key == "mission"     ? c.mission
       : key == "drop_dir"    ? c.drop_dir
       : key == "raw_dir"     ? c.raw_dir
       : key == "tokens_file" ? c.tokens_file
                              : c.log_level) = s.value();
    } else if (key == "token") {
      return fail(key,
                  "tokens are no longer given here: name a tokens file in \"tokens_file\" "
                  "(docs/operations.md)");
    } else if (key == "listen" || key == "tcp_listen" || key == "udp_listen") {
      auto e = endpoint_of(v);
      if (!e) return Error{e.error()};
      if (key == "listen") c.listen = e.value();
      if (key == "tcp_listen") c.tcp_listen = e.value();
      if (key == "udp_listen") c.udp_listen = e.value();
    } else if (key == "tcp_connect") {
      if (!v.is_array()) return fail(key, "must be a list of \"HOST:PORT\" strings");
      for (const auto& x : v) {
        auto e = endpoint_of(x);
        if (!e) return Error{e.error()};
        c.tcp_connect.push_back(e.value());
      }
    } else if (key == "settle_s") {
      if (!v.is_number() || v.get<double>() < 0)
        return fail(key, "must be a number of seconds, 0 or more");
      c.settle_s = v.get<double>();
    } else if (key == "http_threads" || key == "workers") {
      if (!v.is_number_unsigned() || v.get<std::size_t>() == 0 || v.get<std::size_t>() > 64) {
        return fail(key, "must be a whole number from 1 to 64");
      }
      (key == "workers" ? c.workers : c.http_threads) = v.get<std::size_t>();
    } else if (key == "tls") {
      if (!v.is_object()) return fail(key, "must be {\"certificate\": FILE, \"key\": FILE}");
      for (const auto& t : v.items()) {
        if (t.key() != "certificate" && t.key() != "key")
          return fail("tls." + t.key(), "unknown setting");
        if (!t.value().is_string() || t.value().get<std::string>().empty())
          return fail("tls." + t.key(), "must name a file");
      }
      if (!v.contains("certificate") || !v.contains("key"))
        return fail(key, "needs both certificate and key");
      c.tls_certificate = v["certificate"].get<std::string>();
      c.tls_key = v["key"].get<std::string>();
    } else if (key == "alerts") {
      // Checked here against the default dictionary's rules, so a bad setting stops the
      // daemon with the file named; applied over the mission's own defaults at start.
      alerts::AlertConfig check = alerts::default_alert_config(mission::MissionDictionary{});
      if (auto r = alerts::apply_alert_config(
              v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), check);
          !r)
        return make_error(path + ": " + r.error());
      c.alerts_json = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    } else {
      return fail(key, "unknown setting");
    }
  }
  if (c.log_level != "debug" && c.log_level != "info" && c.log_level != "warning" &&
      c.log_level != "error") {
    return fail("log_level", "must be debug, info, warning or error");
  }
  return c;
}

}  // namespace staracc::service
