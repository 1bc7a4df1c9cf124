// SPDX-License-Identifier: Apache-2.0
#include "staracc/store/store.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"
#include "test_store.hpp"

namespace staracc::store {
namespace {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-store-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    auto m = mission::default_mission();
    ASSERT_TRUE(m.ok()) << m.error();
    mission_ = m.value();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<std::uint8_t> archive(double orbits, std::uint64_t seed, double start_offset_s = 0) {
    sim::Scenario sc = sim::pujiang1_scenario(orbits, seed);
    sc.start_time += start_offset_s;
    data_ = sim::simulate(sc);
    std::vector<std::uint8_t> bytes;
    sim::write_archive(data_, mission_, {}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
    return bytes;
  }

  IngestSummary ingest(Store& store, const std::string& name, std::span<const std::uint8_t> bytes) {
    auto w = store.samples().begin_ingest(mission_, name, "file",
                                          static_cast<std::int64_t>(bytes.size()), 1000);
    EXPECT_TRUE(w.ok());
    link::Decoder dec(mission_, *w.value());
    dec.push(bytes);
    dec.finish();
    auto r = w.value()->finish(dec.counters());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
    return r.value();
  }

  static std::uint64_t total(const IngestSummary& s, bool duplicates) {
    std::uint64_t n = 0;
    for (const auto& [k, c] : s.samples) n += duplicates ? c.duplicates : c.stored;
    return n;
  }

  std::string db() const { return testing::store_location(dir_, "t.db"); }
  std::filesystem::path dir_;
  mission::MissionDictionary mission_;
  sim::SimulatedData data_;
};

TEST_F(StoreTest, OpensAtTheNewestSchemaVersionAndReopens) {
  {
    auto s = Store::open(db());
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s.value().schema_version(), 12);  // 001_initial … 012_open_orbits
  }
  auto again = Store::open(db());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().schema_version(), 12);
}

TEST_F(StoreTest, SamplesReadBackBitIdenticalToWhatWasDecoded) {
  auto s = Store::open(db());
  ASSERT_TRUE(s.ok());
  const auto bytes = archive(0.05, 1);
  // Decode once more into memory to know exactly what the packets held.
  struct Keep : telemetry::SampleSink {
    std::vector<telemetry::AttitudeSample> aps;
    std::vector<telemetry::DualSample> dual_;
    void attitude(std::size_t u, const telemetry::AttitudeSample& a) override {
      if (u == 0) aps.push_back(a);
    }
    void aux(std::size_t, const telemetry::AuxSample&) override {}
    void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override {}
    void dual(const telemetry::DualSample& d) override { dual_.push_back(d); }
  } keep;
  link::Decoder dec(mission_, keep);
  dec.push(bytes);
  ingest(s.value(), "a.cadu", bytes);
  auto in = s.value().samples().load_interval(std::nullopt, std::nullopt);
  ASSERT_TRUE(in.ok()) << in.error();
  const auto& stored = in.value().units[0].attitude;
  ASSERT_EQ(stored.size(), keep.aps.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    ASSERT_EQ(stored[i].time, keep.aps[i].time);
    ASSERT_EQ(stored[i].q, keep.aps[i].q);  // == on doubles: bit-identical
  }
  ASSERT_EQ(in.value().dual.size(), keep.dual_.size());
  EXPECT_EQ(in.value().dual[2].q_b, keep.dual_[2].q_b);
  EXPECT_EQ(in.value().dual[2].time_a, keep.dual_[2].time_a);
}

TEST_F(StoreTest, IngestingTheSameArchiveAgainStoresNothingTwice) {
  auto s = Store::open(db());
  ASSERT_TRUE(s.ok());
  const auto bytes = archive(0.1, 2);
  const IngestSummary first = ingest(s.value(), "a.cadu", bytes);
  const auto counts = s.value().table_counts().value();
  const IngestSummary second = ingest(s.value(), "a.cadu", bytes);
  EXPECT_GT(total(first, false), 0u);
  EXPECT_EQ(total(first, true), 0u);
  EXPECT_EQ(total(second, false), 0u);
  EXPECT_EQ(total(second, true), total(first, false));
  EXPECT_EQ(s.value().table_counts().value(), counts);
  ASSERT_EQ(s.value().samples().sources().value().size(), 1u);
  EXPECT_EQ(s.value().samples().sources().value()[0].state, SourceState::kComplete);
}

