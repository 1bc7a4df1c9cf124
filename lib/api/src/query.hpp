// SPDX-License-Identifier: Apache-2.0
#pragma once
// The pieces every endpoint uses: JSON replies and errors, and the query string with
// its parameters checked (internal to the API).

#include <charconv>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "staracc/api/handler.hpp"
#include "staracc/core/result.hpp"
#include "staracc/core/time.hpp"

namespace staracc::api {

Response reply(int status, const nlohmann::json& body);
Response error(int status, const std::string& code, const std::string& message);

// A query parameter refused: 400 with the parameter named.
struct BadParameter {
  std::string name, why;
};

// An answer decided deep inside an endpoint (a 404, a 409 with its candidates): the
// route returns it as it is.
struct EarlyAnswer {
  Response response;
};

// The store could not answer: 503 with Retry-After when it is busy or unavailable
// (the client may try again), else 500; the store's own text goes to the log, not to
// the client.
struct StoreFailure {
  std::string what;  // what was being read or written, and the store's error
  ErrorKind kind = ErrorKind::kFailed;
  bool transient() const { return kind == ErrorKind::kBusy || kind == ErrorKind::kUnavailable; }
};

inline StoreFailure store_failure(const std::string& what, const Error& error) {
  return {what + ": " + error.message, error.kind};
}

// The value of a store call, or a StoreFailure naming `what` it was doing.
template <class T>
T from_store(Result<T>&& r, const std::string& what) {
  if (!r) throw store_failure(what, r.failure());
  return std::move(r).value();
}
inline void from_store(Result<void>&& r, const std::string& what) {
  if (!r) throw store_failure(what, r.failure());
}

// The service's connection for reads (connection(false)) and for the API's writes
// (connection(true)), for the handlers: a failure leaves as a StoreFailure, which the
// router turns into the 503 or 500 answer.
inline store::Store& read_store(ServiceView& s) {
  return *from_store(s.connection(false), "the store");
}
inline store::Store& write_store(ServiceView& s) {
  return *from_store(s.connection(true), "the store");
}

std::string percent_decode(std::string_view s);
// A query value as a URL carries it: unreserved characters as they are, the others
// %XX (RFC 3986 §2.3), for the Link headers of CSV pages.
std::string percent_encode(const std::string& v);
// A CSV cell: a number in full (%.17g), or text quoted where it must be (RFC 4180:
// a comma, a quote or a line break in it; quotes doubled).
std::string csv_number(double v);
std::string csv_text(std::string_view v);

class Query {
 public:
  // The parameters of a query string (after the '?'). Refused: a name or value that
  // is not UTF-8 once decoded (JSON cannot carry it, and no parameter takes one), and
  // a parameter given twice (which one would count?).
  static Result<Query> parse(std::string_view q);

  // Unknown parameters are an error, not silently ignored (a typo would be).
  std::optional<BadParameter> only(std::initializer_list<const char*> allowed) const {
    const std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& [k, v] : params_) {
      if (!ok.count(k)) return BadParameter{k, "unknown parameter"};
    }
    return std::nullopt;
  }

  std::optional<double> time(const char* name) const {
    auto it = params_.find(name);
    if (it == params_.end() || it->second.empty()) return std::nullopt;
    auto t = parse_time(it->second);
    if (!t) throw BadParameter{name, t.error()};
    return t.value();
  }

  // A whole number from `min` to `max`, `fallback` when the parameter is not given.
  std::size_t whole_number(const char* name, std::size_t fallback, std::size_t min,
                           std::size_t max) const {
    auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    std::size_t v = 0;
    const auto& s = it->second;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || p != s.data() + s.size() || v < min || v > max) {
      throw BadParameter{
          name, "give a whole number from " + std::to_string(min) + " to " + std::to_string(max)};
    }
    return v;
  }

  std::size_t limit(const ApiOptions& o) const {
    return whole_number("limit", o.default_limit, 1, o.max_limit);
  }

  std::string text(const char* name, const std::string& fallback = "") const {
    auto it = params_.find(name);
    return it == params_.end() ? fallback : it->second;
  }

  bool has(const char* name) const { return params_.count(name) != 0; }

  // mission=, which every endpoint takes (the store's mission to read; docs/operations.md
  // "The API"): taken out of the parameters by the router, so that the endpoints' own
  // checks (only()) need not name it, and kept for the Link of a CSV page.
  void take_mission() {
    if (auto it = params_.find("mission"); it != params_.end()) {
      mission_ = it->second;
      params_.erase(it);
    }
  }
  const std::string& mission() const { return mission_; }

 private:
  std::map<std::string, std::string> params_;
  std::string mission_;
};

// A CSV answer, as an attachment named `file` (staracc-<file>.csv; a character a file
// name should not hold becomes '_').
Response csv_attachment(std::string body, const std::string& file);
// Names the next page of a CSV answer in a Link header (RFC 8288): `path` with
// format=csv, the query's `kept` parameters as the client sent them, and `cursor`.
void link_next_csv_page(Response& res, const std::string& path,
                        std::initializer_list<const char*> kept, const Query& q,
                        const std::string& cursor);

}  // namespace staracc::api
