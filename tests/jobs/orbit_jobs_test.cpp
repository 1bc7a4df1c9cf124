// SPDX-License-Identifier: Apache-2.0
#include "staracc/jobs/orbit_jobs.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "staracc/core/time.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/link/encoder.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/sim/scenario.hpp"
#include "test_store.hpp"

namespace staracc::jobs {
namespace {

class OrbitJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-jobs-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    mission_ = mission::default_mission().value();
    auto s = store::Store::open(testing::store_location(dir_, "t.db"));
    ASSERT_TRUE(s.ok()) << s.error();
    store_.emplace(std::move(s).value());
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  // Decodes `bytes` by mission `m` into the store as the file `name`.
  void store_bytes(const mission::MissionDictionary& m, const std::string& name,
                   std::span<const std::uint8_t> bytes) {
    auto w = store_->samples().begin_ingest(m, name, "file", std::nullopt);
    ASSERT_TRUE(w.ok()) << w.error();
    link::Decoder dec(m, *w.value());
    dec.push(bytes);
    dec.finish();
    ASSERT_TRUE(w.value()->finish(dec.counters()).ok());
  }

  // Ingests the scenario as a PuJiang-1 archive.
  void ingest_scenario(const sim::Scenario& sc, std::uint64_t seed, const std::string& name,
                       bool faults) {
    const sim::SimulatedData d = sim::simulate(sc);
    std::vector<std::uint8_t> bytes;
    sim::write_archive(d, mission_, {faults, seed}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
    store_bytes(mission_, name, bytes);
  }

  // Ingests a simulated span: `orbits` long, starting `node_offset_s` after a node.
  void ingest(double orbits, double node_offset_s = 0, std::uint64_t seed = 1,
              const std::string& name = "a.cadu", bool faults = false) {
    sim::Scenario sc = sim::pujiang1_scenario(orbits, seed);
    sc.node_offset_s = node_offset_s;
    ingest_scenario(sc, seed, name, faults);
  }

  // Two batches 16 h apart: 2.2 orbits from 2026-01-01T00:00Z, and 1.2 from 16:00.
  void ingest_with_gap() {
    ingest(2.2);
    sim::Scenario later = sim::pujiang1_scenario(1.2, 2);
    later.start_time += 16 * 3600.0;
    ingest_scenario(later, 2, "later.cadu", false);
  }

  std::size_t run_all(OrbitJobs& jobs) {
    std::size_t n = 0;
    while (true) {
      auto o = jobs.run_next();
      EXPECT_TRUE(o.ok()) << o.error();
      if (!o || !o.value()) break;
      EXPECT_TRUE(o.value()->result.ok()) << o.value()->result.error();
      ++n;
    }
    return n;
  }

  std::filesystem::path dir_;
  mission::MissionDictionary mission_;
  std::optional<store::Store> store_;
};

TEST_F(OrbitJobsTest, OrbitsStartAtTheirFirstDualSampleAndEndWhereTheNextStarts) {
  ingest(3.2);
  ASSERT_TRUE(store_->orbits().refresh(store::OrbitRules{}, 1000).ok());
  const auto orbits = store_->orbits().all().value();
  ASSERT_EQ(orbits.size(), 4u);
  EXPECT_EQ(orbits[0].number, 1u);
  EXPECT_DOUBLE_EQ(orbits[0].start, 1767225600.0);
  EXPECT_FALSE(orbits[0].partial);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(orbits[i].complete);
    ASSERT_TRUE(orbits[i].end.has_value());
    EXPECT_DOUBLE_EQ(*orbits[i].end, orbits[i + 1].start);
    EXPECT_NEAR(*orbits[i].end - orbits[i].start, 5700.0, 16.0);
    EXPECT_GT(orbits[i].data_mark, 0);
  }
  EXPECT_FALSE(orbits[3].complete);  // no samples of orbit 5 yet
  EXPECT_FALSE(orbits[3].end.has_value());
}

// METHODS §5: a reception gap is not an orbit. Two batches 16 h apart: the last orbit
// of the first ends 1.25 periods after its start, not where the next batch begins,
// and the samples in between belong to no orbit.
TEST_F(OrbitJobsTest, AnOrbitEndsAtMostAQuarterPeriodPastItsNominalEnd) {
  ingest_with_gap();
  OrbitJobs jobs(*store_, mission_, {600, 5});
  ASSERT_TRUE(jobs.schedule(1e10).ok());
  const auto orbits = store_->orbits().all().value();
  ASSERT_GE(orbits.size(), 4u);
  const store::OrbitRecord& third = orbits[2];
  EXPECT_EQ(third.number, 3u);
  ASSERT_TRUE(third.complete);
  EXPECT_DOUBLE_EQ(*third.end, third.start + 1.25 * 5700);
  // The next orbit received starts 16 h after the first batch.
  EXPECT_GT(orbits[3].start, 1767225600.0 + 16 * 3600.0 - 1);
  for (const store::OrbitRecord& o : orbits) {
    if (o.end) {
      EXPECT_LE(*o.end - o.start, 1.25 * 5700) << "orbit " << o.number;
    }
  }
  // Its job reads [start, end): 0.2 orbits of data, and no 16-hour gap.
  // Orbits 1, 2, 3, 12 and 13, the last closed by the clock (its nominal end has passed).
  EXPECT_EQ(jobs.schedule(1e10 + 601).value(), 5u);
  EXPECT_EQ(run_all(jobs), 5u);
  const auto job = store_->jobs().find(3).value();
  ASSERT_TRUE(job.has_value());
  const nlohmann::json got = nlohmann::json::parse(job->result_json);
  EXPECT_LT(got["units"]["APS"]["health"]["longest_gap_s"].get<double>(), 1.25 * 5700)
      << got["units"]["APS"]["health"].dump();
  // #29: its figures are of a fifth of it, and its coverage says so, and why.
  const nlohmann::json& c = got["coverage"];
  EXPECT_FALSE(c["complete"].get<bool>()) << c.dump();
  EXPECT_EQ(c["end"], "1.25 nominal periods after its start");
  const double period = 1.25 * 5700;
  EXPECT_EQ(c["units"]["APS"]["expected"], static_cast<int>(std::floor(period / 2 + 0.5)));
  EXPECT_NEAR(c["units"]["APS"]["share"].get<double>(), 0.2 / 1.25, 0.01);
  EXPECT_NEAR(c["units"]["APS"]["longest_gap_s"].get<double>(), 1.05 * 5700, 20);
  EXPECT_NEAR(c["dual"]["share"].get<double>(), 0.2 / 1.25, 0.01);
  ASSERT_EQ(c["shortfalls"].size(), 6u) << c.dump();  // share and gap: APS, CCD, dual
  EXPECT_EQ(c["shortfalls"][0].get<std::string>().rfind("APS: ", 0), 0u);
  // The first orbit was received whole.
  const nlohmann::json first = nlohmann::json::parse(store_->jobs().find(1).value()->result_json);
  EXPECT_TRUE(first["coverage"]["complete"].get<bool>()) << first["coverage"].dump();
  EXPECT_EQ(first["coverage"]["end"], "the next orbit's start");
  EXPECT_EQ(first["coverage"]["units"]["CCD"]["received"],
            first["coverage"]["units"]["CCD"]["expected"]);
}

// A store whose orbits were found before the 1.25-period rule (schema version 5)
// finds them again: migration 006 set the orbit refresh back to the commit log's
// start, as this test does by hand in today's schema (where the refresh's place is
// the mission's orbits_seq), and the long orbit ends where it should.
TEST_F(OrbitJobsTest, AStoreOfTheOldRuleHasItsLongOrbitsCutWhenFoundAgain) {
  if (testing::testing_postgres()) GTEST_SKIP() << "an upgrade of SQLite stores only";
  ingest_with_gap();
  store::OrbitRules old_rule;
  old_rule.longest_orbit_s = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(store_->orbits().refresh(old_rule, 1000).ok());
  ASSERT_GT(*store_->orbits().find(3).value()->end - 1767225600.0, 16 * 3600.0 - 1);
  store_.reset();
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "t.db").c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE mission SET orbits_seq = 0", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);

