// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/webhook.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "staracc/alerts/alert_json.hpp"

namespace staracc::alerts {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct Url {
  std::string host, port, target;
};

Result<Url> parse_url(const std::string& url) {
  constexpr std::string_view scheme = "http://";
  if (url.rfind(scheme, 0) != 0) return make_error(url + ": only http:// URLs are supported");
  const std::string rest = url.substr(scheme.size());
  const auto slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  Url u;
  u.target = slash == std::string::npos ? "/" : rest.substr(slash);
  const auto colon = authority.rfind(':');
  u.host = authority.substr(0, colon);
  u.port = colon == std::string::npos ? "80" : authority.substr(colon + 1);
  if (u.host.empty() || u.port.empty()) return make_error(url + ": no host or port");
  return u;
}

}  // namespace

Result<int> post_json(const std::string& url, const std::string& body,
                      const std::string& idempotency_key, double timeout_s) {
  const auto u = parse_url(url);
  if (!u) return u.failure();
  try {
    net::io_context io;
    tcp::resolver resolver(io);
    beast::tcp_stream stream(io);
    http::request<http::string_body> req{http::verb::post, u.value().target, 11};
    req.set(http::field::host, u.value().host + ":" + u.value().port);
    req.set(http::field::user_agent, "staracc");
    req.set(http::field::content_type, "application/json");
    req.set("Idempotency-Key", idempotency_key);
    req.body() = body;
    req.prepare_payload();
    http::response<http::string_body> res;
    beast::flat_buffer buffer;
    // Asynchronous steps under one deadline: Beast's synchronous calls ignore the
    // stream's timer, and a receiver that accepts and never answers must not hold the
    // outbox.
    beast::error_code result = net::error::timed_out;
    stream.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(timeout_s)));
    resolver.async_resolve(
        u.value().host, u.value().port,
        [&](beast::error_code ec, const tcp::resolver::results_type& r) {
          if (ec) {
            result = ec;
            return;
          }
          stream.async_connect(r, [&](beast::error_code cec, const tcp::endpoint&) {
            if (cec) {
              result = cec;
              return;
            }
            http::async_write(stream, req, [&](beast::error_code wec, std::size_t) {
              if (wec) {
                result = wec;
                return;
              }
              http::async_read(stream, buffer, res,
                               [&](beast::error_code rec, std::size_t) { result = rec; });
            });
          });
        });
    io.run();
    if (result) {
      return make_error(result == beast::error::timeout
                            ? "no answer within " + std::to_string(timeout_s) + " s"
                            : result.message());
    }
    const int status = static_cast<int>(res.result_int());
    beast::error_code ignored;
    stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
    if (status < 200 || status >= 300) return make_error("HTTP " + std::to_string(status));
    return status;
  } catch (const std::exception& e) {
    return make_error(e.what());
  }
}

double retry_delay_s(const DeliveryOptions& options, int failed_attempts) {
  const double d = options.retry_base_s * std::pow(2.0, std::max(0, failed_attempts - 1));
  return std::min(d, options.retry_max_s);
}

Result<std::vector<DeliveryOutcome>> deliver_due(store::Store& store,
                                                 const DeliveryOptions& options, double now_unix,
                                                 const std::string& url) {
  if (auto r = store.outbox().expire(now_unix - options.give_up_after_s); !r) return r.failure();
  auto due = store.outbox().due(now_unix, url);
  if (!due) return due.failure();
  std::vector<DeliveryOutcome> out;
  for (const store::Delivery& d : due.value()) {
    DeliveryOutcome o{d, {}, 0};
    const auto alert = store.alerts().find(d.alert_id);
    const auto event = store.alerts().event(d.event_id);
    if (!alert || !event) return !alert ? alert.failure() : event.failure();
    if (!alert.value() || !event.value()) {
      o.result = make_error("the alert or its event is no longer in the store");
    } else {
      // The orbit's on-board time, when the store still has the orbit.
      std::optional<store::OrbitRecord> orbit;
      if (event.value()->orbit) {
        if (auto found = store.orbits().find(*event.value()->orbit); found) orbit = found.value();
      }
      const std::string body = notification_json(*alert.value(), *event.value(), d.idempotency_key,
                                                 orbit, options.console_url)
                                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      if (auto r = post_json(d.url, body, d.idempotency_key, options.timeout_s); !r)
        o.result = r.failure();
    }
    if (o.result) {
      if (auto r = store.outbox().succeeded(d.id); !r) return r.failure();
    } else {
      o.next_attempt_at = now_unix + retry_delay_s(options, d.attempts + 1);
      if (auto r = store.outbox().failed(d.id, o.result.error(), o.next_attempt_at); !r)
        return r.failure();
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace staracc::alerts
