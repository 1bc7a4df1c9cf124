// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/links.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "staracc/core/time.hpp"
#include "staracc/daemon/log.hpp"
#include "staracc/daemon/raw_archive.hpp"
#include "staracc/link/counters_json.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/store/store.hpp"

namespace staracc::daemon {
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
  Entry e;
  e.name = name;
  e.state_since = unix_now();
  entries_.push_back(std::move(e));
  return entries_.back();
}

void LinkRegistry::update(const std::string& name, api::LinkKind kind, api::LinkState state) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  e.kind = kind;
  if (e.state != state) e.state_since = unix_now();
  e.state = state;
}

void LinkRegistry::add_counters(const std::string& name, const telemetry::LinkCounters& delta,
                                bool data) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  e.counters += delta;
  if (data) {
    e.last_data = unix_now();
    e.last_data_time = format_iso8601(e.last_data);
  }
}

void LinkRegistry::accept_error(const std::string& name, const std::string& what) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  ++e.accept_errors;
  e.last_error = format_iso8601(unix_now()) + " cannot accept: " + what;
}

void LinkRegistry::archive_failing(const std::string& name, const std::string& why) {
  const std::lock_guard lock(mutex_);
  Entry& e = entry(name);
  if (why.empty()) {
    e.archive_error.clear();
    e.archive_failing_since = 0;
    return;
  }
  e.archive_error = why;
  e.archive_failing_since = unix_now();
  e.last_error = format_iso8601(e.archive_failing_since) + " raw archive: " + why;
}

void LinkRegistry::datagram_dropped(const std::string& name) {
  const std::lock_guard lock(mutex_);
  ++entry(name).datagrams_dropped;
}

std::vector<std::string> LinkRegistry::archive_problems() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const Entry& e : entries_) {
    if (e.archive_error.empty()) continue;
    out.push_back(e.name + ": the raw archive cannot be written since " +
                  format_iso8601(e.archive_failing_since) + " (" + e.archive_error +
                  "); the link has stopped reading");
  }
  return out;
}

std::vector<LinkRegistry::Entry> LinkRegistry::entries() const {
  const std::lock_guard lock(mutex_);
  return entries_;
}

std::vector<api::LinkStatus> LinkRegistry::snapshot() const {
  const std::lock_guard lock(mutex_);
  std::vector<api::LinkStatus> out;
  for (const Entry& e : entries_) {
    out.push_back(
        {e.name, e.kind, e.state, e.counters, e.last_data_time, e.accept_errors, e.last_error});
  }
  return out;
}

namespace {

api::LinkCountersAt counters_at(const telemetry::LinkCounters& c, double now) {
  return {now,
          c.bytes,
          c.cadus,
          c.frames,
          c.crc_errors + c.rs_uncorrectable,
          c.packets,
          c.packets_missing,
          c.attitude_samples + c.aux_samples + c.orbit_angle_samples + c.dual_samples};
}

}  // namespace

void LinkRegistry::record_history(double now) {
  const std::lock_guard lock(mutex_);
  if (last_recorded_ != 0 && now - last_recorded_ < api::kLinkHistoryStep_s) return;
  last_recorded_ = now;
  for (const Entry& e : entries_) {
    std::deque<api::LinkCountersAt>& kept = history_[e.name];
    kept.push_back(counters_at(e.counters, now));
    while (kept.size() > api::kLinkHistoryPoints) kept.pop_front();
  }
}

std::vector<api::LinkCountersAt> LinkRegistry::history(const std::string& name, double now) const {
  const std::lock_guard lock(mutex_);
  const auto e = std::find_if(entries_.begin(), entries_.end(),
                              [&name](const Entry& x) { return x.name == name; });
  if (e == entries_.end()) return {};
  std::vector<api::LinkCountersAt> out;
  if (const auto kept = history_.find(name); kept != history_.end()) {
    out.assign(kept->second.begin(), kept->second.end());
  }
  out.push_back(counters_at(e->counters, now));
  return out;
}

namespace {

// Up: doing its job (a server listening, a station connected, the drop directory
// watched or being read); down: dialling, waiting to dial again, not started.
bool is_up(api::LinkState s) {
  return s == api::LinkState::kListening || s == api::LinkState::kConnected ||
         s == api::LinkState::kWatching || s == api::LinkState::kIngesting;
}

}  // namespace