  auto reopened = store::Store::open(testing::store_location(dir_, "t.db"));
  ASSERT_TRUE(reopened.ok()) << reopened.error();
  store_.emplace(std::move(reopened).value());
  OrbitJobs jobs(*store_, mission_, {600, 5});
  ASSERT_TRUE(jobs.schedule(2000).ok());
  const auto third = store_->orbits().find(3).value();
  ASSERT_TRUE(third.has_value());
  EXPECT_DOUBLE_EQ(*third->end, third->start + 1.25 * 5700);
  EXPECT_DOUBLE_EQ(third->changed_at, 2000);  // so its job runs again once settled
}

// METHODS §5 without dual-unit samples: NOAA-20's one-unit attitude packet, its orbits
// from a configured period and node time, and the per-orbit jobs on them.
TEST_F(OrbitJobsTest, AMissionWithoutDualSamplesHasOrbitsByItsClockAndJobsOnThem) {
  auto loaded = mission::load_mission(std::string(STARACC_SCHEMA_DIR) + "/noaa20-attitude.json");
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  mission::MissionDictionary m = loaded.value();
  const double node = 1648209600.0;                  // 2022-03-25T12:00:00Z
  const double period = m.constants.orbit_period_s;  // 6090 s
  m.constants.node_unix = node;
  // 1 Hz from 100 s after the node (5.9 deg: orbit 1 is partial) for 2.5 periods.
  link::PacketEncoder enc(m);
  std::vector<std::uint8_t> l0;
  for (double t = node + 100; t < node + 2.5 * period; t += 1.0) {
    const double a = 1e-3 * (t - node);
    telemetry::AttitudeSample s;
    s.time = t;
    s.q = {std::cos(a / 2), 1e-6 * std::sin(t), 1e-6 * std::cos(3 * t), std::sin(a / 2)};
    s.valid = true;
    const auto p = enc.attitude(0, s);
    l0.insert(l0.end(), p.begin(), p.end());
  }
  ASSERT_NO_FATAL_FAILURE(store_bytes(m, "noaa20.l0", l0));

  OrbitJobs jobs(*store_, m, {600, 5});
  const double now = 1e9;
  EXPECT_EQ(jobs.schedule(now).value(), 0u);  // found, not settled
  const auto orbits = store_->orbits().all().value();
  ASSERT_EQ(orbits.size(), 3u);
  EXPECT_DOUBLE_EQ(orbits[0].start, node);
  EXPECT_TRUE(orbits[0].partial);
  EXPECT_NEAR(orbits[0].first_arg_lat_deg, 360.0 * 100 / period, 1e-6);
  EXPECT_DOUBLE_EQ(*orbits[0].end, node + period);
  EXPECT_TRUE(orbits[1].complete);
  EXPECT_FALSE(orbits[1].partial);
  EXPECT_FALSE(orbits[2].complete);  // no sample after its end yet
  EXPECT_EQ(jobs.schedule(now + 601).value(), 2u);
  EXPECT_EQ(run_all(jobs), 2u);
  const auto job = store_->jobs().find(2).value();
  ASSERT_TRUE(job.has_value());
  const nlohmann::json got = nlohmann::json::parse(job->result_json);
  const nlohmann::json& unit = got["units"]["ATTITUDE"];
  EXPECT_EQ(unit["used"], 6090) << unit.dump();
  EXPECT_TRUE(unit["nea"]["x"].is_number());
  EXPECT_EQ(unit["total"]["window"], 160);          // 160 s at 1 s
  EXPECT_EQ(unit["nea_detrended"]["window"], 160);  // METHODS §2 step 8: W as in §3
  EXPECT_TRUE(unit["nea_detrended"]["y"].is_number());
  EXPECT_EQ(got["angle"]["reason"], "no pair: the mission has no units of roles A and B");
}

