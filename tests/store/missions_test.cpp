// SPDX-License-Identifier: Apache-2.0
// Several missions in one store (issue 15): each Store object sees one mission's
// units, samples, orbits, jobs, sources and alerts, and nothing of another's, however
// alike their data; a store of one unnamed mission is named by its first writer.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/store/copy.hpp"
#include "staracc/store/store.hpp"
#include "test_missions.hpp"
#include "test_store.hpp"

namespace staracc::store {
namespace {

class Missions : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-missions-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    first_ = mission::default_mission().value();
    // A second satellite of the same build.
    second_ = testing::pujiang1_renamed("PuJiang-2");
    ASSERT_EQ(second_.mission, "PuJiang-2");
    sim::Scenario sc = sim::pujiang1_scenario(2.2, 7);
    const sim::SimulatedData d = sim::simulate(sc);
    sim::write_archive(d, first_, {}, [&](std::span<const std::uint8_t> b) {
      archive_.insert(archive_.end(), b.begin(), b.end());
    });
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The archive into the store's mission, as the file `name`: the samples it stored
  // and the duplicates it met.
  std::pair<std::uint64_t, std::uint64_t> ingest(Store& store, const std::string& name) {
    const mission::MissionDictionary& m = store.mission() == second_.mission ? second_ : first_;
    auto w = store.samples().begin_ingest(m, name, "file", std::nullopt, 1000);
    EXPECT_TRUE(w.ok()) << w.error();
    link::Decoder dec(m, *w.value());
    dec.push(archive_);
    dec.finish();
    auto r = w.value()->finish(dec.counters());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
    std::pair<std::uint64_t, std::uint64_t> n{0, 0};
    for (const auto& [k, c] : r.value().samples) {
      n.first += c.stored;
      n.second += c.duplicates;
    }
    return n;
  }

  std::string db() const { return testing::store_location(dir_, "t.db"); }