namespace {

// Whether each live link's raw archive takes its bytes, and the datagrams dropped
// while one did not (docs/store.md, "Raw archives").
void write_archive_metrics(api::Exposition& out, const std::vector<LinkRegistry::Entry>& entries) {
  out.family("staracc_link_archive_failing", "gauge",
             "1 while a link's raw archive cannot be written, so that it has stopped reading.");
  for (const LinkRegistry::Entry& e : entries) {
    if (e.state != api::LinkState::kDone)
      out.sample("staracc_link_archive_failing", {{"link", e.name}},
                 e.archive_error.empty() ? 0 : 1);
  }
  out.family("staracc_link_datagrams_dropped_total", "counter",
             "UDP datagrams dropped because the raw archive could not be written.");
  for (const LinkRegistry::Entry& e : entries) {
    if (e.kind == api::LinkKind::kUdp)
      out.sample("staracc_link_datagrams_dropped_total", {{"link", e.name}},
                 static_cast<double>(e.datagrams_dropped));
  }
}

}  // namespace

// Families are written whole (every link's sample of one metric together), as the
// format requires. The raw archives' recovery at start is a link in the counters
// but has no up or state: it is not a link that can go down.
void LinkRegistry::write_metrics(api::Exposition& out) const {
  const std::lock_guard lock(mutex_);
  auto live = [](const Entry& e) { return e.state != api::LinkState::kDone; };
  out.family("staracc_link_up", "gauge",
             "1 while a link does its job (listening, connected, watching), else 0.");
  for (const Entry& e : entries_) {
    if (live(e)) out.sample("staracc_link_up", {{"link", e.name}}, is_up(e.state) ? 1 : 0);
  }
  out.family("staracc_link_state_info", "gauge", "A link's state and kind, as a label.");
  for (const Entry& e : entries_) {
    if (!live(e)) continue;
    out.sample("staracc_link_state_info",
               {{"link", e.name},
                {"kind", api::link_kind_name(e.kind)},
                {"state", api::link_state_name(e.state)}},
               1);
  }
  out.family("staracc_link_last_data_timestamp_seconds", "gauge",
             "When data last arrived on a link, unix seconds.");
  for (const Entry& e : entries_) {
    if (e.last_data > 0)
      out.sample("staracc_link_last_data_timestamp_seconds", {{"link", e.name}}, e.last_data);
  }
  std::vector<std::vector<std::pair<std::string_view, std::uint64_t>>> counters;
  counters.reserve(entries_.size());
  for (const Entry& e : entries_) counters.push_back(link::scalar_counters(e.counters));
  const std::size_t n_counters = counters.empty() ? 0 : counters.front().size();
  for (std::size_t c = 0; c < n_counters; ++c) {
    const std::string name = "staracc_link_" + std::string(counters.front()[c].first) + "_total";
    const std::string_view help = link::counter_help(counters.front()[c].first);
    out.family(name, "counter", help.empty() ? "A link counter." : help);
    for (std::size_t l = 0; l < entries_.size(); ++l) {
      out.sample(name, {{"link", entries_[l].name}}, static_cast<double>(counters[l][c].second));
    }
  }
  struct VcMetric {
    const char* name;
    const char* help;
    std::uint64_t telemetry::VcCounters::*field;
  };
  for (const VcMetric& m : {
           VcMetric{"staracc_link_vc_frames_total", "Good frames per virtual channel.",
                    &telemetry::VcCounters::frames},
           VcMetric{"staracc_link_vc_gaps_total", "Jumps in a virtual channel's frame count.",
                    &telemetry::VcCounters::gaps},
           VcMetric{"staracc_link_frames_lost_total", "Frames missing in those jumps.",
                    &telemetry::VcCounters::frames_lost},
           VcMetric{"staracc_link_packets_broken_total",
                    "Packets dropped because a frame gap cut them.",
                    &telemetry::VcCounters::packets_broken},
       }) {
    out.family(m.name, "counter", m.help);
    for (const Entry& e : entries_) {
      for (std::size_t v = 0; v < e.counters.vc.size(); ++v) {
        const telemetry::VcCounters& x = e.counters.vc[v];
        if (x.frames == 0 && x.gaps == 0) continue;
        out.sample(m.name, {{"link", e.name}, {"vc", std::to_string(v)}},
                   static_cast<double>(x.*m.field));
      }
    }
  }
  write_archive_metrics(out, entries_);
  out.family("staracc_link_accept_errors_total", "counter",
             "Stations a TCP server link could not accept (out of descriptors).");
  for (const Entry& e : entries_) {
    if (e.kind == api::LinkKind::kTcpServer) {
      out.sample("staracc_link_accept_errors_total", {{"link", e.name}},
                 static_cast<double>(e.accept_errors));
    }
  }
}

// --- feeds ------------------------------------------------------------------------------

namespace {

constexpr std::size_t kBatchSamples = 5000;  // one short transaction
constexpr std::size_t kMaxBacklog = kMaxBacklogSamples;
constexpr std::size_t kMaxRotationTail = 16 << 20;  // bytes carried into a new day's file

}  // namespace

