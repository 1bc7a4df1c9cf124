// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/store_writer.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>

#include "staracc/core/time.hpp"
#include "staracc/daemon/log.hpp"

namespace staracc::daemon {
StoreWriter::StoreWriter(std::string db, const mission::MissionDictionary& mission)
    : db_(std::move(db)), mission_(mission) {}

StoreWriter::~StoreWriter() { stop(0); }

namespace {

// The device and inode of an SQLite file, or none when it is missing.
std::optional<std::pair<std::uint64_t, std::uint64_t>> file_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return std::pair<std::uint64_t, std::uint64_t>{st.st_dev, st.st_ino};
}

}  // namespace

Result<void> StoreWriter::start() {
  auto s = store::Store::open(db_, mission_);
  if (!s) return s.failure();
  store_.emplace(std::move(s).value());
  if (!store::is_postgres_location(db_)) identity_ = file_identity(db_);
  thread_ = std::thread([this] { run(); });
  return {};
}

Result<void> StoreWriter::check_identity() const {
  if (!identity_) return {};
  const auto now = file_identity(db_);
  if (now == identity_) return {};
  return make_error(ErrorKind::kCorrupt,
                    db_ + (now ? " was replaced by another file" : " was deleted") +
                        " while the daemon ran: nothing more is written to it, and no new store "
                        "is made in its place (the raw archives keep what arrives); put the "
                        "store back and restart the daemon");
}

Result<void> StoreWriter::reconnect() {
  writers_.clear();
  store_.reset();
  auto s = store::Store::open(db_, mission_, store::MissionUse::kExisting);
  if (!s) return s.failure();
  store_.emplace(std::move(s).value());
  for (const auto& [id, b] : begun_) {
    if (auto r = begin_on_store(id, b); !r) {
      writers_.clear();
      store_.reset();
      return r;
    }
  }
  log(Level::kInfo, "store writer: connected again to " + store::redacted_location(db_));
  return {};
}

void StoreWriter::set_problem(std::optional<ErrorKind> kind) {
  const std::lock_guard lock(problem_mutex_);
  if (!kind) {
    problem_.reset();
    problem_since_ = 0;
    return;
  }
  if (!problem_) problem_since_ = unix_now();
  problem_ = kind;
}

void StoreWriter::halt(std::string why) {
  halted_ = std::move(why);
  halted_now_ = true;
  set_problem(ErrorKind::kCorrupt);
}

bool StoreWriter::still_ours() {
  if (!halted_.empty()) return false;
  auto r = check_identity();
  if (!r) halt(r.error());
  return r.ok();
}

bool StoreWriter::stuck(std::chrono::steady_clock::duration within) const {
  const std::int64_t started = attempt_started_ns_.load();
  return started != 0 &&
         std::chrono::steady_clock::now().time_since_epoch().count() - started > within.count();
}

std::string StoreWriter::problem() const {
  const std::lock_guard lock(problem_mutex_);
  // A lock waited out for a moment is no problem: only a fault that lasts, or one that
  // no retry mends.
  if (!problem_ || (!halted_now_.load() && unix_now() - problem_since_ < 5)) return "";
  // By kind, without the store's own text (it names files): the log has that.
  const char* why = *problem_ == ErrorKind::kBusy ? "another writer holds its lock"
                    : *problem_ == ErrorKind::kUnavailable
                        ? "it cannot be reached or written (a full or read-only disk, an I/O "
                          "error, a database server gone); retrying"
                    : *problem_ == ErrorKind::kCorrupt
                        ? "it is damaged, or its file was deleted or replaced; nothing more is "
                          "written until an operator acts (the log says what)"
                        : "its writes fail (the log says why); retrying";
  return "the store cannot be written since " + format_iso8601(problem_since_) + ": " + why + " (" +
         std::to_string(backlog_.load()) +
         " sample(s) wait; the raw archives hold what the links received)";
}

StoreWriter::FeedId StoreWriter::begin(std::string source_name, std::string kind,
                                       std::optional<std::int64_t> size_bytes) {
  FeedId id = 0;
  {
    const std::lock_guard lock(mutex_);
    id = next_id_++;
  }
  push({id, Begin{std::move(source_name), std::move(kind), size_bytes}});
  return id;
}

void StoreWriter::write(FeedId feed, store::SampleBatch batch,
                        std::optional<store::RawCheckpoint> checkpoint) {
  if (batch.empty() && !checkpoint) return;
  backlog_ += batch.size();
  push({feed, Write{std::move(batch), std::move(checkpoint)}});
}

std::future<Result<store::IngestSummary>> StoreWriter::finish(
    FeedId feed, telemetry::LinkCounters counters, std::optional<store::RawCheckpoint> checkpoint) {
  auto done = std::make_shared<std::promise<Result<store::IngestSummary>>>();
  auto future = done->get_future();
  push({feed, Finish{counters, std::move(checkpoint), done}});
  return future;
}

