// SPDX-License-Identifier: Apache-2.0
// The alert engine over a real store and simulated downlink: the rules against each
// orbit's job, the lifecycle an operator sees, and what goes to the outbox.

#include "staracc/alerts/engine.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>

#include "staracc/core/time.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/sim/scenario.hpp"
#include "staracc/store/copy.hpp"
#include "test_store.hpp"

namespace staracc::alerts {
namespace {

class Engine : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-alerts-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    mission_ = mission::default_mission().value();
    store_.emplace(store::Store::open(testing::store_location(dir_, "t.db")).value());
    config_ = default_alert_config(mission_);
    config_.webhooks = {"http://127.0.0.1:9/hook"};
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  // PuJiang-1 as simulated, both units inside their specification, the CCD's white
  // noise then × ccd_factor.
  sim::Scenario scenario(double orbits, double start, double ccd_factor) {
    sim::Scenario sc = sim::pujiang1_scenario(orbits, 7);
    sc.start_time = start;
    sc.node_epoch = start_;
    sim::TrackerSpec& ccd = sc.trackers[1];
    ccd.noise_arcsec = {ccd.noise_arcsec.x * ccd_factor, ccd.noise_arcsec.y * ccd_factor,
                        ccd.noise_arcsec.z * ccd_factor};
    return sc;
  }

