// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/http_server.hpp"

#include <algorithm>
#include <boost/asio/strand.hpp>
#include <memory>
#include <thread>
#include <vector>

#include "http_session.hpp"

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

using http_session::Session;
using http_session::Shared;
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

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
      std::string peer = peer_of(socket);
      if (shared.tls) {
        std::make_shared<Session<TlsStream>>(TlsStream(std::move(socket), *shared.tls),
                                             std::move(peer), shared)
            ->run();
      } else {
        std::make_shared<Session<PlainStream>>(PlainStream(std::move(socket)), std::move(peer),
                                               shared)
            ->run();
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
    // The certificate file may hold the chain after it.
    auto& tls = impl->shared.tls.emplace(net::ssl::context::tls_server);
    http_session::restrict_tls_versions(tls);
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