// One stream of bytes into the store: its raw archive (live links), its decoder and
// the batch it gathers for the store writer. Lives on the thread that pushes to it.
class Feed {
 public:
  struct Options {
    std::string link, source, kind;
    std::optional<std::filesystem::path> raw_dir;  // live links: archive every byte first
    std::optional<store::RawCheckpoint> resume;    // recovery: the file and offset decoded
    std::optional<std::int64_t> size_bytes;
  };

  static Result<std::unique_ptr<Feed>> open(StoreWriter& w, const mission::MissionDictionary& m,
                                            LinkRegistry& r, Options o) {
    auto f = std::unique_ptr<Feed>(new Feed(w, m, r, std::move(o)));
    if (f->options_.raw_dir) {
      auto raw = RawArchive::open(*f->options_.raw_dir, f->options_.link);
      if (!raw) return raw.failure();
      f->raw_.emplace(std::move(raw).value());
    }
    f->id_ = w.begin(f->options_.source, f->options_.kind, f->options_.size_bytes);
    return f;
  }

  // Archives, then decodes what the archive took; a full batch goes to the writer at
  // once. The raw archive is the link's acknowledgement (docs/store.md, "Raw
  // archives"): false when it could not take every byte, which are then held here, and
  // the caller reads nothing more from its station until retry() is true.
  bool push(std::span<const std::uint8_t> bytes) {
    if (!raw_) {
      decode(bytes);
      return true;
    }
    if (!held_.empty()) {
      held_.insert(held_.end(), bytes.begin(), bytes.end());
      return false;
    }
    return archive(bytes);
  }

  // Offers the held bytes to the archive again, no more often than the backoff allows:
  // true once they are all written and decoded, so the link may read again.
  bool retry() {
    if (held_.empty()) return true;
    if (std::chrono::steady_clock::now() < next_try_) return false;
    const std::vector<std::uint8_t> held = std::exchange(held_, {});
    return archive(held);
  }

  // The archive cannot be written: the link must not read.
  bool stalled() const { return !held_.empty(); }

  // Once a second: what was decoded goes to the writer, the archive to disk, the
  // counters to the registry; at a new UTC day, a new archive file.
  void flush() {
    hand_over(false);
    if (raw_) {
      (void)retry();
      if (auto r = raw_->sync(); !r) {
        // The kernel could not make the bytes durable (EIO): the same fault as a write
        // that fails, to be seen by the operator; what is written stays.
        failing(r.error());
      } else if (held_.empty()) {
        recovered();
      }
      if (utc_day(unix_now()) != raw_->day() && held_.empty()) rotate();
    }
    report();
  }

  // The end of the stream: everything goes to the writer, the archive is closed.
  std::future<Result<store::IngestSummary>> finish() {
    if (!held_.empty() && !retry()) {
      log(Level::kError, options_.link + ": " + std::to_string(held_.size()) +
                             " byte(s) received could not be written to the raw archive before "
                             "the link closed; the station must send them again");
    }
    decoder_->finish();
    auto s = sink_.take();
    const auto cp = checkpoint(/*closed=*/true);
    writer_.write(id_, std::move(s), cp);
    report();
    telemetry::LinkCounters total = before_;
    total += decoder_->counters();
    return writer_.finish(id_, total);
  }

  const telemetry::LinkCounters& counters() const { return decoder_->counters(); }

 private:
  Feed(StoreWriter& w, const mission::MissionDictionary& m, LinkRegistry& r, Options o)
      : writer_(w),
        mission_(m),
        registry_(r),
        options_(std::move(o)),
        decoder_(std::make_unique<link::Decoder>(m, sink_)) {}

  // The checkpoint of what the writer has been handed so far: a restart decodes the
  // file again from the decoder's resume offset (lib/link/decoder.hpp).
  std::optional<store::RawCheckpoint> checkpoint(bool closed) const {
    if (raw_) return store::RawCheckpoint{raw_->path(), decoder_->resume_offset(), closed};
    if (options_.resume) {
      return store::RawCheckpoint{options_.resume->file,
                                  options_.resume->resume_offset + decoder_->resume_offset(),
                                  closed};
    }
    return std::nullopt;
  }

  void decode(std::span<const std::uint8_t> bytes) {
    decoder_->push(bytes);
    if (sink_.size() >= kBatchSamples) hand_over(false);
  }

  // Writes to the archive and decodes what it took; what it did not is held.
  bool archive(std::span<const std::uint8_t> bytes) {
    std::span<const std::uint8_t> rest = bytes;
    const auto r = raw_->append(rest);
    decode(bytes.first(bytes.size() - rest.size()));
    if (r) {
      recovered();
      return true;
    }
    held_.assign(rest.begin(), rest.end());
    failing(r.error());
    backoff_ms_ = std::clamp(backoff_ms_ * 2, 100, 5000);
    next_try_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(backoff_ms_);
    return false;
  }

