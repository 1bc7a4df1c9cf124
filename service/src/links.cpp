#include "links.hpp"

#include <boost/asio.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "log.hpp"
#include <nlohmann/json.hpp>

#include "staracc/link/counters_json.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {
namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using udp = net::ip::udp;
namespace fs = std::filesystem;

}  // namespace

// --- registry ---------------------------------------------------------------------------

LinkRegistry::Entry& LinkRegistry::entry(const std::string& name) {
  for (Entry& e : entries_) {
    if (e.name == name) return e;
  }
  entries_.push_back(Entry{name, "", "idle", {}, "", unix_now(), 0});
  return entries_.back();
}

void LinkRegistry::update(const std::string& name, const std::string& kind, const std::string& state) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  e.kind = kind;
  if (e.state != state) e.state_since = unix_now();
  e.state = state;
}

void LinkRegistry::add_counters(const std::string& name, const link::LinkCounters& delta, bool data) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  e.counters += delta;
  if (data) {
    e.last_data = unix_now();
    e.last_data_time = format_iso8601(e.last_data);
  }
}

std::vector<LinkRegistry::Entry> LinkRegistry::entries() const {
  const std::lock_guard lock(mutex_);
  return entries_;
}

std::vector<api::LinkStatus> LinkRegistry::snapshot() const {
  const std::lock_guard lock(mutex_);
  std::vector<api::LinkStatus> out;
  for (const Entry& e : entries_) {
    out.push_back({e.name, e.kind, e.state, link::counters_json(e.counters).dump(), e.last_data_time});
  }
  return out;
}

std::string LinkRegistry::metrics_text() const {
  const std::lock_guard lock(mutex_);
  std::string t =
      "# HELP staracc_link_counter Link counters (ICD faults and throughput), per link.\n"
      "# TYPE staracc_link_counter counter\n";
  for (const Entry& e : entries_) {
    const nlohmann::json j = link::counters_json(e.counters);
    for (const auto& [k, v] : j.items()) {
      if (!v.is_number()) continue;
      t += "staracc_link_counter{link=\"" + e.name + "\",counter=\"" + k + "\"} " + std::to_string(v.get<std::uint64_t>()) + "\n";
    }
    for (const auto& [vc, x] : j["vc"].items()) {
      t += "staracc_link_frames_lost_total{link=\"" + e.name + "\",vc=\"" + vc + "\"} " +
           std::to_string(x["frames_lost"].get<std::uint64_t>()) + "\n";
    }
    t += "staracc_link_up{link=\"" + e.name + "\",state=\"" + e.state + "\"} 1\n";
  }
  return t;
}

// --- feeds ------------------------------------------------------------------------------

// One stream of bytes into the store: its own store connection, writer and decoder.
class Feed {
 public:
  static std::unique_ptr<Feed> open(const ServeConfig& c, const link::MissionDictionary& m, LinkRegistry& r,
                                    std::string link_name, std::string source, const char* kind) {
    auto store = store::Store::open(c.db);
    if (!store) {
      log(Level::kError, link_name + ": " + store.error());
      return nullptr;
    }
    auto f = std::unique_ptr<Feed>(new Feed(std::move(store).value(), r, std::move(link_name)));
    auto w = f->store_.begin_ingest(m, source, kind, std::nullopt, 5000);
    if (!w) {
      log(Level::kError, f->link_ + ": " + w.error());
      return nullptr;
    }
    f->writer_ = std::move(w).value();
    f->decoder_ = std::make_unique<link::Decoder>(m, *f->writer_);
    return f;
  }

  void push(std::span<const std::uint8_t> bytes) { decoder_->push(bytes); }
  const link::LinkCounters& counters() const { return decoder_->counters(); }

  // Commits what arrived and reports the new counters to the registry.
  void flush() {
    if (auto r = writer_->flush(); !r) log(Level::kError, link_ + ": storing failed: " + r.error());
    const link::LinkCounters& now = decoder_->counters();
    if (now.bytes != reported_.bytes) {
      link::LinkCounters delta = now;
      delta -= reported_;
      registry_.add_counters(link_, delta, now.cadus != reported_.cadus);
      reported_ = now;
    }
  }