  void ingest(const sim::Scenario& sc, const std::string& name) {
    const sim::SimulatedData d = sim::simulate(sc);
    std::vector<std::uint8_t> bytes;
    sim::write_archive(d, mission_, {}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
    auto w = store_->samples().begin_ingest(mission_, name, "file", std::nullopt);
    link::Decoder dec(mission_, *w.value());
    dec.push(bytes);
    dec.finish();
    ASSERT_TRUE(w.value()->finish(dec.counters()).ok());
  }

  // Runs every due job with the engine; returns the transitions in order.
  Transitions run_jobs(const AlertEngine& engine) {
    jobs::OrbitJobs j(*store_, mission_, {0, 5}, &engine);
    EXPECT_TRUE(j.schedule(unix_now() + 1e6).ok());
    Transitions all;
    while (true) {
      auto next = j.run_next();
      EXPECT_TRUE(next.ok()) << next.error();
      if (!next || !next.value()) break;
      const jobs::JobOutcome& o = *next.value();
      EXPECT_TRUE(o.result.ok()) << o.result.error();
      EXPECT_TRUE(o.alerts_result.ok()) << o.alerts_result.error();
      all.insert(all.end(), o.alerts.begin(), o.alerts.end());
    }
    return all;
  }

  std::vector<store::AlertRecord> all_alerts() {
    store::AlertFilter f;
    f.limit = 1000;
    return store_->alerts().list(f).value();
  }

  // Each alert's evaluation count and last orbit, by rule and subject.
  std::map<std::string, std::pair<std::int64_t, std::optional<std::uint32_t>>> alert_summary() {
    std::map<std::string, std::pair<std::int64_t, std::optional<std::uint32_t>>> out;
    for (const auto& a : all_alerts()) out[a.rule + " " + a.subject] = {a.count, a.last_orbit};
    return out;
  }

  std::filesystem::path dir_;
  mission::MissionDictionary mission_;
  std::optional<store::Store> store_;
  AlertConfig config_;
  double start_ = std::floor(unix_now() / 86400) * 86400 - 86400;  // yesterday 00:00 UTC
};

TEST_F(Engine, ADayWithOneUnitsNoiseRaisedOpensExactlyTheExpectedAlerts) {
  config_.backfill_age_s = 10 * 86400.0;
  const AlertEngine engine(config_, mission_);
  ingest(scenario(15.2, start_, 3.5), "day.cadu");
  run_jobs(engine);

  // The CCD's noise, 3.5 times its in-specification level, takes its NEA (both figures)
  // and total error past the limits on every axis, and the angle between the
  // boresights with them; its low-frequency error is the same, and the APS is healthy.
  std::set<std::string> expected = {"angle_3sigma APS-CCD"};
  for (const char* method : {"nea", "nea_white", "total"}) {
    for (const char* axis : {"x", "y", "z"}) expected.insert(std::string(method) + " CCD " + axis);
  }
  std::set<std::string> opened;
  const auto alerts = all_alerts();
  for (const auto& a : alerts) {
    opened.insert(a.rule + " " + a.subject);
    EXPECT_EQ(store::alert_state_name(a.state), "open");
    EXPECT_FALSE(a.backfill);
    // Persistence 2: out of limits from the first orbit, opened on the second. The
    // angle's one-orbit interval is wide (about 88 effective samples): it shows the
    // angle over its limit with confidence a few orbits later (docs/alerts.md,
    // "Deciding on the interval").
    ASSERT_TRUE(a.first_orbit);
    if (a.rule == "angle_3sigma") {
      EXPECT_GE(*a.first_orbit, 2u);
      EXPECT_LE(*a.first_orbit, 6u);
    } else {
      EXPECT_EQ(*a.first_orbit, 2u) << a.rule << " " << a.subject;
    }
    EXPECT_EQ(a.last_orbit, 15u);
    EXPECT_EQ(a.count, 16 - static_cast<std::int64_t>(*a.first_orbit))
        << a.rule << " " << a.subject;
    EXPECT_GT(a.peak_value, a.limit_value);
  }
  EXPECT_EQ(opened, expected);
  // The day's last orbit, a fifth of one closed by the clock, waits for the rest of it:
  // its figures are not judged (every alert's last orbit above is the fifteenth).
  const auto orbits = store_->orbits().all().value();
  ASSERT_EQ(orbits.size(), 16u);
  const nlohmann::json last =
      nlohmann::json::parse(store_->jobs().find(orbits.back().id).value()->result_json);
  EXPECT_FALSE(last["coverage"]["complete"].get<bool>());
  EXPECT_TRUE(last["coverage"]["alerts"].is_string()) << last["coverage"].dump();
  // One open notification each (and one per escalation), to the one webhook.
  for (const auto& a : alerts) {
    const auto d = store_->outbox().of_alert(a.id).value();
    ASSERT_FALSE(d.empty());
    EXPECT_EQ(store::event_kind_name(d.front().event_kind), "open");
    EXPECT_EQ(store::delivery_state_name(d.front().state), "pending");
    for (const auto& x : d)
      EXPECT_TRUE(x.event_kind == store::AlertEventKind::kOpen ||
                  x.event_kind == store::AlertEventKind::kEscalate)
          << store::event_kind_name(x.event_kind);
  }
  const auto counts = store_->alerts().open_counts().value();
  std::int64_t open = 0;
  for (const auto& [severity, n] : counts) open += n;
  EXPECT_EQ(open, static_cast<std::int64_t>(expected.size()));
}

// A crash between a job's result and its evaluation: the jobs run without the
// engine (as if every evaluation were lost), then evaluate_pending at start gives the
// alerts a clean run gives, each with the same count; a second call changes nothing.
TEST_F(Engine, JobsACrashLeftUnevaluatedAreEvaluatedOnceAtStart) {
  config_.backfill_age_s = 10 * 86400.0;
  const AlertEngine engine(config_, mission_);
  ingest(scenario(6.2, start_, 3.5), "day.cadu");
  {
    jobs::OrbitJobs no_alerts(*store_, mission_, {0, 5}, nullptr);
    ASSERT_TRUE(no_alerts.schedule(unix_now() + 1e6).ok());
    while (no_alerts.run_next().value()) {
    }
  }
  // Seven: the seventh, a fifth of an orbit closed by the clock, is judged only as a job.
  ASSERT_EQ(store_->jobs().unevaluated().value().size(), 7u);
  jobs::OrbitJobs j(*store_, mission_, {0, 5}, &engine);
  for (const auto& o : j.evaluate_pending().value())
    EXPECT_TRUE(o.alerts_result.ok()) << o.orbit_label;
  EXPECT_TRUE(store_->jobs().unevaluated().value().empty());
  const auto recovered = alert_summary();
  EXPECT_TRUE(j.evaluate_pending().value().empty());
  EXPECT_EQ(alert_summary(), recovered);

  // The same day run cleanly in another store.
  store_.emplace(store::Store::open(testing::store_location(dir_, "clean.db")).value());
  ingest(scenario(6.2, start_, 3.5), "day.cadu");
  run_jobs(engine);
  EXPECT_EQ(recovered, alert_summary());
  EXPECT_EQ(recovered.size(), 10u);
}

// A job's result and its alert steps are one transaction. When a step fails (here the
// store refuses every alert event), nothing of the steps is kept, not even a track,
// but the result is: stored alone and not evaluated, its steps are taken once the store
// takes them again, and the alerts are then those of a clean run.
TEST_F(Engine, AFailedAlertStepRollsBackTheStepsButNeverTheResult) {
  config_.backfill_age_s = 10 * 86400.0;
  const AlertEngine engine(config_, mission_);
  const std::string location = testing::store_location(dir_, "t.db");
  ingest(scenario(4.2, start_, 3.5), "day.cadu");
  testing::execute_sql(
      location,
      testing::testing_postgres()
          ? "CREATE FUNCTION no_events() RETURNS trigger AS $$ BEGIN RAISE EXCEPTION "
            "'no events today'; END $$ LANGUAGE plpgsql; CREATE TRIGGER no_events BEFORE INSERT "
            "ON alert_event FOR EACH ROW EXECUTE FUNCTION no_events()"
          : "CREATE TRIGGER no_events BEFORE INSERT ON alert_event BEGIN SELECT RAISE(ABORT, 'no "
            "events today'); END");
  {
    jobs::OrbitJobs j(*store_, mission_, {0, 5}, &engine);
    ASSERT_TRUE(j.schedule(unix_now() + 1e6).ok());
    std::size_t refused = 0;
    while (auto next = j.run_next().value()) {
      EXPECT_TRUE(next->result.ok()) << next->result.error();
      EXPECT_TRUE(next->alerts.empty());
      if (!next->alerts_result) {
        ++refused;
        EXPECT_NE(next->alerts_result.error().find("no events today"), std::string::npos);
      }
    }
    EXPECT_GE(refused, 1u);  // orbit 2 opens alerts (persistence 2), which need events
  }
  EXPECT_TRUE(all_alerts().empty());
  EXPECT_TRUE(store_->outbox().counts().value().empty());
  for (const auto& job : store_->jobs().all().value()) {
    EXPECT_EQ(job.state, store::JobState::kDone) << job.orbit_id;
    EXPECT_FALSE(job.result_json.empty()) << job.orbit_id;
  }
  const auto unevaluated = store_->jobs().unevaluated().value().size();
  EXPECT_GE(unevaluated, 1u);
  testing::execute_sql(
      location,
      "DROP TRIGGER no_events" + std::string(testing::testing_postgres() ? " ON alert_event" : ""));
  jobs::OrbitJobs j(*store_, mission_, {0, 5}, &engine);
  const auto evaluated = j.evaluate_pending().value();
  EXPECT_EQ(evaluated.size(), unevaluated);
  for (const auto& o : evaluated) EXPECT_TRUE(o.alerts_result.ok()) << o.orbit_label;
  EXPECT_TRUE(store_->jobs().unevaluated().value().empty());
  const auto recovered = alert_summary();
  store_.emplace(store::Store::open(testing::store_location(dir_, "clean.db")).value());
  ingest(scenario(4.2, start_, 3.5), "day.cadu");
  run_jobs(engine);
  EXPECT_TRUE(store_->jobs().unevaluated().value().empty());  // evaluated in the job's commit
  EXPECT_EQ(alert_summary(), recovered);
  EXPECT_FALSE(recovered.empty());
}

// staracc migrate's copy: an SQLite store with alerts, events and outbox rows into
// PostgreSQL, where every row is the same and the store goes on from there.
TEST_F(Engine, AStoreCopiedIntoPostgresHasTheSameAlertsJobsAndOutbox) {
  if (!testing::testing_postgres()) GTEST_SKIP() << "the copy goes into PostgreSQL";
  store_.emplace(store::Store::open((dir_ / "sqlite.db").string()).value());
  ingest(scenario(3.2, start_, 3.5), "day.cadu");
  run_jobs(AlertEngine(config_, mission_));
  const auto alerts = all_alerts();
  ASSERT_FALSE(alerts.empty());
  const std::string target = testing::store_location(dir_, "copy.db");
  const auto copied = store::copy_store((dir_ / "sqlite.db").string(), target, nullptr);
  ASSERT_TRUE(copied.ok()) << copied.error();
  for (const store::TableCopy& t : copied.value())
    EXPECT_EQ(t.source_rows, t.target_rows) << t.table;
  const auto jobs = store_->jobs().all().value();
  const auto outbox = store_->outbox().counts().value();
  const auto samples = store_->table_counts().value();
  std::vector<std::size_t> events;
  for (const auto& a : alerts) events.push_back(store_->alerts().events(a.id).value().size());
  store_.emplace(store::Store::open(target).value());
  const auto copied_alerts = all_alerts();
  ASSERT_EQ(copied_alerts.size(), alerts.size());
  for (std::size_t i = 0; i < alerts.size(); ++i) {
    EXPECT_EQ(copied_alerts[i].id, alerts[i].id);
    EXPECT_EQ(copied_alerts[i].message, alerts[i].message);
    EXPECT_EQ(copied_alerts[i].peak_value, alerts[i].peak_value);
    EXPECT_EQ(store_->alerts().events(copied_alerts[i].id).value().size(), events[i]);
  }
  const auto copied_jobs = store_->jobs().all().value();
  ASSERT_EQ(copied_jobs.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i)
    EXPECT_EQ(copied_jobs[i].result_json, jobs[i].result_json) << jobs[i].orbit_id;
  EXPECT_EQ(store_->outbox().counts().value(), outbox);
  EXPECT_EQ(store_->table_counts().value(), samples);
  // Ids go on above the copied ones: more data and its jobs store as before.
  ingest(scenario(1.2, start_ + 3.2 * 5700, 3.5), "next.cadu");
  run_jobs(AlertEngine(config_, mission_));
  EXPECT_GT(store_->jobs().all().value().size(), jobs.size());
  // And a store with rows is no target.
  const auto again = store::copy_store((dir_ / "sqlite.db").string(), target, nullptr);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().find("already holds"), std::string::npos) << again.error();
}

TEST_F(Engine, AlertsClearOnlyAfterClearAfterHealthyOrbits) {
  config_.backfill_age_s = 10 * 86400.0;
  const AlertEngine engine(config_, mission_);
  const double period = sim::pujiang1_scenario(1, 1).orbit_period_s;
  ingest(scenario(4, start_, 3.5), "raised.cadu");                  // orbits 1-4 raised
  ingest(scenario(4.2, start_ + 4 * period, 1.0), "healthy.cadu");  // orbits 5-8 healthy
  const Transitions t = run_jobs(engine);
  const auto alerts = all_alerts();
  ASSERT_FALSE(alerts.empty());
  for (const auto& a : alerts) {
    EXPECT_EQ(store::alert_state_name(a.state), "cleared") << a.rule << " " << a.subject;
    // The angle's wide interval shows it over its limit with confidence an orbit or two
    // later than the units' figures (docs/alerts.md, "Deciding on the interval").
    ASSERT_TRUE(a.first_orbit);
    EXPECT_LE(*a.first_orbit, a.rule == "angle_3sigma" ? 4u : 2u) << a.rule << " " << a.subject;
    EXPECT_GE(*a.first_orbit, 2u) << a.rule << " " << a.subject;
    // Orbit 5 is the first within the clear value, orbit 6 the second (clear_after 2).
    EXPECT_EQ(a.last_orbit, 6u) << a.rule << " " << a.subject;
    const auto history = store_->alerts().events(a.id).value();
    ASSERT_GE(history.size(), 2u);
    EXPECT_EQ(store::event_kind_name(history.front().kind), "open");
    EXPECT_EQ(store::event_kind_name(history.back().kind), "clear");
    EXPECT_EQ(history.back().orbit, 6u);
    const auto d = store_->outbox().of_alert(a.id).value();
    EXPECT_EQ(store::event_kind_name(d.back().event_kind), "clear");
  }
  // Every transition the jobs reported is one stored event.
  std::size_t events = 0;
  for (const auto& a : alerts) events += store_->alerts().events(a.id).value().size();
  EXPECT_EQ(events, t.size());
}

TEST_F(Engine, OrbitsOfAnOldArchiveAreBackfillAndNotPushedUnlessConfigured) {
  const double old_start = start_ - 30 * 86400.0;
  start_ = old_start;
  ingest(scenario(3.2, old_start, 2.0), "old.cadu");
  run_jobs(AlertEngine(config_, mission_));
  auto alerts = all_alerts();
  ASSERT_FALSE(alerts.empty());
  for (const auto& a : alerts) {
    EXPECT_TRUE(a.backfill);
    EXPECT_TRUE(store_->outbox().of_alert(a.id).value().empty()) << a.rule << " " << a.subject;
  }
  // With push_backfill, the same archive in a fresh store pushes them.
  store_.reset();
  store_.emplace(store::Store::open(testing::store_location(dir_, "fresh.db")).value());
  ingest(scenario(3.2, old_start, 2.0), "old.cadu");
  config_.push_backfill = true;
  run_jobs(AlertEngine(config_, mission_));
  alerts = all_alerts();
  ASSERT_FALSE(alerts.empty());
  for (const auto& a : alerts) EXPECT_FALSE(store_->outbox().of_alert(a.id).value().empty());
}

TEST_F(Engine, OperatorsAcknowledgeAndShelveAndTheHistoryKeepsIt) {
  const AlertEngine engine(config_, mission_);
  telemetry::LinkCounters bad;
  bad.cadus = 1000;
  bad.crc_errors = 50;  // 5 %: above 1 %, below the critical 10 %
  auto r = engine.on_link_ingest(store_->alerts(), "tcp-server 127.0.0.1:5000", bad, unix_now());
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r.value().size(), 1u);
  const std::int64_t id = r.value()[0].alert.id;
  EXPECT_EQ(r.value()[0].alert.rule, "link_crc_rate");
  EXPECT_EQ(store::severity_name(r.value()[0].alert.severity), "warning");

