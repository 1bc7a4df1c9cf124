// SPDX-License-Identifier: Apache-2.0
#pragma once
// One HTTP connection of the server (internal to lib/api): read a request, answer it,
// again until the client closes; plain or TLS. A template on its stream, so that the
// server runs it over TCP (beast::tcp_stream) and the fuzz target over an in-memory
// stream (tests/fuzz/fuzz_http.cpp) with the same code. Included by http_server.cpp
// and that target only: it holds Beast.

#include <algorithm>
#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "query.hpp"
#include "staracc/api/handler.hpp"
#include "staracc/api/http_server.hpp"

namespace staracc::api::http_session {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

// What the sessions of one server share.
struct Shared {
  Shared(ServiceView& s, ApiOptions a, ServerOptions o)
      : service(s), api(std::make_shared<const ApiOptions>(std::move(a))), server(std::move(o)) {}
  ServiceView& service;
  // Swapped whole by a reload; each request answers with the options of its start.
  std::atomic<std::shared_ptr<const ApiOptions>> api;
  ServerOptions server;
  HttpMetrics metrics;
  std::optional<net::ssl::context> tls;  // set when the server speaks HTTPS
  net::thread_pool* analysis_pool = nullptr;
  std::atomic<std::size_t> analyses_in_flight{0};  // running or waiting for a thread
};

// A trailer or a chunk header must fit in what the session buffers of the request
// beyond its body. Beast's fields refuse a value of 64 KiB or more by throwing, and
// nothing else bounds a trailer (Boost 1.74), so the bound is below that: a longer
// one is a 431, never an exception.
constexpr std::size_t kMaxBufferedRequest = std::size_t{32} * 1024;

// Whether a request's framing is one the server reads unambiguously (RFC 9112 §6.1):
// no Transfer-Encoding, or exactly "chunked". Anything else ("chunked, gzip",
// "xchunked") Beast would read as a request without a body, and the bytes after it as
// the next request; so it is refused and the connection closed.
bool framing_is_plain(const http::request<http::string_body>& req);

// The Date header (RFC 9110 §5.6.7): "Tue, 15 Dec 2026 14:05:42 GMT".
std::string http_date();

// The answer to a request that cannot be read: 400, or 413/431 for the limits.
Response protocol_error(beast::error_code ec);

// The answer while the held answers are over their bound: 503 with Retry-After.
Response too_many_held();

// The server side of TLS as the server speaks it: TLS 1.2 and above only.
void restrict_tls_versions(net::ssl::context& tls);

// How a session's lowest layer is timed and half-closed. TCP's is here; the fuzz
// target gives its in-memory stream's.
template <class Lowest>
struct Transport;

template <>
struct Transport<beast::tcp_stream> {
  static void expires_after(beast::tcp_stream& s, int seconds) {
    s.expires_after(std::chrono::seconds(seconds));
  }
  static void shutdown_send(beast::tcp_stream& s) {
    beast::error_code ec;
    s.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
  }
};

template <class Stream>
struct IsTls : std::false_type {};
template <class Next>
struct IsTls<beast::ssl_stream<Next>> : std::true_type {};

// One connection: read a request, answer it, again until the client closes. The same
// for plain TCP and for TLS, which first shakes hands and last says close_notify.
template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
 public:
  static constexpr bool kTls = IsTls<Stream>::value;
  using Lowest =
      std::remove_reference_t<decltype(beast::get_lowest_layer(std::declval<Stream&>()))>;

