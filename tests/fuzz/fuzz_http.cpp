// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the server's real HTTP session (lib/api/src/http_session.hpp:
// Beast's parser, the session, its limits, TLS) over an in-memory stream
// (beast::test::stream), fed arbitrary bytes as a client would send them. In memory,
// one input is one connection run to its end on this thread: no sockets, no timing,
// the same answer every time. The first byte picks the way in: even, plain HTTP; odd,
// through a TLS session a real client (Asio's, OpenSSL) makes, so the bytes reach the
// HTTP parser under TLS; and with bit 1 set on TLS, the bytes raw to the TLS session (a
// broken handshake, bad records).
//
// A finding is a sanitizer report, an exception out of the session (the server's run
// loop would catch it and close that connection, but it is a bug), a connection that
// never ends, or a session that leaves answer bytes counted as held once it is gone.

#include <openssl/evp.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <unistd.h>
#include <boost/beast/_experimental/test/stream.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "http_session.hpp"

namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace net = boost::asio;

// beast::test::stream with the lowest_layer Asio's SSL stream asks of what it wraps.
class MemoryStream {
 public:
  using executor_type = beast::test::stream::executor_type;
  using lowest_layer_type = MemoryStream;

  explicit MemoryStream(beast::test::stream s) : s_(std::move(s)) {}
  executor_type get_executor() { return s_.get_executor(); }
  lowest_layer_type& lowest_layer() { return *this; }
  const lowest_layer_type& lowest_layer() const { return *this; }
  beast::test::stream& end() { return s_; }

  template <class Buffers, class Handler>
  auto async_read_some(const Buffers& b, Handler&& h) {
    return s_.async_read_some(b, std::forward<Handler>(h));
  }
  template <class Buffers, class Handler>
  auto async_write_some(const Buffers& b, Handler&& h) {
    return s_.async_write_some(b, std::forward<Handler>(h));
  }

 private:
  beast::test::stream s_;
};

}  // namespace

// In memory there is no clock to cut a connection off (an input runs to its end), and
// half-closing is closing this end: the peer reads what was sent, then end of stream.
template <>
struct staracc::api::http_session::Transport<MemoryStream> {
  static void expires_after(MemoryStream&, int) {}
  static void shutdown_send(MemoryStream& s) { s.end().close(); }
};

namespace {

using staracc::api::http_session::Session;
using staracc::api::http_session::Shared;
using PlainSession = Session<MemoryStream>;
using TlsSession = Session<beast::ssl_stream<MemoryStream>>;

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

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_http: %s\n", what.c_str());
  std::abort();
}

// A self-signed P-256 certificate for 127.0.0.1, made in memory, on the server's context.
void use_test_certificate(net::ssl::context& tls) {
  EVP_PKEY* key = EVP_EC_gen("P-256");
  X509* cert = X509_new();
  if (key == nullptr || cert == nullptr) finding("OpenSSL could not make a test key");
  X509_set_version(cert, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(cert), 1);
  X509_gmtime_adj(X509_getm_notBefore(cert), -3600);
  X509_gmtime_adj(X509_getm_notAfter(cert), 2L * 86400);
  X509_set_pubkey(cert, key);
  X509_NAME* name = X509_get_subject_name(cert);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("127.0.0.1"), -1, -1, 0);
  X509_set_issuer_name(cert, name);
  if (X509_sign(cert, key, EVP_sha256()) == 0 ||
      SSL_CTX_use_certificate(tls.native_handle(), cert) != 1 ||
      SSL_CTX_use_PrivateKey(tls.native_handle(), key) != 1)
    finding("OpenSSL could not sign or use the test certificate");
  X509_free(cert);
  EVP_PKEY_free(key);
}

struct Fixture {
  Fixture()
      : dir(fs::temp_directory_path() / ("staracc-fuzz-http-" + std::to_string(getpid()))),
        service(std::in_place, (fs::create_directories(dir), dir)),
        shared(*service, {}, options()),
        analysis_pool(1),
        client_tls(net::ssl::context::tls_client) {
    shared.analysis_pool = &analysis_pool;
    staracc::api::http_session::restrict_tls_versions(
        shared.tls.emplace(net::ssl::context::tls_server));
    use_test_certificate(*shared.tls);
    client_tls.set_verify_mode(net::ssl::verify_none);
  }
  ~Fixture() {
    analysis_pool.join();
    service.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Fixture(const Fixture&) = delete;
  Fixture& operator=(const Fixture&) = delete;

  static staracc::api::ServerOptions options() {
    staracc::api::ServerOptions o;
    o.timeout_s = 5;
    return o;
  }

  fs::path dir;
  std::optional<Service> service;
  Shared shared;
  net::thread_pool analysis_pool;
  net::ssl::context client_tls;
};

// Runs the connection to its end. A connection still running after 5 s of wall time
// (the session waits for something the closed client can never send) is a finding.
void run_to_end(net::io_context& ioc) {
  try {
    ioc.run_for(std::chrono::seconds(5));
  } catch (const std::exception& e) {
    finding(std::string("an exception left the session: ") + e.what());
  }
  if (!ioc.stopped()) finding("the connection did not end after its client had closed");
}

// The client's bytes and its end of the stream, then the server's answers until it closes.
void plain_exchange(Fixture& f, const std::uint8_t* data, std::size_t size, bool tls_server) {
  net::io_context ioc;
  beast::test::stream client(ioc), server(ioc);
  client.connect(server);
  boost::system::error_code ec;
  net::write(client, net::buffer(data, size), ec);
  client.close();
  if (tls_server) {
    std::make_shared<TlsSession>(
        beast::ssl_stream<MemoryStream>(MemoryStream(std::move(server)), *f.shared.tls), "fuzz",
        f.shared)
        ->run();
  } else {
    std::make_shared<PlainSession>(MemoryStream(std::move(server)), "fuzz", f.shared)->run();
  }
  run_to_end(ioc);
}

// A TLS client shakes hands, sends the bytes, says close_notify and reads to the end.
void tls_exchange(Fixture& f, const std::uint8_t* data, std::size_t size) {
  net::io_context ioc;
  beast::test::stream client_end(ioc), server(ioc);
  client_end.connect(server);
  net::ssl::stream<MemoryStream> client(MemoryStream(std::move(client_end)), f.client_tls);
  std::make_shared<TlsSession>(
      beast::ssl_stream<MemoryStream>(MemoryStream(std::move(server)), *f.shared.tls), "fuzz",
      f.shared)
      ->run();
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto done = [&client](const boost::system::error_code&) { client.next_layer().end().close(); };
  client.async_handshake(net::ssl::stream_base::client, [&](const boost::system::error_code& ec) {
    if (ec) return done(ec);
    net::async_write(client, net::buffer(bytes),
                     [&](const boost::system::error_code& e, std::size_t) {
                       if (e) return done(e);
                       client.async_shutdown(done);
                     });
  });
  run_to_end(ioc);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if ((mode & 1) == 0) {
    plain_exchange(fixture, data, size, /*tls_server=*/false);
  } else if ((mode & 2) == 0) {
    tls_exchange(fixture, data, size);
  } else {
    plain_exchange(fixture, data, size, /*tls_server=*/true);
  }
  if (fixture.shared.metrics.answers_held_bytes.load() != 0)
    finding("a closed connection left its answer's bytes counted as held");
  if (fixture.shared.analyses_in_flight.load() != 0)
    finding("an analysis was still counted in flight after its connection ended");
  return 0;
}
