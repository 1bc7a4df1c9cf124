// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/start_checks.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

namespace staracc::daemon {
namespace {

// A numeric address, as the links and the API take it (they resolve no names).
struct Address {
  int family = 0;  // AF_INET or AF_INET6; 0 when the host is not numeric
  sockaddr_storage storage{};
  socklen_t length = 0;
  bool unspecified = false;  // 0.0.0.0 or ::: every address of the host
};

Address address_of(const Endpoint& e) {
  Address a;
  auto* v4 = reinterpret_cast<sockaddr_in*>(&a.storage);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&a.storage);
  if (::inet_pton(AF_INET, e.host.c_str(), &v4->sin_addr) == 1) {
    a.family = v4->sin_family = AF_INET;
    v4->sin_port = htons(e.port);
    a.length = sizeof(sockaddr_in);
    a.unspecified = v4->sin_addr.s_addr == htonl(INADDR_ANY);
  } else if (::inet_pton(AF_INET6, e.host.c_str(), &v6->sin6_addr) == 1) {
    a.family = v6->sin6_family = AF_INET6;
    v6->sin6_port = htons(e.port);
    a.length = sizeof(sockaddr_in6);
    a.unspecified = IN6_IS_ADDR_UNSPECIFIED(&v6->sin6_addr) != 0;
  }
  return a;
}

std::string text_of(const Endpoint& e) {
  const bool v6 = e.host.find(':') != std::string::npos;
  return (v6 ? "[" + e.host + "]" : e.host) + ":" + std::to_string(e.port);
}

struct Listener {
  const char* key;
  Endpoint endpoint;
  int type;  // SOCK_STREAM or SOCK_DGRAM
};

// Whether two listeners would want one socket: one protocol, one port, and addresses
// that meet (the same address however written, "::1" or "0:0:0:0:0:0:0:1", or either
// of them every address of the host). Both are numeric: checked before this.
bool collide(const Listener& a, const Listener& b) {
  if (a.type != b.type || a.endpoint.port != b.endpoint.port || a.endpoint.port == 0) return false;
  const Address x = address_of(a.endpoint), y = address_of(b.endpoint);
  return x.unspecified || y.unspecified ||
         (x.length == y.length && std::memcmp(&x.storage, &y.storage, x.length) == 0);
}

// Binds a socket as the daemon will (TCP with SO_REUSEADDR, as Asio's acceptor) and
// lets it go at once: taken ports and privileged ports are found before the store is.
Result<void> try_bind(const Listener& l) {
  const Address a = address_of(l.endpoint);
  const int fd = ::socket(a.family, l.type | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return make_error(ErrorKind::kInvalidInput, std::string(l.key) + ": " + text_of(l.endpoint) +
                                                    ": " + std::strerror(errno));
  }
  const int on = 1;
  if (l.type == SOCK_STREAM) (void)::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  const int r = ::bind(fd, reinterpret_cast<const sockaddr*>(&a.storage), a.length);
  const int error = errno;
  ::close(fd);
  if (r != 0) {
    return make_error(ErrorKind::kInvalidInput, std::string(l.key) + ": cannot listen on " +
                                                    text_of(l.endpoint) + ": " +
                                                    std::strerror(error));
  }
  return {};
}

}  // namespace

Result<void> check_addresses(const ServeConfig& c, PortCheck ports) {
  std::vector<Listener> listeners{{"listen", c.listen, SOCK_STREAM}};
  if (c.tcp_listen) listeners.push_back({"tcp_listen", *c.tcp_listen, SOCK_STREAM});
  if (c.udp_listen) listeners.push_back({"udp_listen", *c.udp_listen, SOCK_DGRAM});
  for (const Listener& l : listeners) {
    if (address_of(l.endpoint).family == 0) {
      return make_error(ErrorKind::kInvalidInput,
                        std::string(l.key) + ": '" + l.endpoint.host +
                            "' is not an IP address (a listener takes one, such as 127.0.0.1, "
                            "::1 or 0.0.0.0)");
    }
  }
  for (const Endpoint& e : c.tcp_connect) {
    if (address_of(e).family == 0) {
      return make_error(ErrorKind::kInvalidInput, "tcp_connect: '" + e.host +
                                                      "' is not an IP address (names are not "
                                                      "resolved: give the station's address)");
    }
  }
  for (std::size_t i = 0; i < listeners.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (collide(listeners[i], listeners[j])) {
        return make_error(ErrorKind::kInvalidInput,
                          std::string(listeners[i].key) + ": " + text_of(listeners[i].endpoint) +
                              " is the port of " + listeners[j].key + " (" +
                              text_of(listeners[j].endpoint) + ")");
      }
    }
  }
  if (ports == PortCheck::kBind) {
    for (const Listener& l : listeners) {
      if (auto r = try_bind(l); !r) return r;
    }
  }
  return {};
}

Result<StartPlan> check_before_start(const ServeConfig& c, PortCheck ports) {
  STARACC_TRY(check_paths(c));
  auto mission = mission::load_mission_or_default(c.mission);
  if (!mission) return mission.failure().in("mission: ");
  auto settings = settings_of(c, mission.value());
  if (!settings) return settings.failure();
  for (const std::string* file : {&c.tls_certificate, &c.tls_key}) {
    if (!file->empty() && !std::ifstream(*file)) {
      return make_error(ErrorKind::kInvalidInput, "tls: cannot read " + *file);
    }
  }
  STARACC_TRY(check_addresses(c, ports));
  return StartPlan{std::move(mission).value(), std::move(settings).value()};
}

}  // namespace staracc::daemon
