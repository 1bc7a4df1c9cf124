// SPDX-License-Identifier: Apache-2.0
#include "query.hpp"

#include <cctype>
#include <cstdio>

#include "staracc/core/text.hpp"

namespace staracc::api {

// Text that is not UTF-8 is replaced (U+FFFD), never thrown: an error reply must not
// fail in its turn because it quotes what the client sent.
Response reply(int status, const nlohmann::json& body) {
  return {status, "application/json",
          body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

Result<Query> Query::parse(std::string_view q) {
  Query out;
  while (!q.empty()) {
    const auto amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    if (amp == std::string_view::npos) {
      q = {};
    } else {
      q.remove_prefix(amp + 1);
    }
    if (pair.empty()) continue;  // "a=1&&b=2"
    const auto eq = pair.find('=');
    std::string name = percent_decode(pair.substr(0, eq));
    std::string value = eq == std::string_view::npos ? "" : percent_decode(pair.substr(eq + 1));
    if (!is_valid_utf8(name)) return make_error("a query parameter's name is not UTF-8");
    if (!is_valid_utf8(value)) return make_error(name + ": the value is not UTF-8");
    if (out.params_.count(name) != 0) return make_error(name + ": given more than once");
    out.params_.emplace(std::move(name), std::move(value));
  }
  return out;
}

Response error(int status, const std::string& code, const std::string& message) {
  return reply(status, {{"error", {{"code", code}, {"message", message}}}});
}

std::string percent_decode(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size()) {
      unsigned v = 0;
      const auto [p, ec] = std::from_chars(s.data() + i + 1, s.data() + i + 3, v, 16);
      if (ec == std::errc{} && p == s.data() + i + 3) {
        out += static_cast<char>(v);
        i += 2;
      } else {
        out += s[i];
      }
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string percent_encode(const std::string& v) {
  std::string out;
  char hex[4];
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += c;
    } else {
      std::snprintf(hex, sizeof hex, "%%%02X", u);
      out += hex;
    }
  }
  return out;
}

std::string csv_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string csv_text(std::string_view v) {
  if (v.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(v);
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

Response csv_attachment(std::string body, const std::string& file) {
  std::string name = file;
  for (char& c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '-' && c != '_') c = '_';
  }
  Response res(200, "text/csv; charset=utf-8", std::move(body));
  res.headers.emplace_back("Content-Disposition",
                           "attachment; filename=\"staracc-" + name + ".csv\"");
  return res;
}

void link_next_csv_page(Response& res, const std::string& path,
                        std::initializer_list<const char*> kept, const Query& q,
                        const std::string& cursor) {
  std::string link = "<" + path + "?format=csv";
  for (const char* k : kept) {
    if (q.has(k)) link += std::string("&") + k + "=" + percent_encode(q.text(k));
  }
  if (!q.mission().empty()) link += "&mission=" + percent_encode(q.mission());
  res.headers.emplace_back("Link", link + "&cursor=" + cursor + ">; rel=\"next\"");
}

}  // namespace staracc::api
