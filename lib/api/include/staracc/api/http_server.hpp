// SPDX-License-Identifier: Apache-2.0
#pragma once
// The HTTP server: Boost.Beast's asynchronous server pattern (a listener, one session
// per connection, a timeout on every read and write, a body size limit), answering
// with handle_request, over plain TCP or TLS (Asio's SSL, Debian's OpenSSL). Beast
// stays inside lib/api/src.

#include <memory>
#include <string>

#include "staracc/api/handler.hpp"
#include "staracc/core/result.hpp"

namespace staracc::api {

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  // 0: any free port (see HttpServer::port)
  std::size_t threads = 2;
  std::size_t body_limit = 1 << 20;
  int timeout_s = 30;
  // POST /analyses runs on its own threads; beyond `analysis_queue` running or
  // waiting, it answers 503 with Retry-After.
  std::size_t analysis_threads = 1;
  std::size_t analysis_queue = 4;
  // Answers built and not yet read by their clients, over all connections; past it a
  // request is answered 503 with Retry-After (the probes always answer).
  std::size_t answers_memory_limit = std::size_t{64} << 20;
  // HTTPS with this certificate (PEM, the chain after it) and key; both empty: HTTP.
  std::string tls_certificate, tls_key;
};

class HttpServer {
 public:
  // Binds and starts serving on its own threads.
  static Result<std::unique_ptr<HttpServer>> start(const ServerOptions& options,
                                                   ServiceView& service,
                                                   const ApiOptions& api_options);
  ~HttpServer();  // stops accepting, closes, joins
  unsigned short port() const;
  const HttpMetrics& metrics() const;
  // The tokens, limits and CORS origins of the requests from now on (a reload); the
  // requests being answered finish with the options they started with.
  void set_api_options(ApiOptions options);
  void stop();

 private:
  struct Impl;
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace staracc::api