  ASSERT_TRUE(store_->alerts().ack(id, "ops-anna", "station 2 antenna icing").value());
  auto a = store_->alerts().find(id).value();
  EXPECT_EQ(a->acked_by, "ops-anna");
  // Still out of limits: the same alert is updated, and keeps its acknowledgement.
  r = engine.on_link_ingest(store_->alerts(), "tcp-server 127.0.0.1:5000", bad, unix_now());
  ASSERT_EQ(r.value().size(), 1u);
  EXPECT_EQ(store::event_kind_name(r.value()[0].event.kind), "update");
  EXPECT_EQ(r.value()[0].alert.id, id);
  EXPECT_EQ(store_->alerts().find(id).value()->count, 2);
  EXPECT_EQ(store_->alerts().find(id).value()->acked_by, "ops-anna");
  // Worse: escalated, and the acknowledgement is taken back.
  bad.crc_errors = 200;
  r = engine.on_link_ingest(store_->alerts(), "tcp-server 127.0.0.1:5000", bad, unix_now());
  EXPECT_EQ(store::event_kind_name(r.value()[0].event.kind), "escalate");
  EXPECT_EQ(store_->alerts().find(id).value()->severity, store::Severity::kCritical);
  EXPECT_EQ(store_->alerts().find(id).value()->acked_by, "");

