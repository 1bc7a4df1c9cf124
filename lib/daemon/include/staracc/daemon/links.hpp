// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's links, all feeding the one incremental decoder (lib/link): a TCP server
// stations connect to, TCP clients that connect to stations' servers and reconnect
// with backoff, a UDP socket (whole CADUs per datagram), and a drop directory whose
// files are ingested once they stop growing and then moved to done/ or failed/.
// Sockets run on one I/O thread, the drop directory on a thread of its own. Every
// byte a live link receives is appended to its raw archive first (raw_archive.hpp);
// decoded batches go to the one store writer (store_writer.hpp), so no link ever
// waits on the database.

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "staracc/api/handler.hpp"
#include "staracc/api/prometheus.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/store_writer.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::daemon {

// Decoded samples queued for the store writer above which TCP links stop reading (the
// stations wait) and the daemon is not ready (/readyz).
constexpr std::size_t kMaxBacklogSamples = 400000;

// Every link's state and counters, for the API and /metrics.
class LinkRegistry {
 public:
  struct Entry {
    std::string name;
    api::LinkKind kind = api::LinkKind::kFile;
    api::LinkState state = api::LinkState::kIdle;
    telemetry::LinkCounters counters;
    std::string last_data_time;
    double state_since = 0;           // unix seconds: when the state last changed
    double last_data = 0;             // unix seconds: when CADUs last arrived (0: never)
    std::uint64_t accept_errors = 0;  // connections the link could not accept
    std::string last_error;
    // Why the link's raw archive cannot be written, so that it has stopped reading
    // (empty: it can), and since when (unix seconds).
    std::string archive_error;
    double archive_failing_since = 0;
    std::uint64_t datagrams_dropped = 0;  // UDP datagrams not taken: the archive failed
  };
  // A link's entry, made on first use.
  void update(const std::string& name, api::LinkKind kind, api::LinkState state);
  void add_counters(const std::string& name, const telemetry::LinkCounters& delta, bool data);
  void accept_error(const std::string& name, const std::string& what);
  // The link's raw archive cannot be written (`why`), or can again (empty).
  void archive_failing(const std::string& name, const std::string& why);
  void datagram_dropped(const std::string& name);
  // The links that stopped reading because their raw archive cannot be written, each
  // a sentence for /healthz.
  std::vector<std::string> archive_problems() const;
  std::vector<api::LinkStatus> snapshot() const;
  // Keeps every link's counters at `now`, at most once per api::kLinkHistoryStep_s and
  // for the last api::kLinkHistoryPoints (the links' rates over time); the I/O thread
  // calls it each second.
  void record_history(double now);
  // A link's kept counters, oldest first, then its counters at `now`; none for a link
  // the registry does not know.
  std::vector<api::LinkCountersAt> history(const std::string& name, double now) const;
  std::vector<Entry> entries() const;
  // Every link's metrics, one family per counter (docs/operations.md, "Metrics").
  void write_metrics(api::Exposition& out) const;

 private:
  Entry& entry(const std::string& name);
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  // Outside Entry, so entries() and snapshot() do not copy a day of history.
  std::map<std::string, std::deque<api::LinkCountersAt>> history_;
  double last_recorded_ = 0;
};

class Links {
 public:
  Links(const ServeConfig& config, const mission::MissionDictionary& mission,
        LinkRegistry& registry, StoreWriter& writer);
  ~Links();
  // Binds the listeners and starts the I/O thread; an error names the setting.
  // `tick`, when given, is called on the I/O thread every second (the watchdog's
  // proof that the thread is turning, systemd.hpp).
  Result<void> start(std::function<void()> tick = {});
  // Stops accepting, hands every feed's last batch to the writer, joins the threads.
  void stop();
  // The bound ports (after start), for tests that ask for port 0.
  unsigned short tcp_port() const;
  unsigned short udp_port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Decodes again each raw archive file that a stop or a crash left open, from the
// offset its last stored batch recorded, so that what was received but not stored
// is stored now; call once at start, before the links. Returns how many files.
Result<std::size_t> recover_raw_archives(const ServeConfig& config,
                                         const mission::MissionDictionary& mission,
                                         StoreWriter& writer, LinkRegistry& registry);

}  // namespace staracc::daemon