  std::filesystem::path dir_;
  mission::MissionDictionary first_, second_;
  std::vector<std::uint8_t> archive_;
};

TEST_F(Missions, TwoMissionsInOneStoreKeepTheirOwnSamplesOrbitsAndJobs) {
  auto a = Store::open(db(), first_);
  ASSERT_TRUE(a.ok()) << a.error();
  auto b = Store::open(db(), second_);
  ASSERT_TRUE(b.ok()) << b.error();
  EXPECT_EQ(a.value().mission(), "PuJiang-1");
  EXPECT_EQ(b.value().mission(), "PuJiang-2");

  const auto into_a = ingest(a.value(), "pj1.cadu");
  EXPECT_GT(into_a.first, 10000U);
  EXPECT_EQ(into_a.second, 0U);
  // The same samples into the other mission are its own, not duplicates of the first's;
  // into the first again, they are.
  EXPECT_EQ(ingest(b.value(), "pj2.cadu"), into_a);
  EXPECT_EQ(ingest(a.value(), "pj1-again.cadu"), std::make_pair(std::uint64_t{0}, into_a.first));
  const auto counts_a = a.value().table_counts().value();
  const auto counts_b = b.value().table_counts().value();
  EXPECT_EQ(counts_a.at("attitude_sample"), counts_b.at("attitude_sample"));
  EXPECT_EQ(counts_a.at("dual_sample"), counts_b.at("dual_sample"));
  EXPECT_EQ(counts_a.at("ingest_source"), 2);
  EXPECT_EQ(counts_b.at("ingest_source"), 1);
  EXPECT_EQ(b.value().samples().sources().value().size(), 1U);

  // The same orbit numbers in both, each mission's own.
  ASSERT_GT(a.value().orbits().refresh({}, 1e10).value(), 0U);
  EXPECT_TRUE(b.value().orbits().all().value().empty());  // not refreshed yet
  ASSERT_GT(b.value().orbits().refresh({}, 1e10).value(), 0U);
  const auto orbits_a = a.value().orbits().all().value();
  const auto orbits_b = b.value().orbits().all().value();
  ASSERT_EQ(orbits_a.size(), orbits_b.size());
  for (std::size_t i = 0; i < orbits_a.size(); ++i) {
    EXPECT_EQ(orbits_a[i].number, orbits_b[i].number);
    EXPECT_EQ(orbits_a[i].data_mark, orbits_b[i].data_mark);
  }

  // Jobs: queued in one, claimed from one, never from the other.
  EXPECT_GT(a.value().jobs().queue_settled(0, 2e10).value(), 0U);
  EXPECT_TRUE(b.value().jobs().all().value().empty());
  EXPECT_FALSE(b.value().jobs().claim().value().has_value());
  const auto claimed = a.value().jobs().claim().value();
  ASSERT_TRUE(claimed.has_value());
  EXPECT_FALSE(b.value().jobs().find(claimed->orbit_id).value().has_value());
  // An orbit id is the store's: one mission cannot queue another's orbit.
  EXPECT_FALSE(b.value().jobs().queue(claimed->orbit_id).value().has_value());
  // A job of the other mission's orbit of the same number is another job.
  const auto number = a.value().orbits().find(claimed->orbit_id).value()->number;
  const auto theirs = b.value().orbits().numbered(number).value();
  ASSERT_EQ(theirs.size(), 1U);
  EXPECT_NE(theirs[0].id, claimed->orbit_id);
  ASSERT_TRUE(b.value().jobs().queue(theirs[0].id).value().has_value());
  EXPECT_EQ(b.value().jobs().find(theirs[0].id).value()->state, JobState::kQueued);
  EXPECT_EQ(a.value().jobs().find(claimed->orbit_id).value()->state, JobState::kRunning);
  ASSERT_TRUE(a.value().jobs().finish(*claimed, 1, "{}", 0.1).ok());
  EXPECT_EQ(b.value().jobs().find(theirs[0].id).value()->state, JobState::kQueued);

  // What the samples read back is each mission's.
  const auto units_b = b.value().samples().units().value();
  ASSERT_EQ(units_b.size(), 2U);
  EXPECT_EQ(units_b, a.value().samples().units().value());
}

TEST_F(Missions, AStoreOfSeveralMissionsIsOpenedByName) {
  ASSERT_TRUE(Store::open(db(), first_).ok());
  ASSERT_TRUE(Store::open(db(), second_).ok());
  auto any = Store::open(db());
  ASSERT_FALSE(any.ok());
  EXPECT_NE(any.error().find("2 missions (PuJiang-1, PuJiang-2): name one"), std::string::npos)
      << any.error();
  auto unknown = Store::open(db(), "PuJiang-3", MissionUse::kExisting);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("no mission PuJiang-3 in the store (it holds PuJiang-1, "
                                 "PuJiang-2)"),
            std::string::npos)
      << unknown.error();
  auto second = Store::open(db(), "PuJiang-2", MissionUse::kExisting);
  ASSERT_TRUE(second.ok()) << second.error();
  // The reader of PuJiang-3 above made none.
  EXPECT_EQ(second.value().missions().value(),
            (std::vector<std::string>{"PuJiang-1", "PuJiang-2"}));
  // Each mission's dictionary is there for readers without its file.
  EXPECT_EQ(second.value().mission_dictionary("PuJiang-1").value(), first_.json);
  EXPECT_FALSE(first_.json.empty());
}

TEST_F(Missions, AStoreOfOneUnnamedMissionIsNamedByItsFirstWriter) {
  std::pair<std::uint64_t, std::uint64_t> stored;
  {
    auto s = Store::open(db());  // as a store of before version 10 was
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s.value().mission(), "");
    stored = ingest(s.value(), "a.cadu");
  }
  {
    // A reader of a name reads the unnamed one, and leaves it unnamed.
    auto r = Store::open(db(), "PuJiang-1", MissionUse::kExisting);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r.value().table_counts().value().at("ingest_source"), 1);
    EXPECT_EQ(r.value().missions().value(), std::vector<std::string>{""});
  }
  auto s = Store::open(db(), first_);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s.value().mission(), "PuJiang-1");
  EXPECT_EQ(s.value().missions().value(), std::vector<std::string>{"PuJiang-1"});
  EXPECT_EQ(ingest(s.value(), "a-again.cadu"), std::make_pair(std::uint64_t{0}, stored.first));
  // Named, it is the store's only mission, which a reader without a name opens.
  auto any = Store::open(db());
  ASSERT_TRUE(any.ok()) << any.error();
  EXPECT_EQ(any.value().mission(), "PuJiang-1");
}