// METHODS §4's first paragraph: PuJiang-1's two units with no dual-unit packet. The
// orbits come from the clock (§5) and the angle from unit A's 2 s series, aligned only.
TEST_F(OrbitJobsTest, ATwoUnitMissionWithoutDualPacketsFormsThePairFromUnitAsSeries) {
  mission::MissionDictionary m = mission_;
  std::erase_if(m.packets, [](const mission::PacketLayout& p) {
    return p.kind == mission::PacketKind::kDual;
  });
  m.input = mission::Input::kPackets;
  sim::Scenario sc = sim::pujiang1_scenario(2.2, 3);
  m.constants.node_unix = sc.node_epoch;
  const sim::SimulatedData d = sim::simulate(sc);
  link::PacketEncoder enc(m);
  std::vector<std::uint8_t> l0;
  for (std::size_t u = 0; u < d.units.size(); ++u) {
    for (const telemetry::AttitudeSample& s : d.units[u].attitude) {
      const auto p = enc.attitude(u, s);
      l0.insert(l0.end(), p.begin(), p.end());
    }
    for (const telemetry::AuxSample& s : d.units[u].aux) {
      const auto p = enc.aux(u, s);
      l0.insert(l0.end(), p.begin(), p.end());
    }
  }
  ASSERT_NO_FATAL_FAILURE(store_bytes(m, "pair.l0", l0));

  OrbitJobs jobs(*store_, m, {600, 5});
  ASSERT_TRUE(jobs.schedule(1e10).ok());  // found, not settled
  EXPECT_EQ(jobs.schedule(1e10 + 601).value(), 3u);
  EXPECT_EQ(run_all(jobs), 3u);  // orbits 1, 2 and 3: the clock is far past their ends
  const auto job = store_->jobs().find(1).value();
  ASSERT_TRUE(job.has_value());
  const nlohmann::json got = nlohmann::json::parse(job->result_json);
  const nlohmann::json& angle = got["angle"];
  EXPECT_EQ(angle["samples_from"], "unit A's 2 s series") << angle.dump();
  EXPECT_EQ(angle["input"], got["units"]["APS"]["used"]);
  EXPECT_TRUE(angle["mean_deg"].is_null());
  EXPECT_TRUE(angle["e_rms"].is_null());
  EXPECT_TRUE(angle["paper"]["per_unit"].is_null());
  EXPECT_TRUE(angle["raw_reason"].get<std::string>().find("only the aligned figures apply") !=
              std::string::npos);
  EXPECT_EQ(angle["aligned"]["method"], "spline");
  EXPECT_NEAR(angle["aligned"]["mean_deg"].get<double>(), d.truth.inter_boresight_deg, 2.0 / 3600);
  const double truth = d.truth.angle_error_3sigma_arcsec;
  EXPECT_NEAR(angle["aligned"]["angle_3sigma"].get<double>(), truth, 0.15 * truth);
  EXPECT_EQ(angle["orbit_amplitude_of"], "aligned");
  EXPECT_NEAR(angle["orbit_amplitude_arcsec"].get<double>(), 4.0, 1.0);
  EXPECT_TRUE(angle["orbit_amplitude_raw_arcsec"].is_null());
  EXPECT_TRUE(angle["temperature_correlation"]["CCD"]["r"].is_number());
}