  void finish() {
    decoder_->finish();
    flush();
    if (auto r = writer_->finish(decoder_->counters()); !r) log(Level::kError, link_ + ": " + r.error());
  }

 private:
  Feed(store::Store s, LinkRegistry& r, std::string name) : store_(std::move(s)), registry_(r), link_(std::move(name)) {}
  store::Store store_;
  LinkRegistry& registry_;
  std::string link_;
  std::unique_ptr<store::IngestWriter> writer_;
  std::unique_ptr<link::Decoder> decoder_;
  link::LinkCounters reported_;
};

struct Links::Impl {
  Impl(const ServeConfig& c, const link::MissionDictionary& m, LinkRegistry& r)
      : config(c), mission(m), registry(r), work(net::make_work_guard(ioc)), flush_timer(ioc), drop_timer(ioc) {}

  const ServeConfig& config;
  const link::MissionDictionary& mission;
  LinkRegistry& registry;
  net::io_context ioc;
  net::executor_work_guard<net::io_context::executor_type> work;
  std::thread thread;
  std::optional<tcp::acceptor> acceptor;
  std::optional<udp::socket> udp_socket;
  std::unique_ptr<Feed> udp_feed;
  std::array<std::uint8_t, 65536> datagram{};
  udp::endpoint datagram_from;
  net::steady_timer flush_timer, drop_timer;
  std::map<int, std::unique_ptr<Feed>*> live;  // every open feed, flushed each second
  int next_id = 0;
  std::map<fs::path, std::pair<std::uintmax_t, fs::file_time_type>> drop_seen;
  bool stopping = false;

  // A TCP connection streaming CADUs, from a station that connected or that we connected to.
  struct Connection : std::enable_shared_from_this<Connection> {
    Connection(Impl& i, tcp::socket s, std::string name, std::function<void()> on_close)
        : impl(i), socket(std::move(s)), link(std::move(name)), closed(std::move(on_close)) {}
    Impl& impl;
    tcp::socket socket;
    std::string link;
    std::function<void()> closed;
    std::unique_ptr<Feed> feed;
    std::array<std::uint8_t, 1 << 16> buffer{};
    int id = 0;

    void start(const std::string& source) {
      feed = Feed::open(impl.config, impl.mission, impl.registry, link, source, "tcp");
      if (!feed) return;
      id = impl.next_id++;
      impl.live[id] = &feed;
      read();
    }
    void read() {
      socket.async_read_some(net::buffer(buffer), [self = shared_from_this()](boost::system::error_code ec, std::size_t n) {
        if (n > 0) self->feed->push({self->buffer.data(), n});
        if (ec) return self->end(ec);
        self->read();
      });
    }
    void end(boost::system::error_code ec) {
      if (ec != net::error::eof && ec != net::error::operation_aborted) log(Level::kWarning, link + ": " + ec.message());
      impl.live.erase(id);
      if (feed) feed->finish();
      feed.reset();
      if (closed) closed();
    }
  };