  void failing(const std::string& why) {
    if (!archive_error_.empty()) return;  // logged once per fault
    archive_error_ = why;
    log(Level::kError, options_.link + ": the raw archive cannot be written (" + why +
                           "); reading from the station is paused until it can");
    // For the API without the file's path (an unauthenticated client reads /healthz).
    std::string reason = why;
    if (const std::string prefix = raw_->path() + ": "; reason.starts_with(prefix))
      reason.erase(0, prefix.size());
    registry_.archive_failing(options_.link, reason);
  }

  void recovered() {
    if (archive_error_.empty()) return;
    log(Level::kInfo, options_.link + ": the raw archive is written again; reading resumes");
    archive_error_.clear();
    backoff_ms_ = 0;
    registry_.archive_failing(options_.link, "");
  }

  void hand_over(bool closed) {
    auto cp = checkpoint(closed);
    if (sink_.size() == 0 && (!cp || (cp->resume_offset == handed_offset_ && !closed))) return;
    if (cp) handed_offset_ = cp->resume_offset;
    writer_.write(id_, sink_.take(), std::move(cp));
  }

  void report() {
    const telemetry::LinkCounters& now = decoder_->counters();
    if (now.bytes == reported_.bytes) return;
    telemetry::LinkCounters delta = now;
    delta -= reported_;
    // Data is a CADU, or for level-0 input a packet, not bytes alone (garbage).
    const bool data = now.cadus != reported_.cadus || now.packets != reported_.packets ||
                      now.unknown_apid != reported_.unknown_apid;
    registry_.add_counters(options_.link, delta, data);
    reported_ = now;
  }

  // A new day's file. The bytes the decoder may still need (a CADU or a packet in
  // reassembly) are carried into it, so each file decodes whole on its own.
  void rotate() {
    const std::uint64_t resume = decoder_->resume_offset();
    auto tail = raw_->read_from(resume, kMaxRotationTail);
    auto next = RawArchive::open(*options_.raw_dir, options_.link);
    if (!next) {
      log(Level::kError, options_.link + ": " + next.error());
      return;  // stay with today's file
    }
    hand_over(/*closed=*/true);
    report();
    before_ += decoder_->counters();
    raw_.emplace(std::move(next).value());
    decoder_ = std::make_unique<link::Decoder>(mission_, sink_);
    reported_ = {};
    handed_offset_ = 0;
    if (tail && !tail.value().empty()) (void)push(tail.value());
  }

  StoreWriter& writer_;
  const mission::MissionDictionary& mission_;
  LinkRegistry& registry_;
  Options options_;
  store::BatchSink sink_;
  std::unique_ptr<link::Decoder> decoder_;
  std::optional<RawArchive> raw_;
  std::vector<std::uint8_t> held_;  // received, not yet written to the archive
  std::string archive_error_;       // why the archive cannot be written; empty: it can
  int backoff_ms_ = 0;
  std::chrono::steady_clock::time_point next_try_{};
  StoreWriter::FeedId id_ = 0;
  std::uint64_t handed_offset_ = 0;
  telemetry::LinkCounters reported_, before_;
};

// Pushes a file into a feed a megabyte at a time until its end or `stop`. When the
// writer is behind, waits for it rather than read the file into memory: a dropped
// file or a raw archive being recovered may be far larger than the queue should be.
static void push_file(std::istream& in, Feed& feed, const StoreWriter& writer,
                      const std::atomic<bool>* stop) {
  std::vector<char> chunk(1 << 20);
  auto stopped = [&] { return stop != nullptr && stop->load(); };
  while (in && !stopped()) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n == 0) break;
    (void)feed.push({reinterpret_cast<const std::uint8_t*>(chunk.data()), n});  // no archive
    while (writer.backlog_samples() > kMaxBacklog && !stopped())
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

struct Links::Impl {
  Impl(const ServeConfig& c, const mission::MissionDictionary& m, LinkRegistry& r, StoreWriter& w)
      : config(c),
        mission(m),
        registry(r),
        writer(w),
        work(net::make_work_guard(ioc)),
        flush_timer(ioc) {}