TEST_F(OrbitJobsTest, AnOrbitWhoseStartWasNotReceivedIsPartial) {
  ingest(1.5, 1000);  // starts 1000 s (63°) after the node
  ASSERT_TRUE(store_->orbits().refresh(store::OrbitRules{}, 1000).ok());
  const auto orbits = store_->orbits().all().value();
  ASSERT_EQ(orbits.size(), 2u);
  EXPECT_TRUE(orbits[0].partial);
  EXPECT_NEAR(orbits[0].first_arg_lat_deg, 360.0 * 1000 / 5700, 1e-3);
  EXPECT_FALSE(orbits[1].partial);
}

TEST_F(OrbitJobsTest, CompleteOrbitsRunOnceSettledAndRecoverTheSimulatedTruth) {
  ingest(2.1);
  OrbitJobs jobs(*store_, mission_, {600, 5});
  const double now = 1e9;  // the data was stored "now"
  ASSERT_TRUE(store_->orbits().refresh(store::OrbitRules{}, now).ok());
  EXPECT_EQ(jobs.schedule(now + 10).value(), 0u);   // not settled yet
  EXPECT_EQ(jobs.schedule(now + 601).value(), 2u);  // orbits 1 and 2; 3 is not complete
  EXPECT_EQ(run_all(jobs), 2u);
  EXPECT_EQ(jobs.schedule(now + 700).value(), 0u);  // nothing new
  const auto job = store_->jobs().find(1).value();
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->state, store::JobState::kDone);
  EXPECT_EQ(job->runs, 1);

  // The stored result is the orbit's analysis: the figures recover what the simulator
  // drew (its truth), with the options of the mission dictionary.
  const sim::Truth truth = sim::simulate(sim::pujiang1_scenario(2.1, 1)).truth;
  const auto orbit = store_->orbits().find(1).value().value();
  const nlohmann::json got = nlohmann::json::parse(job->result_json);
  EXPECT_EQ(got["orbit"]["number"], 1);
  EXPECT_EQ(got["orbit"]["partial"], false);
  EXPECT_EQ(got["interval"]["from"], format_iso8601(orbit.start));
  EXPECT_EQ(got["interval"]["to"], format_iso8601(*orbit.end));
  EXPECT_EQ(got["parameters"]["angle"]["nominal_deg"], 25.91);
  EXPECT_EQ(got["parameters"]["nea"]["grid_period_s"], 2.0);
  for (const sim::UnitTruth& unit : truth.units) {
    const nlohmann::json& nea_white = got["units"][unit.name]["nea_white"];
    // One orbit holds about 2850 samples a unit: the 3σ of white noise is within 10 %.
    EXPECT_NEAR(nea_white["x"].get<double>(), unit.noise_3sigma_arcsec.x,
                0.1 * unit.noise_3sigma_arcsec.x);
    EXPECT_NEAR(nea_white["z"].get<double>(), unit.noise_3sigma_arcsec.z,
                0.1 * unit.noise_3sigma_arcsec.z);
  }
  const nlohmann::json& aligned = got["angle"]["aligned"];
  EXPECT_NEAR(aligned["angle_3sigma"].get<double>(), truth.angle_error_3sigma_arcsec,
              0.15 * truth.angle_error_3sigma_arcsec);
  EXPECT_NEAR(aligned["mean_deg"].get<double>(), truth.inter_boresight_deg, 1.0 / 3600);
}