  const double now = unix_now();
  ASSERT_TRUE(
      store_->alerts().shelve(id, "ops-ben", now + 3600, "pass over the maintenance", now).value());
  store::AlertFilter f;
  f.now_unix = now;
  f.view = store::AlertView::kShelved;
  EXPECT_EQ(store_->alerts().list(f).value().size(), 1u);
  f.view = store::AlertView::kOpen;
  EXPECT_EQ(store_->alerts().list(f).value().size(), 0u);
  ASSERT_TRUE(store_->alerts().shelve(id, "ops-ben", now, "", now).value());  // unshelve
  EXPECT_EQ(store_->alerts().list(f).value().size(), 1u);

  telemetry::LinkCounters good;
  good.cadus = 1000;
  r = engine.on_link_ingest(store_->alerts(), "tcp-server 127.0.0.1:5000", good, unix_now());
  EXPECT_EQ(store::event_kind_name(r.value()[0].event.kind), "clear");
  EXPECT_EQ(store_->alerts().find(id).value()->state, store::AlertState::kCleared);
  // Nothing left to acknowledge: the cleared alert comes back unchanged, no event.
  const auto late = store_->alerts().ack(id, "ops-anna", "");
  ASSERT_TRUE(late.ok()) << late.error();
  ASSERT_TRUE(late.value().has_value());
  EXPECT_EQ(late.value()->state, store::AlertState::kCleared);
  EXPECT_EQ(late.value()->acked_by, "");
  EXPECT_FALSE(store_->alerts().ack(id + 100, "ops-anna", "").value());  // no such alert