  const ServeConfig& config;
  const mission::MissionDictionary& mission;
  LinkRegistry& registry;
  StoreWriter& writer;
  net::io_context ioc;
  net::executor_work_guard<net::io_context::executor_type> work;
  std::thread thread, drop_thread;
  std::function<void()> tick;  // every second on the I/O thread (the watchdog)
  std::optional<tcp::acceptor> acceptor;
  std::optional<net::steady_timer> accept_pause;
  int accept_pause_ms = 0;
  std::optional<udp::socket> udp_socket;
  std::unique_ptr<Feed> udp_feed;
  std::string udp_name;
  std::array<std::uint8_t, 65536> datagram{};
  udp::endpoint datagram_from;
  net::steady_timer flush_timer;
  std::map<int, std::unique_ptr<Feed>*> live;  // every open feed, flushed each second
  int next_id = 0;
  std::atomic<bool> stopping{false};

  Feed::Options live_feed(std::string link, std::string source, const char* kind) const {
    return {std::move(link), std::move(source), kind, std::filesystem::path(config.raw_dir),
            std::nullopt,    std::nullopt};
  }

  // A TCP connection streaming CADUs, from a station that connected or that we connected to.
  struct Connection : std::enable_shared_from_this<Connection> {
    Connection(Impl& i, tcp::socket s, std::string name, std::function<void()> on_close)
        : impl(i),
          socket(std::move(s)),
          link(std::move(name)),
          closed(std::move(on_close)),
          pause(impl.ioc) {}
    Impl& impl;
    tcp::socket socket;
    std::string link;
    std::function<void()> closed;
    std::unique_ptr<Feed> feed;
    std::array<std::uint8_t, 1 << 16> buffer{};
    net::steady_timer pause;
    int id = 0;

    void start(const std::string& source) {
      auto f =
          Feed::open(impl.writer, impl.mission, impl.registry, impl.live_feed(link, source, "tcp"));
      if (!f) {
        // Without its raw archive a feed could lose what it receives: refuse it.
        log(Level::kError, link + ": " + f.error() + "; closing the connection");
        boost::system::error_code ec;
        socket.close(ec);
        if (closed) closed();
        return;
      }
      feed = std::move(f).value();
      id = impl.next_id++;
      impl.live[id] = &feed;
      read();
    }
    void read() {
      // The writer is behind (a slow or locked store): let the station wait, TCP
      // holds its bytes, rather than queue without bound.
      if (impl.writer.backlog_samples() > kMaxBacklog) {
        pause.expires_after(std::chrono::milliseconds(50));
        pause.async_wait([self = shared_from_this()](boost::system::error_code ec) {
          if (!ec) self->read();
        });
        return;
      }
      socket.async_read_some(net::buffer(buffer), [self = shared_from_this()](
                                                      boost::system::error_code ec, std::size_t n) {
        const bool archived = n == 0 || !self->feed || self->feed->push({self->buffer.data(), n});
        if (!archived) return self->wait_for_archive(ec);
        if (ec) return self->end(ec);
        self->read();
      });
    }
    // The raw archive cannot take what was read: nothing more is read (the station's
    // TCP window fills, and it waits) until the held bytes are written; then the
    // connection goes on, or ends if the station had closed it meanwhile.
    void wait_for_archive(boost::system::error_code ended) {
      pause.expires_after(std::chrono::milliseconds(100));
      pause.async_wait([self = shared_from_this(), ended](boost::system::error_code ec) {
        if (ec || self->impl.stopping) return self->end(ec ? ec : net::error::operation_aborted);
        if (!self->feed->retry()) return self->wait_for_archive(ended);
        if (ended) return self->end(ended);
        self->read();
      });
    }
    void end(boost::system::error_code ec) {
      if (ec != net::error::eof && ec != net::error::operation_aborted)
        log(Level::kWarning, link + ": " + ec.message());
      if (ec == net::error::eof) log(Level::kInfo, link + ": the station closed the connection");
      impl.live.erase(id);
      if (feed) (void)feed->finish();
      feed.reset();
      if (closed) closed();
    }
  };