  Result<bool> start() {
    boost::system::error_code ec;
    if (config.tcp_listen) {
      const auto& e = *config.tcp_listen;
      acceptor.emplace(ioc);
      const tcp::endpoint ep(net::ip::make_address(e.host, ec), e.port);
      if (!ec) acceptor->open(ep.protocol(), ec);
      if (!ec) acceptor->set_option(net::socket_base::reuse_address(true), ec);
      if (!ec) acceptor->bind(ep, ec);
      if (!ec) acceptor->listen(net::socket_base::max_listen_connections, ec);
      if (ec) return make_error("tcp_listen " + e.host + ":" + std::to_string(e.port) + ": " + ec.message());
      registry.update(tcp_name(), "tcp-server", "listening");
      accept();
    }
    if (config.udp_listen) {
      const auto& e = *config.udp_listen;
      udp_socket.emplace(ioc);
      const udp::endpoint ep(net::ip::make_address(e.host, ec), e.port);
      if (!ec) udp_socket->open(ep.protocol(), ec);
      if (!ec) udp_socket->bind(ep, ec);
      if (ec) return make_error("udp_listen " + e.host + ":" + std::to_string(e.port) + ": " + ec.message());
      const std::string name = "udp " + e.host + ":" + std::to_string(udp_socket->local_endpoint().port());
      udp_feed = Feed::open(config, mission, registry, name, name + " since " + format_iso8601(unix_now()), "udp");
      if (!udp_feed) return make_error("udp_listen: cannot open the store " + config.db);
      live[next_id++] = &udp_feed;
      registry.update(name, "udp", "listening");
      receive();
    }
    for (const Endpoint& e : config.tcp_connect) connect(e, 1);
    if (!config.drop_dir.empty()) {
      for (const char* sub : {"", "done", "failed"}) {
        std::error_code fs_ec;
        fs::create_directories(fs::path(config.drop_dir) / sub, fs_ec);
        if (fs_ec) return make_error("drop_dir " + config.drop_dir + ": " + fs_ec.message());
      }
      registry.update("drop " + config.drop_dir, "drop-dir", "watching");
      scan_drop_dir();
    }
    flush_every_second();
    thread = std::thread([this] { ioc.run(); });
    return true;
  }

  std::string tcp_name() const {
    return "tcp-server " + config.tcp_listen->host + ":" + std::to_string(acceptor->local_endpoint().port());
  }

  void accept() {
    acceptor->async_accept([this](boost::system::error_code ec, tcp::socket s) {
      if (ec) return;  // closed: stopping
      const auto peer = s.remote_endpoint(ec);
      const std::string from = ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
      log(Level::kInfo, tcp_name() + ": station connected from " + from);
      registry.update(tcp_name(), "tcp-server", "connected");
      auto c = std::make_shared<Connection>(*this, std::move(s), tcp_name(), [this] {
        if (!stopping) registry.update(tcp_name(), "tcp-server", "listening");
      });
      c->start(tcp_name() + " from " + from + " at " + format_iso8601(unix_now()));
      accept();
    });
  }

  void connect(const Endpoint& e, int backoff_s) {
    const std::string name = "tcp-client " + e.host + ":" + std::to_string(e.port);
    auto socket = std::make_shared<tcp::socket>(ioc);
    boost::system::error_code ec;
    const tcp::endpoint ep(net::ip::make_address(e.host, ec), e.port);
    if (ec) {
      log(Level::kError, name + ": '" + e.host + "' is not an IP address");
      return;
    }
    registry.update(name, "tcp-client", "connecting");
    socket->async_connect(ep, [this, e, name, socket, backoff_s](boost::system::error_code err) {
      if (stopping) return;
      if (err) {
        // Exponential backoff, at most 30 s between attempts.
        registry.update(name, "tcp-client", "retrying");
        auto timer = std::make_shared<net::steady_timer>(ioc, std::chrono::seconds(backoff_s));
        timer->async_wait([this, e, timer, backoff_s](boost::system::error_code) {
          if (!stopping) connect(e, std::min(30, backoff_s * 2));
        });
        return;
      }
      log(Level::kInfo, name + ": connected");
      registry.update(name, "tcp-client", "connected");
      auto c = std::make_shared<Connection>(*this, std::move(*socket), name, [this, e, name] {
        if (stopping) return;
        registry.update(name, "tcp-client", "retrying");
        auto timer = std::make_shared<net::steady_timer>(ioc, std::chrono::seconds(1));
        timer->async_wait([this, e, timer](boost::system::error_code) {
          if (!stopping) connect(e, 1);
        });
      });
      c->start(name + " at " + format_iso8601(unix_now()));
    });
  }