TEST_F(StoreTest, OverlappingArchivesFromTwoStationsStoreEachSampleOnce) {
  auto s = Store::open(db());
  ASSERT_TRUE(s.ok());
  // Station 1 hears the first 0.4 orbit; station 2 the span from 0.2 to 0.6 orbit.
  const auto one = archive(0.4, 3);
  const auto two_full = archive(0.6, 3);
  const std::size_t union_size = data_.units[0].attitude.size();
  const std::size_t cut = (two_full.size() / 3) / 1028 * 1028;  // a CADU boundary near 0.2 orbit
  ingest(s.value(), "station1.cadu", one);
  const IngestSummary b =
      ingest(s.value(), "station2.cadu", std::span<const std::uint8_t>(two_full).subspan(cut));
  EXPECT_GT(total(b, false), 0u);  // 0.4 to 0.6 orbit is new
  EXPECT_GT(total(b, true), 0u);   // 0.2 to 0.4 orbit was in already
  EXPECT_EQ(s.value().table_counts().value()["attitude_sample"],
            static_cast<std::int64_t>(2 * union_size));
  EXPECT_EQ(s.value().samples().sources().value().size(), 2u);
}

TEST_F(StoreTest, AnIngestStoppedMidwayIsCompletedByRunningItAgain) {
  const auto bytes = archive(0.3, 4);
  std::map<std::string, std::int64_t> want;
  {
    auto clean = Store::open(testing::store_location(dir_, "clean.db"));
    ingest(clean.value(), "a.cadu", bytes);
    want = clean.value().table_counts().value();
  }
  {
    // Half the file, and the writer destroyed without finish(): as if the process
    // died; committed batches stay, the open one is rolled back.
    auto s = Store::open(db());
    auto w = s.value().samples().begin_ingest(mission_, "a.cadu", "file", std::nullopt, 1000);
    link::Decoder dec(mission_, *w.value());
    dec.push(std::span<const std::uint8_t>(bytes).first(bytes.size() / 2));
  }
  auto s = Store::open(db());
  EXPECT_EQ(s.value().samples().sources().value()[0].state, SourceState::kRunning);
  EXPECT_LT(s.value().table_counts().value()["attitude_sample"], want["attitude_sample"]);
  const IngestSummary again = ingest(s.value(), "a.cadu", bytes);
  EXPECT_GT(total(again, true), 0u);
  auto got = s.value().table_counts().value();
  EXPECT_EQ(got["attitude_sample"], want["attitude_sample"]);
  EXPECT_EQ(got["aux_sample"], want["aux_sample"]);
  EXPECT_EQ(got["dual_sample"], want["dual_sample"]);
  EXPECT_EQ(s.value().samples().sources().value()[0].state, SourceState::kComplete);
}

TEST_F(StoreTest, LoadIntervalIsHalfOpen) {
  auto s = Store::open(db());
  const auto bytes = archive(0.1, 5);
  ingest(s.value(), "a.cadu", bytes);
  const double t0 = data_.dual[0].time;
  auto in = s.value().samples().load_interval(t0, t0 + 160);
  ASSERT_TRUE(in.ok());
  EXPECT_EQ(in.value().dual.size(), 10u);  // every 16 s, from t0 inclusive to t0+160 exclusive
  for (const auto& u : in.value().units) {
    for (const auto& a : u.attitude) {
      EXPECT_GE(a.time, t0);
      EXPECT_LT(a.time, t0 + 160);
    }
  }
}

TEST_F(StoreTest, AnUnopenableDatabaseIsAClearError) {
  if (testing::testing_postgres()) {
    const std::string uri = "postgresql:///x?host=/nonexistent/dir";
    auto s = Store::open(uri);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().find(uri + ": cannot connect"), std::string::npos) << s.error();
    return;
  }
  auto s = Store::open("/nonexistent/dir/x.db");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("/nonexistent/dir/x.db: cannot open the database"), std::string::npos)
      << s.error();
}