// #29: an older archive arriving late carries the numbers the store already has (the
// counter restarted since). Its orbits are orbits of their own, with their own jobs and
// figures; the later orbits keep their ids, bounds and results, and nothing runs again.
TEST_F(OrbitJobsTest, AnOlderArchiveOfTheSameNumbersFillsItsOwnOrbitsAndMovesNoOther) {
  ingest(3.2);
  OrbitJobs jobs(*store_, mission_, {0, 5});
  ASSERT_TRUE(jobs.schedule(1e10).ok());
  EXPECT_EQ(run_all(jobs), 4u);  // the fourth closed by the clock
  const auto january = store_->orbits().all().value();
  ASSERT_EQ(january.size(), 4u);
  const auto january_jobs = store_->jobs().all().value();

  // A month earlier, the CCD twice as noisy, numbered 1 to 3 again.
  sim::Scenario december = sim::pujiang1_scenario(2.2, 7);
  december.start_time -= 31 * 86400.0;
  december.node_epoch = december.start_time;
  sim::TrackerSpec& ccd = december.trackers[1];
  ccd.noise_arcsec = {2 * ccd.noise_arcsec.x, 2 * ccd.noise_arcsec.y, 2 * ccd.noise_arcsec.z};
  ingest_scenario(december, 7, "december.cadu", false);
  ASSERT_TRUE(jobs.schedule(1e10).ok());
  // December's three (its last, a fifth of an orbit, ends by the longest-orbit rule),
  // nothing of January's.
  EXPECT_EQ(run_all(jobs), 3u);

  const auto all = store_->orbits().all().value();
  ASSERT_EQ(all.size(), 7u);
  // In time order: December's 1, 2, 3, then January's as they were.
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(all[i].number, i + 1);
    EXPECT_LT(all[i].start, january.front().start - 30 * 86400.0);
  }
  for (std::size_t i = 0; i < january.size(); ++i) {
    const store::OrbitRecord& now = all[3 + i];
    EXPECT_EQ(now.id, january[i].id);
    EXPECT_EQ(now.number, january[i].number);
    EXPECT_EQ(now.start, january[i].start);
    EXPECT_EQ(now.end, january[i].end);
    EXPECT_EQ(now.data_mark, january[i].data_mark);
  }
  for (const store::JobRecord& before : january_jobs) {
    const auto after = store_->jobs().find(before.orbit_id).value();
    ASSERT_TRUE(after.has_value());
    EXPECT_EQ(after->runs, before.runs);
    EXPECT_EQ(after->result_json, before.result_json);
  }
  // December's figures are December's: its CCD's NEA twice January's.
  const auto ccd_nea_z = [&](store::OrbitId id) {
    return nlohmann::json::parse(
               store_->jobs().find(id).value()->result_json)["units"]["CCD"]["nea"]["z"]
        .get<double>();
  };
  EXPECT_GT(ccd_nea_z(all[1].id), 1.6 * ccd_nea_z(all[4].id));
  // Number 1 names two orbits; each of December's is recorded where the counter repeated.
  const auto ones = store_->orbits().numbered(1).value();
  ASSERT_EQ(ones.size(), 2u);
  EXPECT_EQ(ones[0].id, all[0].id);
  EXPECT_EQ(ones[1].id, january.front().id);
  const auto events = store_->orbits().counter_events().value();
  ASSERT_EQ(events.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(events[i].orbit_id, all[i].id);
    EXPECT_EQ(events[i].kind, store::CounterEventKind::kRepeat);
    EXPECT_EQ(events[i].number, i + 1);
  }
}