  // `peer`: the client's address and port, for the access log.
  Session(Stream&& stream, std::string peer, Shared& shared)
      : peer_(std::move(peer)), stream_(std::move(stream)), shared_(shared) {}
  ~Session() { release(); }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void run() {
    net::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
      if constexpr (kTls) {
        self->arm_timeout();
        self->stream_.async_handshake(net::ssl::stream_base::server, [self](beast::error_code ec) {
          if (!ec) self->read();  // a failed handshake: nothing to answer in HTTP
        });
      } else {
        self->read();
      }
    });
  }

 private:
  // Every read and write ends at the timeout: a client that stops sending, or stops
  // reading its answer, is cut off and its memory freed.
  void arm_timeout() {
    Transport<Lowest>::expires_after(beast::get_lowest_layer(stream_), shared_.server.timeout_s);
  }

  void read() {
    parser_.emplace();
    parser_->body_limit(shared_.server.body_limit);
    arm_timeout();
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&Session::on_read, this->shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    head_ = false;
    if (ec == http::error::end_of_stream || ec == http::error::partial_message) return close();
    if (ec && ec.category() == http::make_error_code(http::error::bad_target).category()) {
      // The request cannot be parsed: answer why before closing (RFC 9112 §2.2), as a
      // client and its operator deserve better than a reset.
      shared_.metrics.record(400, 0);
      return answer(protocol_error(ec), /*keep_alive=*/false, 11);
    }
    if (ec) return;  // timeout, reset: nothing to answer
    const auto started = std::chrono::steady_clock::now();
    auto& req = parser_->get();
    if (!framing_is_plain(req)) {
      shared_.metrics.record(400, 0);
      return answer(
          error(400, "bad_request", "Transfer-Encoding other than \"chunked\" is not accepted"),
          /*keep_alive=*/false, 11);
    }
    // origin-form (RFC 9112 §3.2.1): a path from "/", or "*" for OPTIONS.
    if (!req.target().starts_with('/') &&
        !(req.method() == http::verb::options && req.target() == "*")) {
      shared_.metrics.record(400, 0);
      return answer(error(400, "bad_request", "the request target must start with '/'"),
                    /*keep_alive=*/false, 11);
    }
    Request r{std::string(req.method_string()),
              std::string(req.target()),
              std::move(req.body()),
              std::string(req[http::field::authorization]),
              next_request_id(),
              std::string(req[http::field::origin]),
              std::string(req[http::field::if_none_match]),
              std::string(req[http::field::accept_encoding])};
    head_ = req.method() == http::verb::head;
    if (shared_.service.wants_access_log()) {
      access_ = r.id + " " + peer_ + " " + r.method + " " + r.target;
      started_ = started;
    } else {
      access_.clear();
    }
    const bool keep_alive = req.keep_alive();
    const unsigned version = req.version();
    if (shared_.metrics.answers_held_bytes.load() >= shared_.server.answers_memory_limit &&
        !is_probe(r)) {
      shared_.metrics.record(503, 0);
      return answer(too_many_held(), keep_alive, version);
    }
    if (is_computed(r))
      return analyse_off_the_io_thread(std::move(r), keep_alive, version, started);
    Response res = handle_request(r, shared_.service, *shared_.api.load(), &shared_.metrics);
    shared_.metrics.record(
        res.status,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    answer(std::move(res), keep_alive, version);
  }

  // An analysis of up to a week of samples takes seconds, an orbit's series some
  // milliseconds: they run on the bounded analysis pool, so the I/O threads go on
  // answering /healthz and the rest; when the pool is full the client is told to come
  // back (503, Retry-After).
  void analyse_off_the_io_thread(Request r, bool keep_alive, unsigned version,
                                 std::chrono::steady_clock::time_point started) {
    if (shared_.analyses_in_flight.fetch_add(1) >= shared_.server.analysis_queue) {
      --shared_.analyses_in_flight;
      Response busy = error(503, "busy", "every analysis slot is taken; try again shortly");
      busy.headers.emplace_back("Retry-After", "5");
      shared_.metrics.record(503, 0);
      return answer(std::move(busy), keep_alive, version);
    }
    // The guard keeps the session's executor running until the answer is back on it.
    net::post(*shared_.analysis_pool, [self = this->shared_from_this(), r = std::move(r),
                                       keep_alive, version, started,
                                       work = net::make_work_guard(stream_.get_executor())] {
      Response res = handle_request(r, self->shared_.service, *self->shared_.api.load(),
                                    &self->shared_.metrics);
      --self->shared_.analyses_in_flight;
      self->shared_.metrics.record(
          res.status,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      net::post(self->stream_.get_executor(),
                [self, res = std::move(res), keep_alive, version]() mutable {
                  self->answer(std::move(res), keep_alive, version);
                });
    });
  }

  // The probes answer whatever the other connections hold: they are small, and a
  // supervisor must hear from the daemon most of all when it is loaded.
  static bool is_probe(const Request& r) { return r.target == "/healthz" || r.target == "/readyz"; }

  // The answer's bytes count against HttpMetrics::answers_held_bytes until the client has read
  // them or the connection ends.
  void hold(const Response& res) {
    held_ = res.body.size();
    shared_.metrics.answers_held_bytes += held_;
  }
  void release() { shared_.metrics.answers_held_bytes -= std::exchange(held_, 0); }

  void answer(Response res, bool keep_alive, unsigned version) {
    if (!is_small(res) && shared_.metrics.answers_held_bytes.load() + res.body.size() >
                              shared_.server.answers_memory_limit)
      res = too_many_held();
    if (!access_.empty()) {
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_)
              .count();
      char tail[64];
      std::snprintf(tail, sizeof tail, " %d %zu B %.2f ms", res.status, res.body.size(), ms);
      shared_.service.log_access("http: " + access_ + tail);
      access_.clear();
    }
    response_ = {};
    response_.version(version);
    response_.result(static_cast<http::status>(res.status));
    response_.set(http::field::server, "staracc");
    response_.set(http::field::date, http_date());
    response_.set(http::field::content_type, res.content_type);
    for (const auto& [name, value] : res.headers) response_.insert(name, value);
    response_.keep_alive(keep_alive);
    if (!head_) hold(res);
    if (head_) {
      // HEAD: the headers a GET would have, its length included, and no body.
      response_.content_length(res.body.size());
    } else {
      response_.body() = std::move(res.body);
      response_.prepare_payload();
    }
    // A client that does not read its answer is cut off at the timeout, and the
    // answer's memory freed.
    arm_timeout();
    http::async_write(stream_, response_,
                      beast::bind_front_handler(&Session::on_write, this->shared_from_this(),
                                                response_.need_eof()));
  }

  static bool is_small(const Response& res) { return res.body.size() <= std::size_t{64} * 1024; }

  void on_write(bool close_after, beast::error_code ec, std::size_t) {
    release();
    response_ = {};
    if (ec) return;
    if (close_after) return close();
    read();
  }

  void close() {
    if constexpr (kTls) {
      arm_timeout();
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
    } else {
      Transport<Lowest>::shutdown_send(beast::get_lowest_layer(stream_));
    }
  }

  std::string peer_;  // the client's address and port, for the access log
  Stream stream_;
  beast::flat_buffer buffer_{kMaxBufferedRequest};
  std::optional<http::request_parser<http::string_body>> parser_;
  http::response<http::string_body> response_;
  std::size_t held_ = 0;  // this connection's part of HttpMetrics::answers_held_bytes
  bool head_ = false;     // the request being answered is a HEAD
  std::string access_;    // the access log line's start, while a request is answered
  std::chrono::steady_clock::time_point started_;
  Shared& shared_;
};

}  // namespace staracc::api::http_session
