// SPDX-License-Identifier: Apache-2.0
#include "http_session.hpp"

#include <ctime>

namespace staracc::api::http_session {

bool framing_is_plain(const http::request<http::string_body>& req) {
  const auto te = req.find(http::field::transfer_encoding);
  if (te == req.end()) return true;
  return beast::iequals(te->value(), "chunked");
}

std::string http_date() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  static constexpr const char* kDays[] = {"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};
  static constexpr const char* kMonths[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                            "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  char b[40];
  std::snprintf(b, sizeof b, "%s, %02d %s %04d %02d:%02d:%02d GMT", kDays[utc.tm_wday], utc.tm_mday,
                kMonths[utc.tm_mon], utc.tm_year + 1900, utc.tm_hour, utc.tm_min, utc.tm_sec);
  return b;
}

Response protocol_error(beast::error_code ec) {
  int status = 400;
  std::string message = "the request is not valid HTTP/1.1: " + ec.message();
  if (ec == http::error::body_limit) {
    status = 413;
    message = "the request body is over the size limit";
  } else if (ec == http::error::header_limit) {
    status = 431;
    message = "the request's header is over 8 kB";
  } else if (ec == http::error::buffer_overflow) {
    status = 431;
    message = "a chunk header or the trailer is over 32 kB";
  }
  return error(status, status == 400 ? "bad_request" : "too_large", message);
}

void restrict_tls_versions(net::ssl::context& tls) {
  tls.set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                  net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                  net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
}

Response too_many_held() {
  Response busy = error(503, "busy",
                        "the server holds too many answers that their clients have not read; "
                        "try again shortly");
  busy.headers.emplace_back("Retry-After", "5");
  return busy;
}

}  // namespace staracc::api::http_session
