// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the real HTTP server (lib/api's HttpServer: Beast's parser, the
// session, the limits, TLS) over loopback, fed arbitrary bytes as a client would
// send them. The first byte picks the way in: even, plain HTTP; odd, through a TLS
// session a real client made (so the bytes reach the HTTP parser under TLS); and
// with bit 1 set on TLS, the bytes raw to the TLS port (a broken handshake, bad
// records). A finding is the process ending (an exception that escaped a handler, a
// sanitizer report) or an exception the server caught in its run loop
// (staracc_http_handler_exceptions_total), which is a bug even though it survives.

#include <netinet/in.h>
#include <openssl/ssl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "staracc/api/http_server.hpp"

namespace {

namespace fs = std::filesystem;

class Service : public staracc::api::ServiceView {
 public:
  explicit Service(const fs::path& dir)
      : mission_(staracc::mission::default_mission().value()),
        store_(staracc::store::Store::open((dir / "h.db").string(), mission_).value()) {}
  staracc::Result<staracc::store::Store*> connection(bool) override { return &store_; }
  const staracc::mission::MissionDictionary& mission() const override { return mission_; }
  std::vector<staracc::api::LinkStatus> links() const override { return {}; }
  std::string metrics_text() const override { return ""; }

 private:
  staracc::mission::MissionDictionary mission_;
  staracc::store::Store store_;
};

struct Servers {
  Servers() {
    dir = fs::temp_directory_path() / ("staracc-fuzz-http-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string key = (dir / "key.pem").string(), cert = (dir / "cert.pem").string();
    const std::string make_cert =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 "
        "-subj /CN=127.0.0.1 -keyout " +
        key + " -out " + cert + " > /dev/null 2>&1";
    if (std::system(make_cert.c_str()) != 0) {
      std::fprintf(stderr, "fuzz_http: openssl could not make a test certificate\n");
      std::abort();
    }
    service.emplace(dir);
    staracc::api::ServerOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    o.timeout_s = 5;
    plain = staracc::api::HttpServer::start(o, *service, {}).value();
    o.tls_certificate = cert;
    o.tls_key = key;
    tls = staracc::api::HttpServer::start(o, *service, {}).value();
    client = SSL_CTX_new(TLS_client_method());
    SSL_CTX_set_verify(client, SSL_VERIFY_NONE, nullptr);
  }
  ~Servers() {
    plain.reset();
    tls.reset();
    service.reset();
    SSL_CTX_free(client);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Servers(const Servers&) = delete;
  Servers& operator=(const Servers&) = delete;
  fs::path dir;
  std::optional<Service> service;
  std::unique_ptr<staracc::api::HttpServer> plain, tls;
  SSL_CTX* client = nullptr;
};

// A loopback connection whose reads give up after two seconds, or -1.
int dial_once(unsigned short port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const timeval wait{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &wait, sizeof wait);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// A connection to the server; a server that refuses three tries in a row has stopped
// listening, which is a finding. One failed connect alone is not: libFuzzer's -timeout
// alarm (SIGALRM, installed without SA_RESTART) can interrupt connect() with EINTR.
int dial(unsigned short port) {
  int error = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int fd = dial_once(port);
    if (fd >= 0) return fd;
    error = errno;
    ::usleep(100'000);
  }
  std::fprintf(stderr, "fuzz_http: the server refuses connections (%s)\n", std::strerror(error));
  std::abort();
}

// Sends the bytes, ends the sending side, and reads the answers until the server closes.
void plain_exchange(unsigned short port, const std::uint8_t* data, std::size_t size) {
  const int fd = dial(port);
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::send(fd, data + at, size - at, MSG_NOSIGNAL);
    if (n <= 0) break;
    at += static_cast<std::size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  char buf[16384];
  while (::recv(fd, buf, sizeof buf, 0) > 0) {
  }
  ::close(fd);
}

void tls_exchange(SSL_CTX* ctx, unsigned short port, const std::uint8_t* data, std::size_t size) {
  const int fd = dial(port);
  SSL* ssl = SSL_new(ctx);
  SSL_set_fd(ssl, fd);
  if (SSL_connect(ssl) == 1) {
    if (size > 0) (void)SSL_write(ssl, data, static_cast<int>(size));
    (void)SSL_shutdown(ssl);  // close_notify: the request is all sent
    char buf[16384];
    while (SSL_read(ssl, buf, sizeof buf) > 0) {
    }
  }
  SSL_free(ssl);
  ::close(fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Servers servers;
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if ((mode & 1) == 0) {
    plain_exchange(servers.plain->port(), data, size);
  } else if ((mode & 2) == 0) {
    tls_exchange(servers.client, servers.tls->port(), data, size);
  } else {
    plain_exchange(servers.tls->port(), data, size);
  }
  if (servers.plain->metrics().handler_exceptions.load() != 0 ||
      servers.tls->metrics().handler_exceptions.load() != 0) {
    std::fprintf(stderr, "fuzz_http: an exception reached the server's run loop\n");
    std::abort();
  }
  return 0;
}