TEST_F(StoreTest, AFailureHasAKindACallerCanActOn) {
  if (testing::testing_postgres()) {
    auto s = Store::open("postgresql:///x?host=/nonexistent/dir");
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.kind(), ErrorKind::kUnavailable) << s.error();
    return;
  }
  EXPECT_EQ(Store::open("/nonexistent/dir/x.db").kind(), ErrorKind::kUnavailable);
  // A reader never makes a store: a missing file stays missing.
  const auto missing =
      Store::open((dir_ / "missing.db").string(), "PuJiang-1", MissionUse::kExisting);
  ASSERT_FALSE(missing.ok());
  EXPECT_FALSE(std::filesystem::exists(dir_ / "missing.db"));
  EXPECT_NE(missing.error().find("does not exist"), std::string::npos) << missing.error();
  // A file that is not a database is corrupt, not a failure to retry.
  std::ofstream(dir_ / "junk.db") << std::string(8192, 'j');
  const auto junk = Store::open((dir_ / "junk.db").string());
  ASSERT_FALSE(junk.ok());
  EXPECT_EQ(junk.kind(), ErrorKind::kCorrupt) << junk.error();
}

TEST_F(StoreTest, ADamagedStoreIsFoundByItsCheck) {
  {
    auto s = Store::open(db(), mission_);
    ASSERT_TRUE(s.ok()) << s.error();
    ingest(s.value(), "a.cadu", archive(1.0, 28));
    EXPECT_TRUE(s.value().check().ok());
    EXPECT_TRUE(s.value().check(/*full=*/true).ok());
  }
  if (testing::testing_postgres()) return;  // PostgreSQL checks its own pages
  EXPECT_TRUE(Store::check_location(db(), false).ok());
  // Pages in the middle of the file overwritten, as a disk or a copy gone wrong would.
  const auto size = std::filesystem::file_size(db());
  {
    std::fstream f(db(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    const std::string junk(16384, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const auto checked = Store::check_location(db(), false);
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.kind(), ErrorKind::kCorrupt) << checked.error();
  EXPECT_NE(checked.error().find("restore it from a backup"), std::string::npos) << checked.error();
}

TEST_F(StoreTest, ABatchIsStoredWholeWithItsCheckpointOrNotAtAll) {
  auto s = Store::open(testing::store_location(dir_, "b.db"));
  ASSERT_TRUE(s.ok()) << s.error();
  const auto bytes = archive(0.2, 3);
  BatchSink sink;
  link::Decoder d(mission_, sink);
  d.push(bytes);
  d.finish();
  const SampleBatch batch = sink.take();
  ASSERT_GT(batch.size(), 100u);
  auto w = s.value().samples().begin_ingest(mission_, "live", "tcp", std::nullopt);
  ASSERT_TRUE(w.ok());
  // A batch that fails part way (here: a sample of a unit the mission does not have,
  // after a thousand good ones) stores nothing and counts nothing, and the good
  // batch written again is stored in full.
  SampleBatch bad = batch;
  bad.dual.push_back(batch.dual.front());
  bad.attitude.emplace_back(7, batch.attitude.front().second);
  const auto before = s.value().table_counts().value();
  const RawCheckpoint cp{"raw/a.raw", 4096, false};
  auto failed = w.value()->write(bad, cp);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.error().find("unit"), std::string::npos) << failed.error();
  EXPECT_EQ(s.value().table_counts().value(), before);
  EXPECT_TRUE(s.value().samples().raw_checkpoints().value().empty());
  auto stored = w.value()->write(batch, cp);
  ASSERT_TRUE(stored.ok()) << stored.error();
  EXPECT_EQ(s.value().table_counts().value()["attitude_sample"],
            static_cast<std::int64_t>(batch.attitude.size()));
  auto cps = s.value().samples().raw_checkpoints();
  ASSERT_TRUE(cps.ok());
  ASSERT_EQ(cps.value().size(), 1u);
  EXPECT_EQ(cps.value()[0].resume_offset, 4096u);
  EXPECT_FALSE(cps.value()[0].closed);
  // A checkpoint never goes back, and closing sticks.
  ASSERT_TRUE(w.value()->write({}, RawCheckpoint{"raw/a.raw", 100, true}).ok());
  cps = s.value().samples().raw_checkpoints();
  EXPECT_EQ(cps.value()[0].resume_offset, 4096u);
  EXPECT_TRUE(cps.value()[0].closed);
  const auto summary = w.value()->finish({});
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary.value().samples.at("attitude/APS").stored +
                summary.value().samples.at("attitude/CCD").stored,
            batch.attitude.size());
}

TEST_F(StoreTest, TwoProcessesOpeningANewStoreAtOnceBothSucceed) {
  std::string path;
  for (int round = 0; round < 5; ++round) {
    path = testing::store_location(dir_, "race" + std::to_string(round) + ".db");
    std::vector<pid_t> children;
    for (int i = 0; i < 4; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        auto opened = Store::open(path);
        if (!opened) std::fprintf(stderr, "%s\n", opened.error().c_str());
        _exit(opened.ok() ? 0 : 1);
      }
      children.push_back(pid);
    }
    for (pid_t pid : children) {
      int status = 0;
      waitpid(pid, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "round " << round;
    }
  }
  auto s = Store::open(path);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.value().schema_version(), 12);
}