  void receive() {
    udp_socket->async_receive_from(net::buffer(datagram), datagram_from,
                                   [this](boost::system::error_code ec, std::size_t n) {
                                     if (ec) return;  // closed: stopping
                                     udp_feed->push({datagram.data(), n});
                                     receive();
                                   });
  }

  void flush_every_second() {
    flush_timer.expires_after(std::chrono::seconds(1));
    flush_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      for (auto& [id, feed] : live) {
        if (*feed) (*feed)->flush();
      }
      flush_every_second();
    });
  }

  // Files that stopped growing between two scans are ingested, then moved away.
  void scan_drop_dir() {
    std::error_code ec;
    const fs::path dir(config.drop_dir);
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (!entry.is_regular_file(ec)) continue;
      const fs::path p = entry.path();
      if (p.filename().string().front() == '.' || p.extension() == ".tmp" || p.extension() == ".part") continue;
      const auto size = entry.file_size(ec);
      const auto mtime = entry.last_write_time(ec);
      auto it = drop_seen.find(p);
      if (it == drop_seen.end() || it->second != std::make_pair(size, mtime)) {
        drop_seen[p] = {size, mtime};
        continue;
      }
      drop_seen.erase(it);
      ingest_dropped(p);
    }
    drop_timer.expires_after(std::chrono::seconds(1));
    drop_timer.async_wait([this](boost::system::error_code e) {
      if (!e) scan_drop_dir();
    });
  }

  void ingest_dropped(const fs::path& p) {
    const std::string name = "drop " + config.drop_dir;
    registry.update(name, "drop-dir", "ingesting");
    std::string failure;
    {
      auto feed = Feed::open(config, mission, registry, name, fs::absolute(p).string(), "file");
      std::ifstream in(p, std::ios::binary);
      if (!feed || !in) {
        failure = "cannot open the file or the store";
      } else {
        std::vector<char> chunk(1 << 20);
        while (in) {
          in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
          const auto n = static_cast<std::size_t>(in.gcount());
          if (n == 0) break;
          feed->push({reinterpret_cast<const std::uint8_t*>(chunk.data()), n});
        }
        feed->finish();
        // A file with faults is ingested; one with no CADU at all was not downlink.
        if (feed->counters().cadus == 0) {
          failure = "not a CADU stream: no sync marker followed by a valid frame in " +
                    std::to_string(feed->counters().bytes) + " bytes";
        }
      }
    }
    const fs::path to = fs::path(config.drop_dir) / (failure.empty() ? "done" : "failed") / p.filename();
    std::error_code ec;
    fs::rename(p, to, ec);
    if (!failure.empty()) std::ofstream(to.string() + ".reason") << failure << '\n';
    log(failure.empty() ? Level::kInfo : Level::kError,
        name + ": " + p.filename().string() + (failure.empty() ? " ingested, moved to done/" : ": " + failure));
    registry.update(name, "drop-dir", "watching");
  }

  void stop() {
    if (!thread.joinable()) return;
    net::post(ioc, [this] {
      stopping = true;
      boost::system::error_code ec;
      if (acceptor) acceptor->close(ec);
      if (udp_socket) udp_socket->close(ec);
      flush_timer.cancel();
      drop_timer.cancel();
      for (auto& [id, feed] : live) {
        if (*feed) (*feed)->finish();
        feed->reset();
      }
      live.clear();
      work.reset();
      ioc.stop();
    });
    thread.join();
  }
};

Links::Links(const ServeConfig& config, const link::MissionDictionary& mission, LinkRegistry& registry)
    : impl_(std::make_unique<Impl>(config, mission, registry)) {}
Links::~Links() { stop(); }
Result<bool> Links::start() { return impl_->start(); }
void Links::stop() { impl_->stop(); }
unsigned short Links::tcp_port() const { return impl_->acceptor ? impl_->acceptor->local_endpoint().port() : 0; }
unsigned short Links::udp_port() const { return impl_->udp_socket ? impl_->udp_socket->local_endpoint().port() : 0; }

}  // namespace staracc::service