// A counter that restarts in a live pass (an on-board reset) or jumps by thousands: the
// orbits after it are new orbits, each recorded where the counter did not count on.
TEST_F(OrbitJobsTest, ACounterThatGoesBackOrJumpsStartsNewOrbitsAndIsRecorded) {
  ingest(2.2);
  const auto first = sim::simulate(sim::pujiang1_scenario(2.2, 1));
  const double after_first = first.dual.back().time + 16;
  sim::Scenario reset = sim::pujiang1_scenario(1.1, 3);
  reset.start_time = reset.node_epoch = after_first;  // orbit 1 again, at once
  ingest_scenario(reset, 3, "reset.cadu", false);
  sim::Scenario jump = sim::pujiang1_scenario(1.1, 4);
  jump.start_time = jump.node_epoch = after_first + 1.1 * 5700 + 16;
  jump.first_orbit = 5000;
  ingest_scenario(jump, 4, "jump.cadu", false);
  ASSERT_TRUE(store_->orbits().refresh(orbit_rules(mission_, 5), 1000).ok());

  const auto all = store_->orbits().all().value();
  std::vector<std::uint32_t> numbers;
  for (const auto& o : all) numbers.push_back(o.number);
  EXPECT_EQ(numbers, (std::vector<std::uint32_t>{1, 2, 3, 1, 2, 5000, 5001}));
  // The orbit before the reset ends where the next one starts, as any orbit does.
  EXPECT_EQ(all[2].end, all[3].start);
  const auto events = store_->orbits().counter_events().value();
  ASSERT_EQ(events.size(), 3u) << "orbit 1 and 2 again, then 5000";
  EXPECT_EQ(events[0].kind, store::CounterEventKind::kBack);
  EXPECT_EQ(events[0].orbit_id, all[3].id);
  EXPECT_EQ(events[0].previous_number, 3u);
  EXPECT_EQ(events[1].kind, store::CounterEventKind::kRepeat);  // 2 after 1, but seen before
  EXPECT_EQ(events[1].orbit_id, all[4].id);
  EXPECT_EQ(events[2].kind, store::CounterEventKind::kJump);
  EXPECT_EQ(events[2].orbit_id, all[5].id);
  EXPECT_EQ(events[2].previous_number, 2u);
  // Found again, nothing changes and nothing is recorded twice.
  ASSERT_TRUE(store_->orbits().refresh(orbit_rules(mission_, 5), 2000).ok());
  EXPECT_EQ(store_->orbits().counter_events().value().size(), 3u);
  EXPECT_EQ(store_->orbits().all().value().size(), all.size());
}