  std::vector<std::string> kinds;
  for (const auto& e : store_->alerts().events(id).value())
    kinds.emplace_back(store::event_kind_name(e.kind));
  EXPECT_EQ(kinds, (std::vector<std::string>{"open", "ack", "update", "escalate", "shelve",
                                             "unshelve", "clear"}));
  EXPECT_EQ(store_->alerts().events(id).value()[1].actor, "ops-anna");
  EXPECT_EQ(store_->alerts().events(id).value()[1].comment, "station 2 antenna icing");
  // Pushed: the open, the escalation and the clear; not the update, ack or shelving.
  std::vector<std::string> pushed;
  for (const auto& d : store_->outbox().of_alert(id).value())
    pushed.emplace_back(store::event_kind_name(d.event_kind));
  EXPECT_EQ(pushed, (std::vector<std::string>{"open", "escalate", "clear"}));

  // The next time out of limits is a new alert.
  r = engine.on_link_ingest(store_->alerts(), "tcp-server 127.0.0.1:5000", bad, unix_now());
  EXPECT_EQ(store::event_kind_name(r.value()[0].event.kind), "open");
  EXPECT_NE(r.value()[0].alert.id, id);
}

TEST_F(Engine, FailedJobsAndSilentLinksOpenAndClear) {
  const AlertEngine engine(config_, mission_);
  const double now = unix_now();
  auto r = engine.on_job(store_->alerts(), 12, now,
                         "cannot read the orbit's samples: disk I/O error", now);
  ASSERT_EQ(r.value().size(), 1u);
  EXPECT_EQ(r.value()[0].alert.rule, "job_failed");
  EXPECT_EQ(r.value()[0].alert.message,
            "jobs job_failed 1 failures above the limit 0.5 for 1 evaluation(s) "
            "(orbit id 12: cannot read the orbit's samples: disk I/O error)");
  EXPECT_EQ(engine.on_job(store_->alerts(), 13, now, "no samples", now).value()[0].event.kind,
            store::AlertEventKind::kUpdate);
  EXPECT_EQ(engine.on_job(store_->alerts(), 14, now, "", now).value()[0].event.kind,
            store::AlertEventKind::kClear);

  EXPECT_TRUE(engine.on_link_silence(store_->alerts(), "tcp-client 10.0.0.1:7000", 100, now)
                  .value()
                  .empty());
  r = engine.on_link_silence(store_->alerts(), "tcp-client 10.0.0.1:7000", 301, now);
  ASSERT_EQ(r.value().size(), 1u);
  EXPECT_EQ(r.value()[0].alert.subject, "tcp-client 10.0.0.1:7000");
  EXPECT_EQ(engine.on_link_silence(store_->alerts(), "tcp-client 10.0.0.1:7000", 0, now)
                .value()[0]
                .event.kind,
            store::AlertEventKind::kClear);
}

TEST(LinkIngests, AnIngestEndsAtTheWindowOrWhenTheLinkGoesQuiet) {
  LinkIngests ingests(1000);
  telemetry::LinkCounters c;
  auto tick = [&](std::uint64_t cadus, std::uint64_t crc) {
    c.cadus += cadus;
    c.crc_errors += crc;
    return ingests.update({{"udp", c}});
  };
  EXPECT_TRUE(tick(400, 4).empty());
  auto ended = tick(700, 7);  // 1100 CADUs: a window
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].second.cadus, 1100u);
  EXPECT_EQ(ended[0].second.crc_errors, 11u);
  EXPECT_TRUE(tick(300, 0).empty());
  ended = tick(0, 0);  // quiet: the 300 are an ingest
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].second.cadus, 300u);
  EXPECT_TRUE(tick(0, 0).empty());  // nothing pending, nothing to report
  c = {};                           // the daemon restarted: counters from zero
  EXPECT_TRUE(tick(10, 0).empty());
  EXPECT_EQ(tick(0, 0)[0].second.cadus, 10u);
}

}  // namespace
}  // namespace staracc::alerts