TEST_F(Missions, AlertsOfOneMissionAreNotAnothers) {
  auto a = Store::open(db(), first_);
  auto b = Store::open(db(), second_);
  ASSERT_TRUE(a.ok() && b.ok());
  const AlertKey key{"nea", "APS x", false};
  AlertWrite open;
  open.track.breach_streak = 1;
  open.change = AlertWrite::Change::kOpen;
  open.severity = Severity::kWarning;
  open.value = 12;
  open.limit = 10;
  open.peak = 12;
  open.message = "NEA 12 > 10";
  open.notify = true;
  std::int64_t id = 0;
  {
    auto e = a.value().alerts().begin_evaluation(3, {"http://127.0.0.1:9/hook"}, 1e9);
    ASSERT_TRUE(e.ok()) << e.error();
    const auto before = e.value()->read(key).value();
    auto t = e.value()->write(key, before, open);
    ASSERT_TRUE(t.ok()) << t.error();
    id = t.value()->alert.id;
    ASSERT_TRUE(e.value()->commit().ok());
  }
  // The other mission has no such alert, track, or delivery, and opens its own.
  EXPECT_FALSE(b.value().alerts().find(id).value().has_value());
  EXPECT_TRUE(b.value().alerts().list({}).value().empty());
  EXPECT_TRUE(b.value().alerts().open_counts().value().empty());
  EXPECT_TRUE(b.value().outbox().due(2e9, "").value().empty());
  EXPECT_EQ(a.value().outbox().due(2e9, "").value().size(), 1U);
  {
    auto e = b.value().alerts().begin_evaluation(3, {}, 1e9);
    ASSERT_TRUE(e.ok()) << e.error();
    const auto before = e.value()->read(key).value();
    EXPECT_FALSE(before.open.has_value());
    EXPECT_EQ(before.track.breach_streak, 0);
    ASSERT_TRUE(e.value()->write(key, before, open).ok());
    ASSERT_TRUE(e.value()->commit().ok());
  }
  EXPECT_EQ(a.value().alerts().list({}).value().size(), 1U);
  EXPECT_EQ(b.value().alerts().list({}).value().size(), 1U);
  EXPECT_NE(b.value().alerts().list({}).value().front().id, id);
}

// staracc migrate copies every mission, each whole and still its own, with its dictionary;
// a mission made after the copy gets an id of its own.
TEST_F(Missions, ACopyIntoPostgresKeepsEveryMissionApart) {
  if (!testing::testing_postgres()) GTEST_SKIP() << "the copy goes into PostgreSQL";
  const std::string source = (dir_ / "sqlite.db").string();
  std::map<std::string, std::map<std::string, std::int64_t>> counts;
  {
    auto a = Store::open(source, first_);
    auto b = Store::open(source, second_);
    ASSERT_TRUE(a.ok() && b.ok());
    ingest(a.value(), "pj1.cadu");
    ingest(b.value(), "pj2.cadu");
    ingest(b.value(), "pj2-again.cadu");
    ASSERT_TRUE(b.value().orbits().refresh({}, 1e10).ok());
    counts["PuJiang-1"] = a.value().table_counts().value();
    counts["PuJiang-2"] = b.value().table_counts().value();
  }
  const auto copied = copy_store(source, db(), nullptr);
  ASSERT_TRUE(copied.ok()) << copied.error();
  for (const TableCopy& t : copied.value()) EXPECT_EQ(t.source_rows, t.target_rows) << t.table;
  for (const auto& [name, expected] : counts) {
    auto s = Store::open(db(), name, MissionUse::kExisting);
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s.value().table_counts().value(), expected) << name;
    EXPECT_EQ(s.value().orbits().all().value().empty(), name == "PuJiang-1") << name;
    EXPECT_EQ(s.value().mission_dictionary(name).value(),
              name == "PuJiang-1" ? first_.json : second_.json);
  }
  auto made = Store::open(db(), "PuJiang-3");
  ASSERT_TRUE(made.ok()) << made.error();
  EXPECT_EQ(made.value().table_counts().value().at("dual_sample"), 0);
}

// Two processes making the same new mission at once make it once.
TEST_F(Missions, TwoProcessesNamingANewMissionAtOnceMakeItOnce) {
  ASSERT_TRUE(Store::open(db(), first_).ok());
  std::vector<pid_t> children;
  for (int i = 0; i < 4; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      auto opened = Store::open(db(), second_);
      if (!opened) std::fprintf(stderr, "%s\n", opened.error().c_str());
      _exit(opened.ok() && opened.value().mission() == "PuJiang-2" ? 0 : 1);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  EXPECT_EQ(Store::open(db(), first_).value().missions().value(),
            (std::vector<std::string>{"PuJiang-1", "PuJiang-2"}));
}

}  // namespace
}  // namespace staracc::store