void StoreWriter::push(Message m) {
  {
    const std::lock_guard lock(mutex_);
    if (stopped_) {
      // Stopped: nothing will store it (the raw archive has it).
      if (auto* f = std::get_if<Finish>(&m.what))
        f->done->set_value(make_error("the store writer has stopped"));
      return;
    }
    queue_.push_back(std::move(m));
  }
  wake_.notify_one();
}

Result<void> StoreWriter::begin_on_store(FeedId feed, const Begin& b) {
  // Batches come whole from the feeds: the writer's own batching is never used.
  auto w =
      store_->samples().begin_ingest(mission_, b.name, b.kind, b.size_bytes, std::size_t{1} << 30);
  if (!w) return w.failure();
  writers_[feed] = std::move(w).value();
  return {};
}

Result<void> StoreWriter::apply(Message& m) {
  if (auto* b = std::get_if<Begin>(&m.what)) {
    STARACC_TRY(begin_on_store(m.feed, *b));
    begun_[m.feed] = *b;
    return {};
  }
  const auto it = writers_.find(m.feed);
  if (it == writers_.end())
    return make_error("a batch for a source that was never begun");  // a bug
  if (auto* w = std::get_if<Write>(&m.what)) {
    if (auto r = it->second->write(w->batch, w->checkpoint); !r) return r;
    backlog_ -= w->batch.size();
    ++stored_;
    return {};
  }
  auto& f = std::get<Finish>(m.what);
  if (auto r = it->second->write({}, f.checkpoint); !r) return r;
  auto summary = it->second->finish(f.counters);
  if (!summary) return summary.failure();
  f.done->set_value(std::move(summary));
  writers_.erase(it);
  begun_.erase(m.feed);
  return {};
}

Result<void> StoreWriter::attempt(Message& m) {
  if (!still_ours()) return make_error(ErrorKind::kCorrupt, halted_);
  if (!store_) STARACC_TRY(reconnect());
  auto r = apply(m);
  if (r) return r;
  if (r.kind() == ErrorKind::kCorrupt) {
    halt(r.error() + "; nothing more is written to it");
  } else if (r.kind() == ErrorKind::kUnavailable || store_->connection_lost()) {
    // A lost connection, a full or read-only disk: a new connection once it passes
    // (SQLite too: one that met a failed write may keep a stale view of the file).
    writers_.clear();
    store_.reset();
  }
  return r;
}

void StoreWriter::run() {
  int backoff_ms = 0;
  std::uint64_t failures_in_a_row = 0;
  while (true) {
    Message* m = nullptr;
    {
      std::unique_lock lock(mutex_);
      // Idle, the store's file is still checked each second, so that /healthz says at
      // once that it was deleted or replaced, not at the next write.
      while (!wake_.wait_for(lock, std::chrono::seconds(1),
                             [&] { return stopping_ || !queue_.empty(); })) {
        if (halted_.empty() && !still_ours()) log(Level::kError, "store writer: " + halted_);
      }
      if (queue_.empty()) break;  // stopping, all stored
      if (stopping_ && backoff_ms > 0 && std::chrono::steady_clock::now() >= give_up_at_) break;
      if (stopping_ && !halted_.empty()) break;  // nothing will be written: no drain
      m = &queue_.front();  // only this thread pops, so the reference stays valid
    }
    attempt_started_ns_ = std::chrono::steady_clock::now().time_since_epoch().count();
    auto r = attempt(*m);
    attempt_started_ns_ = 0;
    if (!r) {
      ++failures_;
      set_problem(r.kind());
      // Logged at the first failure and then every 20th, so a store that stays down
      // for an hour does not fill the log; the metric counts every one.
      if (failures_in_a_row++ % 20 == 0) {
        log(Level::kError, "store writer: " + r.error() +
                               (halted_.empty() ? "; retrying (nothing is dropped)" : ""));
      }
      backoff_ms = std::clamp(backoff_ms * 2, 50, 5000);
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(backoff_ms),
                     [&] { return stopping_ && std::chrono::steady_clock::now() >= give_up_at_; });
      continue;
    }
    if (failures_in_a_row > 0)
      log(Level::kInfo, "store writer: storing again after " + std::to_string(failures_in_a_row) +
                            " failed attempt(s)");
    failures_in_a_row = 0;
    backoff_ms = 0;
    set_problem(std::nullopt);
    const std::lock_guard lock(mutex_);
    queue_.pop_front();
  }
  // What is left could not be stored before the stop: its sources say so.
  const std::lock_guard lock(mutex_);
  stopped_ = true;
  std::size_t left = 0;
  for (Message& m : queue_) {
    if (auto* w = std::get_if<Write>(&m.what)) left += w->batch.size();
    if (auto* f = std::get_if<Finish>(&m.what))
      f->done->set_value(make_error("stopped before every sample was stored"));
  }
  if (left > 0)
    log(Level::kWarning, "store writer: " + std::to_string(left) +
                             " sample(s) not stored before the stop; the next start stores them "
                             "from the raw archives");
  queue_.clear();
}

void StoreWriter::stop(double drain_s) {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
    give_up_at_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(drain_s));
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  writers_.clear();
  store_.reset();
}

}  // namespace staracc::daemon