// #29 item 3: the newest orbit closes once its nominal end has passed by the clock and
// its data has settled, without waiting for the next pass. The next pass reopens it:
// its end moves to the next orbit's start and its job runs again.
TEST_F(OrbitJobsTest, TheNewestOrbitClosesByTheClockWithoutWaitingForTheNextPass) {
  ingest(1.97);
  OrbitJobs jobs(*store_, mission_, {600, 5});
  ASSERT_TRUE(jobs.schedule(1e9).ok());  // stored long "before" the data's time
  const auto orbits = store_->orbits().all().value();
  ASSERT_EQ(orbits.size(), 2u);
  const store::OrbitId newest = orbits[1].id;
  const double nominal_end = orbits[1].start + 5700;
  // Its nominal end still ahead of the clock: the pass may still be coming down.
  EXPECT_EQ(jobs.schedule(nominal_end - 1).value(), 1u);  // orbit 1, settled
  EXPECT_FALSE(store_->orbits().find(newest).value()->complete);
  // Past it, with no new data: closed, one nominal period long, and due once settled.
  EXPECT_EQ(jobs.schedule(nominal_end).value(), 0u);
  const store::OrbitRecord closed = store_->orbits().find(newest).value().value();
  EXPECT_TRUE(closed.complete);
  ASSERT_TRUE(closed.end.has_value());
  EXPECT_DOUBLE_EQ(*closed.end, nominal_end);
  EXPECT_EQ(jobs.schedule(nominal_end + 599).value(), 0u);
  EXPECT_EQ(jobs.schedule(nominal_end + 600).value(), 1u);
  EXPECT_EQ(run_all(jobs), 2u);
  const nlohmann::json got =
      nlohmann::json::parse(store_->jobs().find(newest).value()->result_json);
  EXPECT_EQ(got["orbit"]["end"], format_iso8601(nominal_end));
  EXPECT_EQ(got["coverage"]["end"],
            "one nominal period after its start: the next orbit has not arrived");
  EXPECT_TRUE(got["coverage"]["complete"].get<bool>()) << got["coverage"].dump();  // 97 %

  // The next pass, from where the first stopped: orbit 2's last samples and orbit 3.
  sim::Scenario next = sim::pujiang1_scenario(1.0, 2);  // to 2.97 orbits
  next.start_time += 1.97 * 5700;
  ingest_scenario(next, 2, "next.cadu", false);
  EXPECT_EQ(jobs.schedule(nominal_end + 700).value(), 0u);  // changed, not yet settled
  const store::OrbitRecord reopened = store_->orbits().find(newest).value().value();
  const auto third = store_->orbits().numbered(3).value();
  ASSERT_EQ(third.size(), 1u);
  EXPECT_DOUBLE_EQ(*reopened.end, third.front().start);
  EXPECT_GT(reopened.data_mark, closed.data_mark);
  EXPECT_FALSE(third.front().complete);  // its own nominal end is ahead of this clock
  EXPECT_EQ(jobs.schedule(nominal_end + 1300).value(), 1u);
  EXPECT_EQ(run_all(jobs), 1u);
  const store::JobRecord again = store_->jobs().find(newest).value().value();
  EXPECT_EQ(again.runs, 2);
  EXPECT_EQ(nlohmann::json::parse(again.result_json)["coverage"]["end"], "the next orbit's start");
}

TEST_F(OrbitJobsTest, LateDataRunsTheOrbitsJobAgain) {
  // A station's archive with lost frames first; the orbits' jobs run on what it had.
  ingest(2.1, 0, 1, "station1.cadu", /*faults=*/true);
  OrbitJobs jobs(*store_, mission_, {0, 5});
  ASSERT_EQ(jobs.schedule(1e9).value(), 2u);
  EXPECT_EQ(run_all(jobs), 2u);
  const std::int64_t mark_before = store_->orbits().find(1).value()->data_mark;
  // Another station's clean archive of the same orbits arrives later: the gaps fill,
  // and both jobs are due again.
  ingest(2.1, 0, 1, "station2.cadu");
  EXPECT_EQ(jobs.schedule(1e9 + 1).value(), 2u);
  EXPECT_GT(store_->orbits().find(1).value()->data_mark, mark_before);
  EXPECT_EQ(run_all(jobs), 2u);
  EXPECT_EQ(store_->jobs().find(1).value()->runs, 2);
  EXPECT_EQ(store_->jobs().find(1).value()->data_mark, store_->orbits().find(1).value()->data_mark);
  // The same archive again adds nothing: nothing runs.
  ingest(2.1, 0, 1, "station2.cadu");
  EXPECT_EQ(jobs.schedule(1e9 + 2).value(), 0u);
}