  Result<void> start() {
    boost::system::error_code ec;
    if (config.tcp_listen) {
      const auto& e = *config.tcp_listen;
      acceptor.emplace(ioc);
      accept_pause.emplace(ioc);
      const tcp::endpoint ep(net::ip::make_address(e.host, ec), e.port);
      if (!ec) acceptor->open(ep.protocol(), ec);
      if (!ec) acceptor->set_option(net::socket_base::reuse_address(true), ec);
      if (!ec) acceptor->bind(ep, ec);
      if (!ec) acceptor->listen(net::socket_base::max_listen_connections, ec);
      if (ec)
        return make_error("tcp_listen " + e.host + ":" + std::to_string(e.port) + ": " +
                          ec.message());
      registry.update(tcp_name(), api::LinkKind::kTcpServer, api::LinkState::kListening);
      accept();
    }
    if (config.udp_listen) {
      const auto& e = *config.udp_listen;
      udp_socket.emplace(ioc);
      const udp::endpoint ep(net::ip::make_address(e.host, ec), e.port);
      if (!ec) udp_socket->open(ep.protocol(), ec);
      if (!ec) udp_socket->bind(ep, ec);
      if (ec)
        return make_error("udp_listen " + e.host + ":" + std::to_string(e.port) + ": " +
                          ec.message());
      // A datagram that finds the socket's buffer full is dropped by the kernel, and
      // UDP has no resend: a deep buffer rides out the moments the I/O thread is busy
      // with a TCP station. SO_RCVBUFFORCE passes net.core.rmem_max where allowed.
      const int bytes = 16 << 20;
      if (setsockopt(udp_socket->native_handle(), SOL_SOCKET, SO_RCVBUFFORCE, &bytes,
                     sizeof bytes) != 0) {
        (void)setsockopt(udp_socket->native_handle(), SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
      }
      udp_name = "udp " + e.host + ":" + std::to_string(udp_socket->local_endpoint().port());
      const std::string& name = udp_name;
      auto f = Feed::open(writer, mission, registry,
                          live_feed(name, name + " since " + format_iso8601(unix_now()), "udp"));
      if (!f) return f.failure().in("udp_listen: ");
      udp_feed = std::move(f).value();
      live[next_id++] = &udp_feed;
      registry.update(name, api::LinkKind::kUdp, api::LinkState::kListening);
      receive();
    }
    for (const Endpoint& e : config.tcp_connect) connect(e, 1);
    if (!config.drop_dir.empty()) {
      std::error_code exists_ec;
      if (!config.create_dirs && !fs::is_directory(config.drop_dir, exists_ec)) {
        return make_error("drop_dir " + config.drop_dir +
                          ": no such directory (make it, or give --create-dirs)");
      }
      // done/ and failed/ are the daemon's own, inside it.
      for (const char* sub : {"", "done", "failed"}) {
        std::error_code fs_ec;
        fs::create_directories(fs::path(config.drop_dir) / sub, fs_ec);
        if (fs_ec) return make_error("drop_dir " + config.drop_dir + ": " + fs_ec.message());
      }
      registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
      drop_thread = std::thread([this] { watch_drop_dir(); });
    }
    flush_every_second();
    thread = std::thread([this] { ioc.run(); });
    return {};
  }

  // The drop directory's link name: no path, so that nothing of the host's layout
  // reaches an unauthenticated client of /links or /metrics.
  static constexpr const char* kDropLink = "drop-dir";

  std::string tcp_name() const {
    return "tcp-server " + config.tcp_listen->host + ":" +
           std::to_string(acceptor->local_endpoint().port());
  }

  // Accepts until stopped. An error (out of descriptors at EMFILE/ENFILE, above all)
  // is counted, logged and waited out with backoff: the loop never ends on one.
  void accept() {
    acceptor->async_accept([this](boost::system::error_code ec, tcp::socket s) {
      if (stopping || ec == net::error::operation_aborted) return;
      if (ec) {
        accept_pause_ms = std::clamp(accept_pause_ms * 2, 50, 2000);
        registry.accept_error(tcp_name(), ec.message());
        log(Level::kError, tcp_name() + ": cannot accept a station (" + ec.message() +
                               "); trying again in " + std::to_string(accept_pause_ms) + " ms");
        accept_pause->expires_after(std::chrono::milliseconds(accept_pause_ms));
        accept_pause->async_wait([this](boost::system::error_code e) {
          if (!e && !stopping) accept();
        });
        return;
      }
      accept_pause_ms = 0;
      const auto peer = s.remote_endpoint(ec);
      const std::string from =
          ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
      log(Level::kInfo, tcp_name() + ": station connected from " + from);
      registry.update(tcp_name(), api::LinkKind::kTcpServer, api::LinkState::kConnected);
      auto c = std::make_shared<Connection>(*this, std::move(s), tcp_name(), [this] {
        if (!stopping)
          registry.update(tcp_name(), api::LinkKind::kTcpServer, api::LinkState::kListening);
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
    registry.update(name, api::LinkKind::kTcpClient, api::LinkState::kConnecting);
    socket->async_connect(ep, [this, e, name, socket, backoff_s](boost::system::error_code err) {
      if (stopping) return;
      if (err) {
        // Exponential backoff, at most 30 s between attempts.
        registry.update(name, api::LinkKind::kTcpClient, api::LinkState::kRetrying);
        auto timer = std::make_shared<net::steady_timer>(ioc, std::chrono::seconds(backoff_s));
        timer->async_wait([this, e, timer, backoff_s](boost::system::error_code) {
          if (!stopping) connect(e, std::min(30, backoff_s * 2));
        });
        return;
      }
      log(Level::kInfo, name + ": connected");
      registry.update(name, api::LinkKind::kTcpClient, api::LinkState::kConnected);
      auto c = std::make_shared<Connection>(*this, std::move(*socket), name, [this, e, name] {
        if (stopping) return;
        registry.update(name, api::LinkKind::kTcpClient, api::LinkState::kRetrying);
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
                                     if (stopping || ec == net::error::operation_aborted) return;
                                     if (!ec) take_datagram(n);
                                     // A datagram error (ICMP unreachable, truncation) ends
                                     // nothing.
                                     receive();
                                   });
  }

  // A datagram is archived, or when the archive cannot be written, counted as dropped:
  // UDP has no way to make the station wait.
  void take_datagram(std::size_t n) {
    if (udp_feed->stalled() && !udp_feed->retry()) {
      registry.datagram_dropped(udp_name);
      return;
    }
    (void)udp_feed->push({datagram.data(), n});  // not taken: held, and the next are dropped
  }

  void flush_every_second() {
    flush_timer.expires_after(std::chrono::seconds(1));
    flush_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      for (auto& [id, feed] : live) {
        if (*feed) (*feed)->flush();
      }
      if (tick) tick();
      flush_every_second();
    });
  }

  // --- the drop directory, on its own thread ---------------------------------------------

  // Sleeps `seconds` in short steps, so that a stop is seen at once.
  void pause_drop(double seconds) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!stopping && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  // A file is taken once it is complete: its size and time unchanged between two scans
  // and its last write at least drop_settle_s ago, so that a writer that pauses
  // mid-file for less than that is not cut in half. (A writer that renames its file
  // into the directory once written, or names it .tmp or .part until then, is never
  // cut.) Taken files are ingested, then moved away.
  void watch_drop_dir() {
    std::map<fs::path, std::pair<std::uintmax_t, fs::file_time_type>> seen;
    std::map<fs::path, int> read_failures;
    while (!stopping) {
      std::error_code ec;
      std::vector<fs::path> ready;
      const auto now = fs::file_time_type::clock::now();
      for (const auto& entry : fs::directory_iterator(fs::path(config.drop_dir), ec)) {
        std::error_code e;
        if (!entry.is_regular_file(e)) continue;
        const fs::path& p = entry.path();
        const std::string name = p.filename().string();
        if (name.empty() || name.front() == '.' || p.extension() == ".tmp" ||
            p.extension() == ".part")
          continue;
        const auto stamp = std::make_pair(entry.file_size(e), entry.last_write_time(e));
        auto it = seen.find(p);
        if (it == seen.end() || it->second != stamp) {
          seen[p] = stamp;
          continue;
        }
        if (now - stamp.second < std::chrono::duration<double>(config.drop_settle_s)) continue;
        seen.erase(it);
        ready.push_back(p);
      }
      std::sort(ready.begin(), ready.end());
      for (const fs::path& p : ready) {
        if (stopping) break;
        ingest_dropped(p, read_failures[p]);
      }
      pause_drop(1.0);
    }
  }

  // Where a taken file goes in done/ or failed/: its own name, or when a file of that
  // name is there already (a station that sends pass.cadu every day), NAME.2.EXT,
  // NAME.3.EXT …, so that no file's bytes are ever written over.
  static fs::path unique_destination(const fs::path& dir, const fs::path& name) {
    std::error_code ec;
    fs::path to = dir / name;
    for (int n = 2; fs::exists(to, ec) || fs::exists(to.string() + ".reason", ec); ++n) {
      to = dir / (name.stem().string() + "." + std::to_string(n) + name.extension().string());
    }
    return to;
  }

  // A dropped file goes to done/ only once every sample of it is stored, to failed/
  // (with NAME.reason) only when it cannot be: it is not downlink of this mission, or
  // it could not be read three times. When the store writer stops first, the file
  // stays where it is and the next start ingests it again (idempotently).
  void ingest_dropped(const fs::path& p, int& read_failures) {
    registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kIngesting);
    std::string failure;
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    std::ifstream in(p, std::ios::binary);
    if (ec || !in) {
      if (++read_failures < 3) {
        log(Level::kWarning, std::string(kDropLink) + ": " + p.filename().string() +
                                 ": cannot read it; trying again");
        registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
        return;
      }
      failure = "cannot read the file: " + (ec ? ec.message() : std::string("cannot open it"));
    } else {
      auto f = Feed::open(writer, mission, registry,
                          {kDropLink, "drop " + p.filename().string(), "file", std::nullopt,
                           std::nullopt, static_cast<std::int64_t>(size)});
      auto& feed = f.value();  // no raw archive: opening cannot fail
      push_file(in, *feed, writer, &stopping);
      if (stopping) {
        registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
        return;  // not all read: it stays for the next start
      }
      if (in.bad()) {
        failure = "reading the file failed part way";
      }
      const telemetry::LinkCounters counters = feed->counters();
      auto pending = feed->finish();
      // Until every sample is stored, or a stop: then the file stays where it is.
      while (pending.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
        if (stopping) {
          registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
          return;
        }
      }
      auto stored = pending.get();
      feed->flush();
      if (!stored) {
        log(Level::kWarning, std::string(kDropLink) + ": " + p.filename().string() + ": " +
                                 stored.error() + "; it stays in the drop directory");
        registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
        return;
      }
      if (failure.empty()) {
        if (auto why = link::why_no_samples(counters, mission)) failure = *why;
      }
    }
    const fs::path to = unique_destination(
        fs::path(config.drop_dir) / (failure.empty() ? "done" : "failed"), p.filename());
    fs::rename(p, to, ec);
    if (ec)
      log(Level::kError,
          std::string(kDropLink) + ": cannot move " + p.filename().string() + ": " + ec.message());
    if (!failure.empty()) std::ofstream(to.string() + ".reason") << failure << '\n';
    log(failure.empty() ? Level::kInfo : Level::kError,
        std::string(kDropLink) + ": " + p.filename().string() +
            (failure.empty() ? " ingested, moved to done/" : ": " + failure));
    registry.update(kDropLink, api::LinkKind::kDropDir, api::LinkState::kWatching);
  }

  void stop() {
    if (!thread.joinable()) return;
    stopping = true;
    if (drop_thread.joinable()) drop_thread.join();
    net::post(ioc, [this] {
      boost::system::error_code ec;
      if (acceptor) acceptor->close(ec);
      if (accept_pause) accept_pause->cancel();
      if (udp_socket) udp_socket->close(ec);
      flush_timer.cancel();
      for (auto& [id, feed] : live) {
        if (*feed) (void)(*feed)->finish();
        feed->reset();
      }
      live.clear();
      work.reset();
      ioc.stop();
    });
    thread.join();
  }
};

// --- recovery ---------------------------------------------------------------------------

Result<std::size_t> recover_raw_archives(const ServeConfig& config,
                                         const mission::MissionDictionary& mission,
                                         StoreWriter& writer, LinkRegistry& registry) {
  auto store = store::Store::open(config.db, mission);
  if (!store) return store.failure();
  auto checkpoints = store.value().samples().raw_checkpoints();
  if (!checkpoints) return checkpoints.failure();
  std::map<std::string, store::RawCheckpoint> by_file;
  for (auto& c : checkpoints.value()) by_file[c.file] = c;
  std::size_t recovered = 0;
  for (const fs::path& file : raw_archive_files(config.raw_dir)) {
    const auto it = by_file.find(file.string());
    if (it != by_file.end() && it->second.closed) continue;
    const std::uint64_t from = it == by_file.end() ? 0 : it->second.resume_offset;
    std::ifstream in(file, std::ios::binary);
    if (!in) return make_error(file.string() + ": cannot read the raw archive");
    in.seekg(static_cast<std::streamoff>(from));
    auto f = Feed::open(
        writer, mission, registry,
        {"recovery", "raw " + file.filename().string() + " from " + std::to_string(from), "raw",
         std::nullopt, store::RawCheckpoint{file.string(), from, false}, std::nullopt});
    auto& feed = f.value();
    push_file(in, *feed, writer, nullptr);
    auto done = feed->finish().get();
    if (!done) return done.failure().in(file.string() + ": ");
    std::uint64_t stored = 0;
    for (const auto& [key, c] : done.value().samples) stored += c.stored;
    log(Level::kInfo, "recovery: " + file.filename().string() + " decoded again from byte " +
                          std::to_string(from) + ": " + std::to_string(stored) +
                          " sample(s) stored that a stop had not");
    ++recovered;
  }
  if (recovered > 0) registry.update("recovery", api::LinkKind::kRawArchive, api::LinkState::kDone);
  return recovered;
}

Links::Links(const ServeConfig& config, const mission::MissionDictionary& mission,
             LinkRegistry& registry, StoreWriter& writer)
    : impl_(std::make_unique<Impl>(config, mission, registry, writer)) {}
Links::~Links() { stop(); }
Result<void> Links::start(std::function<void()> tick) {
  impl_->tick = std::move(tick);
  return impl_->start();
}
void Links::stop() { impl_->stop(); }
unsigned short Links::tcp_port() const {
  return impl_->acceptor ? impl_->acceptor->local_endpoint().port() : 0;
}
unsigned short Links::udp_port() const {
  return impl_->udp_socket ? impl_->udp_socket->local_endpoint().port() : 0;
}

}  // namespace staracc::daemon
