// SPDX-License-Identifier: Apache-2.0
#include "console.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>
#include <string>

#include "console_assets.hpp"
#include "query.hpp"

namespace staracc::api {
namespace {

const ConsoleAsset* asset_at(std::string_view path) {
  const auto assets = console_assets();
  const auto it = std::find_if(assets.begin(), assets.end(),
                               [path](const ConsoleAsset& a) { return a.path == path; });
  return it == assets.end() ? nullptr : &*it;
}

bool all_digits(std::string_view s) {
  return !s.empty() && s.size() <= 10 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The console's pages, each a URL of its own (the browser routes them: web/src/main.js).
bool is_page(std::string_view path) {
  if (path == "/" || path == "/alerts" || path == "/links") return true;
  for (const std::string_view prefix : {"/orbits/", "/alerts/"}) {
    if (!path.starts_with(prefix)) continue;
    std::string_view rest = path.substr(prefix.size());
    if (prefix == "/orbits/" && rest.starts_with('@')) rest.remove_prefix(1);  // an orbit's id
    if (all_digits(rest)) return true;
  }
  return false;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Each element of a comma-separated header list, trimmed.
template <class F>
void for_each_element(std::string_view list, F&& f) {
  while (!list.empty()) {
    const auto comma = list.find(',');
    f(trim(list.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
}

// Accept-Encoding gives gzip a weight above 0 (RFC 9110 §12.5.3): named as gzip (or
// x-gzip), or else through "*", which stands only for the codings not named, so
// "gzip;q=0, *" refuses it.
bool accepts_gzip(std::string_view accept_encoding) {
  std::optional<bool> named, any;
  for_each_element(accept_encoding, [&named, &any](std::string_view e) {
    const auto semi = e.find(';');
    const std::string coding = lower(trim(e.substr(0, semi)));
    if (coding != "gzip" && coding != "x-gzip" && coding != "*") return;
    bool zero = false;
    if (semi != std::string_view::npos) {
      const std::string params = lower(e.substr(semi + 1));
      const auto q = params.find("q=");
      if (q != std::string::npos) zero = std::strtod(params.c_str() + q + 2, nullptr) <= 0;
    }
    std::optional<bool>& which = coding == "*" ? any : named;
    which = which.value_or(false) || !zero;
  });
  return named.value_or(any.value_or(false));
}

// If-None-Match holds the ETag, weakly compared (RFC 9110 §13.1.2), or is "*".
bool etag_matches(std::string_view if_none_match, std::string_view etag) {
  bool match = false;
  for_each_element(if_none_match, [&](std::string_view tag) {
    if (tag.starts_with("W/")) tag.remove_prefix(2);
    match = match || tag == "*" || tag == etag;
  });
  return match;
}

}  // namespace

std::optional<Response> console_answer(std::string_view path, const Request& request) {
  const bool asset_path = path.starts_with("/assets/");
  if (!asset_path && !is_page(path)) return std::nullopt;
  const ConsoleAsset* asset = asset_at(asset_path ? path : "/assets/index.html");
  if (!asset) return error(404, "not_found", "no such console file: " + std::string(path));
  Response res(200, std::string(asset->content_type), "");
  res.headers = {{"ETag", std::string(asset->etag)},
                 {"Cache-Control", "no-cache"},
                 {"Vary", "Accept-Encoding"},
                 {"X-Content-Type-Options", "nosniff"}};
  if (!asset_path) {
    // Only the console's own files and API; no page may frame it.
    res.headers.emplace_back("Content-Security-Policy",
                             "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  }
  if (etag_matches(request.if_none_match, asset->etag)) {
    res.status = 304;
    return res;
  }
  if (accepts_gzip(request.accept_encoding) && asset->gzip.size() < asset->body.size()) {
    res.body = std::string(asset->gzip);
    res.headers.emplace_back("Content-Encoding", "gzip");
  } else {
    res.body = std::string(asset->body);
  }
  return res;
}

}  // namespace staracc::api