TEST_F(OrbitJobsTest, AJobRunningWhenTheProcessDiedRunsAgainAfterRestart) {
  ingest(1.1);
  {
    OrbitJobs jobs(*store_, mission_, {0, 5});
    ASSERT_EQ(jobs.schedule(1e9).value(), 1u);
    // Claimed for 0.2 s, then the process "dies".
    ASSERT_TRUE(store_->jobs().claim(0.2).value().has_value());
    EXPECT_EQ(store_->jobs().find(1).value()->state, store::JobState::kRunning);
  }
  store_.reset();
  store_.emplace(store::Store::open(testing::store_location(dir_, "t.db")).value());
  OrbitJobs jobs(*store_, mission_, {0, 5});
  EXPECT_EQ(jobs.recover().value(), 0u) << "its lease still holds: its worker may be alive";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(jobs.recover().value(), 1u);
  EXPECT_EQ(run_all(jobs), 1u);
  EXPECT_EQ(store_->jobs().find(1).value()->state, store::JobState::kDone);
  EXPECT_EQ(store_->jobs().find(1).value()->runs, 2);
}

// A worker that stops renewing loses its job to another once the lease runs out, and
// cannot then store its outcome over the other's: the run number fences it.
TEST_F(OrbitJobsTest, AJobWhoseLeaseRanOutIsClaimedAgainAndItsFirstRunCannotFinish) {
  ingest(1.1);
  OrbitJobs jobs(*store_, mission_, {0, 5});
  ASSERT_EQ(jobs.schedule(1e9).value(), 1u);
  auto other = store::Store::open(testing::store_location(dir_, "t.db"));
  ASSERT_TRUE(other.ok()) << other.error();
  const auto first = store_->jobs().claim(0.2).value();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->leased_by, store::this_worker());
  EXPECT_FALSE(other.value().jobs().claim(30).value()) << "leased: no second claim";
  // Renewed, it holds past its first lease.
  EXPECT_EQ(store_->jobs().renew_leases(0.5).value(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(other.value().jobs().claim(30).value()) << "renewed: still held";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto second = other.value().jobs().claim(30).value();
  ASSERT_TRUE(second.has_value()) << "the lease ran out: claimed again";
  EXPECT_EQ(second->orbit_id, first->orbit_id);
  EXPECT_EQ(second->runs, first->runs + 1);
  const auto late = store_->jobs().finish(*first, 1, "{}", 0.1);
  ASSERT_FALSE(late.ok());
  EXPECT_NE(late.error().find("lost its lease"), std::string::npos) << late.error();
  EXPECT_FALSE(store_->jobs().fail(*first, "late", 0.1).ok());
  ASSERT_TRUE(other.value().jobs().finish(*second, 1, "{}", 0.1).ok());
  EXPECT_EQ(store_->jobs().find(1).value()->state, store::JobState::kDone);
  EXPECT_FALSE(store_->jobs().find(1).value()->lease_until) << "a finished job has no lease";
}

TEST_F(OrbitJobsTest, ReprocessQueuesAnOrbitAgain) {
  ingest(1.1);
  OrbitJobs jobs(*store_, mission_, {0, 5});
  ASSERT_TRUE(jobs.schedule(1e9).ok());
  run_all(jobs);
  EXPECT_TRUE(store_->jobs().queue(1).value());
  EXPECT_FALSE(store_->jobs().queue(99).value());
  EXPECT_EQ(run_all(jobs), 1u);
  EXPECT_EQ(store_->jobs().find(1).value()->runs, 2);
}

}  // namespace
}  // namespace staracc::jobs
