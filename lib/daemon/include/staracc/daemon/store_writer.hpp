// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's one store writer. Every link and the drop directory hand their decoded
// batches to this thread, which stores them over one connection in short
// transactions, in the order they came. So feeds never wait on each other's locks,
// the I/O threads never wait on SQLite at all, and a failed or busy write is retried
// with backoff, never dropped: the batch stays at the head of the queue until it is
// stored (docs/store.md, "One writer"). A store that became unreachable or unwritable
// (a PostgreSQL restart, a full or read-only disk) is reopened with backoff; a damaged
// store, or an SQLite file deleted or replaced under the daemon, is written no more
// (never made anew), and problem() says why until a restart.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "staracc/mission/dictionary.hpp"
#include "staracc/store/store.hpp"

namespace staracc::daemon {

class StoreWriter {
 public:
  using FeedId = std::uint64_t;

  StoreWriter(std::string db, const mission::MissionDictionary& mission);
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  // Opens the writer's connection and starts its thread.
  Result<void> start();

  // A new ingest source; later calls with the id it returns store under it.
  FeedId begin(std::string source_name, std::string kind, std::optional<std::int64_t> size_bytes);
  void write(FeedId feed, store::SampleBatch batch,
             std::optional<store::RawCheckpoint> checkpoint = std::nullopt);
  // Ends a source. The future holds its summary once every batch of the source is
  // stored, or an error when the writer was stopped first.
  std::future<Result<store::IngestSummary>> finish(
      FeedId feed, telemetry::LinkCounters counters,
      std::optional<store::RawCheckpoint> checkpoint = std::nullopt);

  // Samples queued and not yet stored; feeds that can wait (TCP) pause reading above
  // a limit, so a slow disk slows the stations down instead of filling memory.
  std::size_t backlog_samples() const { return backlog_.load(); }
  std::uint64_t write_failures() const { return failures_.load(); }
  std::uint64_t batches_stored() const { return stored_.load(); }
  // Why the writer cannot store now, a sentence for /healthz; empty while it can.
  std::string problem() const;
  // Whether one store call has been running for longer than `within` (the watchdog:
  // a writer that retries is turning, one that hangs in a call is not).
  bool stuck(std::chrono::steady_clock::duration within) const;

  // Stores what is queued, retrying failures for at most `drain_s`, then stops. What
  // could not be stored by then is still in the raw archives (and drop files stay in
  // the drop directory), so the next start stores it.
  void stop(double drain_s = 10);

 private:
  struct Begin {
    std::string name, kind;
    std::optional<std::int64_t> size_bytes;
  };
  struct Write {
    store::SampleBatch batch;
    std::optional<store::RawCheckpoint> checkpoint;
  };
  struct Finish {
    telemetry::LinkCounters counters;
    std::optional<store::RawCheckpoint> checkpoint;
    std::shared_ptr<std::promise<Result<store::IngestSummary>>> done;
  };
  struct Message {
    FeedId feed = 0;
    std::variant<Begin, Write, Finish> what;
  };

  void push(Message m);
  void run();
  // Applies one message; an error leaves it to be tried again.
  Result<void> apply(Message& m);
  // The source's ingest begun on the current connection (a Begin, or again after a
  // reconnection).
  Result<void> begin_on_store(FeedId feed, const Begin& b);
  // apply() on a connection that is sound, after the store's identity is checked.
  Result<void> attempt(Message& m);
  // A new connection in place of one that failed, and each open source begun on it
  // again; the mission must exist (the store is never made here).
  Result<void> reconnect();
  // An SQLite file deleted or replaced since start() (another inode, or none): an
  // error saying so. A PostgreSQL store has no file to check.
  Result<void> check_identity() const;
  void set_problem(std::optional<ErrorKind> kind);
  // Writes no more, for `why` (the writer's thread only).
  void halt(std::string why);
  // Whether the writer may still write: not halted, and its SQLite file the one it
  // opened (else it halts, saying why).
  bool still_ours();

  const std::string db_;
  const mission::MissionDictionary& mission_;
  std::optional<store::Store> store_;
  std::map<FeedId, std::unique_ptr<store::IngestWriter>> writers_;
  std::map<FeedId, Begin> begun_;  // the open sources, to begin again on a new connection
  std::optional<std::pair<std::uint64_t, std::uint64_t>> identity_;  // SQLite: device, inode
  std::string halted_;  // why nothing more is written (a damaged or replaced store)
  std::atomic<bool> halted_now_{false};  // halted_ is set, for other threads

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Message> queue_;
  bool stopping_ = false;
  bool stopped_ = false;  // the thread has ended: nothing more is stored
  std::chrono::steady_clock::time_point give_up_at_{};
  FeedId next_id_ = 1;
  std::thread thread_;
  std::atomic<std::size_t> backlog_{0};
  std::atomic<std::uint64_t> failures_{0}, stored_{0};
  std::atomic<std::int64_t> attempt_started_ns_{0};  // steady clock; 0 between calls
  mutable std::mutex problem_mutex_;
  std::optional<ErrorKind> problem_;  // the last attempt's failure; none after a success
  double problem_since_ = 0;
};

}  // namespace staracc::daemon