// An alert evaluation is one transaction: abandoned, it leaves nothing; while it is
// open another connection cannot start one (it would read what this one overwrites).
TEST_F(StoreTest, AnAlertEvaluationIsStoredWholeOrNotAtAll) {
  auto s = Store::open(db());
  ASSERT_TRUE(s.ok()) << s.error();
  const AlertKey key{"nea", "APS x", false};
  AlertWrite open;
  open.track = {1, 0, 7, std::nullopt};
  open.change = AlertWrite::Change::kOpen;
  open.severity = Severity::kCritical;
  open.value = open.peak = 9;
  open.limit = 5;
  open.message = "APS x nea 9 arcsec above the limit 5";
  open.notify = true;
  {
    auto e = s.value().alerts().begin_evaluation(7, {"http://127.0.0.1:9/a"}, 1000);
    ASSERT_TRUE(e.ok()) << e.error();
    const auto before = e.value()->read(key);
    ASSERT_TRUE(before.ok()) << before.error();
    EXPECT_EQ(before.value().track.breach_streak, 0);
    EXPECT_FALSE(before.value().track.last_orbit);
    EXPECT_FALSE(before.value().open);
    ASSERT_TRUE(e.value()->write(key, before.value(), open).value());
    auto other = Store::open(db());
    ASSERT_TRUE(other.ok());
    EXPECT_FALSE(other.value().alerts().begin_evaluation(7, {}, 1000).ok())
        << "a second evaluation while the first is open";
  }  // abandoned: rolled back
  EXPECT_TRUE(s.value().alerts().list({}).value().empty());
  EXPECT_TRUE(s.value().outbox().counts().value().empty());

  auto e = s.value().alerts().begin_evaluation(7, {"http://127.0.0.1:9/a"}, 1000);
  ASSERT_TRUE(e.ok()) << e.error();
  const auto written = e.value()->write(key, e.value()->read(key).value(), open);
  ASSERT_TRUE(written.ok()) << written.error();
  ASSERT_TRUE(e.value()->commit().ok());
  EXPECT_EQ(event_kind_name(written.value()->event.kind), "open");
  EXPECT_EQ(written.value()->alert.severity, Severity::kCritical);
  EXPECT_EQ(written.value()->alert.first_orbit, 7u);
  EXPECT_EQ(s.value().outbox().counts().value().at(DeliveryState::kPending), 1);
  const auto read_again = s.value().alerts().begin_evaluation(8, {}, 1001).value()->read(key);
  ASSERT_TRUE(read_again.ok());
  EXPECT_EQ(read_again.value().track.breach_streak, 1);
  EXPECT_EQ(read_again.value().track.last_orbit, 7u);
  ASSERT_TRUE(read_again.value().open);
  EXPECT_EQ(read_again.value().open->id, written.value()->alert.id);
}

// A change to an alert that is not open is refused, not written over another.
TEST_F(StoreTest, AnAlertChangeWithNoOpenAlertIsAnError) {
  auto s = Store::open(db());
  ASSERT_TRUE(s.ok()) << s.error();
  auto e = s.value().alerts().begin_evaluation(std::nullopt, {}, 1000);
  ASSERT_TRUE(e.ok());
  AlertWrite clear;
  clear.change = AlertWrite::Change::kClear;
  const AlertKey key{"link_silent", "udp 127.0.0.1:9", false};
  const auto r = e.value()->write(key, e.value()->read(key).value(), clear);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("with no open alert"), std::string::npos) << r.error();
}

}  // namespace
}  // namespace staracc::store
