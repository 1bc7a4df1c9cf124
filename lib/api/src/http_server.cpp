// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/http_server.hpp"

#include <cstdio>
#include <ctime>

#include <algorithm>
#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/version.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <thread>
#include <type_traits>
#include <vector>

#include "query.hpp"

namespace staracc::api {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// "ADDRESS:PORT" of a connection's client, for the access log.
std::string peer_of(const tcp::socket& socket) {
  boost::system::error_code ec;
  const tcp::endpoint e = socket.remote_endpoint(ec);
  if (ec) return "?";
  return e.address().to_string() + ":" + std::to_string(e.port());
}

// The Date header (RFC 9110 §5.6.7): "Tue, 15 Dec 2026 14:05:42 GMT".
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
bool framing_is_plain(const http::request<http::string_body>& req) {
  const auto te = req.find(http::field::transfer_encoding);
  if (te == req.end()) return true;
  return beast::iequals(te->value(), "chunked");
}

using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// One connection: read a request, answer it, again until the client closes. The same
// for plain TCP and for TLS, which first shakes hands and last says close_notify.
template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
 public:
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

  Session(tcp::socket&& socket, Shared& shared)
      : peer_(peer_of(socket)), stream_(make_stream(std::move(socket), shared)), shared_(shared) {}

  void run() {
    net::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
      if constexpr (kTls) {
        beast::get_lowest_layer(self->stream_)
            .expires_after(std::chrono::seconds(self->shared_.server.timeout_s));
        self->stream_.async_handshake(net::ssl::stream_base::server, [self](beast::error_code ec) {
          if (!ec) self->read();  // a failed handshake: nothing to answer in HTTP
        });
      } else {
        self->read();
      }
    });
  }

 private:
  static Stream make_stream(tcp::socket&& socket, Shared& shared) {
    if constexpr (kTls) {
      return Stream(std::move(socket), *shared.tls);
    } else {
      return Stream(std::move(socket));
    }
  }

  void read() {
    parser_.emplace();
    parser_->body_limit(shared_.server.body_limit);
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(shared_.server.timeout_s));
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
    net::post(*shared_.analysis_pool, [self = this->shared_from_this(), r = std::move(r),
                                       keep_alive, version, started] {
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

  static Response too_many_held() {
    Response busy = error(503, "busy",
                          "the server holds too many answers that their clients have not read; "
                          "try again shortly");
    busy.headers.emplace_back("Retry-After", "5");
    return busy;
  }

  // The answer's bytes count against HttpMetrics::answers_held_bytes until the client has read
  // them or the connection ends.
  void hold(const Response& res) {
    held_ = res.body.size();
    shared_.metrics.answers_held_bytes += held_;
  }
  void release() { shared_.metrics.answers_held_bytes -= std::exchange(held_, 0); }

 public:
  ~Session() { release(); }

 private:
  static Response protocol_error(beast::error_code ec) {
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
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(shared_.server.timeout_s));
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
      beast::get_lowest_layer(stream_).expires_after(
          std::chrono::seconds(shared_.server.timeout_s));
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
    } else {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    }
  }

  std::string peer_;  // the client's address and port, for the access log (before stream_,
                      // which takes the socket it is read from)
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

}  // namespace

struct HttpServer::Impl {
  Impl(ServiceView& service, const ApiOptions& api, const ServerOptions& server)
      : shared(service, api, server),
        acceptor(ioc),
        analysis_pool(std::max<std::size_t>(1, server.analysis_threads)) {
    shared.analysis_pool = &analysis_pool;
  }
  Shared shared;
  net::io_context ioc;
  tcp::acceptor acceptor;
  std::vector<std::thread> threads;
  net::thread_pool analysis_pool;
  bool stopped = false;

  net::steady_timer accept_pause{ioc};
  int pause_ms = 0;

  // An I/O thread. An exception out of a handler (a bug, or a library that throws
  // where it should return an error) ends only the connection whose handler threw,
  // whose session is freed as the stack unwinds; the thread goes on serving the rest
  // (Asio: run() may be called again after a handler threw).
  void run() {
    while (true) {
      try {
        ioc.run();
        return;  // stopped
      } catch (const std::exception& e) {
        ++shared.metrics.handler_exceptions;
        shared.service.log_error(std::string("http: a connection ended on an exception: ") +
                                 e.what());
      }
    }
  }

  // Accepts until stopped. An error (out of descriptors at EMFILE/ENFILE, above all)
  // pauses accepting for a while instead of retrying at once, which would spin, and
  // never ends the loop: the server answers again once descriptors are free.
  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted || !acceptor.is_open()) return;  // stopping
      if (ec) {
        ++shared.metrics.accept_errors;
        pause_ms = std::clamp(pause_ms * 2, 50, 2000);
        shared.service.log_error("http: cannot accept a connection (" + ec.message() +
                                 "); pausing " + std::to_string(pause_ms) + " ms");
        accept_pause.expires_after(std::chrono::milliseconds(pause_ms));
        accept_pause.async_wait([this](beast::error_code e) {
          if (!e) accept();
        });
        return;
      }
      pause_ms = 0;
      if (shared.tls) {
        std::make_shared<Session<TlsStream>>(std::move(socket), shared)->run();
      } else {
        std::make_shared<Session<PlainStream>>(std::move(socket), shared)->run();
      }
      accept();
    });
  }
};

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<HttpServer>> HttpServer::start(const ServerOptions& options,
                                                      ServiceView& service,
                                                      const ApiOptions& api_options) {
  auto impl = std::make_unique<Impl>(service, api_options, options);
  beast::error_code ec;
  if (!options.tls_certificate.empty() || !options.tls_key.empty()) {
    // TLS 1.2 and above only; the certificate file may hold the chain after it.
    auto& tls = impl->shared.tls.emplace(net::ssl::context::tls_server);
    tls.set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                    net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                    net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
    tls.use_certificate_chain_file(options.tls_certificate, ec);
    if (ec) return make_error("tls.certificate " + options.tls_certificate + ": " + ec.message());
    tls.use_private_key_file(options.tls_key, net::ssl::context::pem, ec);
    if (ec) return make_error("tls.key " + options.tls_key + ": " + ec.message());
  }
  const auto address = net::ip::make_address(options.host, ec);
  if (ec) return make_error("listen: '" + options.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, options.port);
  const std::string where = options.host + ":" + std::to_string(options.port);
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) return make_error("listen on " + where + ": " + ec.message());
  impl->accept();
  for (std::size_t i = 0; i < std::max<std::size_t>(1, options.threads); ++i) {
    impl->threads.emplace_back([i = impl.get()] { i->run(); });
  }
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

unsigned short HttpServer::port() const { return impl_->acceptor.local_endpoint().port(); }

const HttpMetrics& HttpServer::metrics() const { return impl_->shared.metrics; }

void HttpServer::set_api_options(ApiOptions options) {
  impl_->shared.api.store(std::make_shared<const ApiOptions>(std::move(options)));
}

void HttpServer::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  net::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    impl_->accept_pause.cancel();
  });
  impl_->analysis_pool.join();  // the analyses running finish; their answers are dropped
  impl_->ioc.stop();
  for (auto& t : impl_->threads) t.join();
}

HttpServer::~HttpServer() { stop(); }

}  // namespace staracc::api
