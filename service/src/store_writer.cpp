#include "store_writer.hpp"

#include <algorithm>
#include <chrono>

#include "log.hpp"
#include "staracc/core/time.hpp"

namespace staracc::service {
StoreWriter::StoreWriter(std::string db, const mission::MissionDictionary& mission)
    : db_(std::move(db)), mission_(mission) {}

StoreWriter::~StoreWriter() { stop(0); }

Result<void> StoreWriter::start() {
  auto s = store::Store::open(db_, mission_);
  if (!s) return Error{s.error()};
  store_.emplace(std::move(s).value());
  thread_ = std::thread([this] { run(); });
  return {};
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
    FeedId feed, link::LinkCounters counters, std::optional<store::RawCheckpoint> checkpoint) {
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

Result<void> StoreWriter::apply(Message& m) {
  if (auto* b = std::get_if<Begin>(&m.what)) {
    // Batches come whole from the feeds: the writer's own batching is never used.
    auto w = store_->samples().begin_ingest(mission_, b->name, b->kind, b->size_bytes,
                                            std::size_t{1} << 30);
    if (!w) return Error{w.error()};
    writers_[m.feed] = std::move(w).value();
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
  if (!summary) return Error{summary.error()};
  f.done->set_value(std::move(summary));
  writers_.erase(it);
  return {};
}

void StoreWriter::run() {
  int backoff_ms = 0;
  std::uint64_t failures_in_a_row = 0;
  while (true) {
    Message* m = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;  // stopping, all stored
      if (stopping_ && backoff_ms > 0 && std::chrono::steady_clock::now() >= give_up_at_) break;
      m = &queue_.front();  // only this thread pops, so the reference stays valid
    }
    if (auto r = apply(*m); !r) {
      ++failures_;
      // Logged at the first failure and then every 20th, so a store that stays down
      // for an hour does not fill the log; the metric counts every one.
      if (failures_in_a_row++ % 20 == 0) {
        log(Level::kError, "store writer: " + r.error() + "; retrying (nothing is dropped)");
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

}  // namespace staracc::service
