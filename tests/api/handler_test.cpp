// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/handler.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>
#include <cmath>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "series_api.hpp"
#include "staracc/csv/samples_csv.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/report/json.hpp"
#include "staracc/sim/archive.hpp"
#include "test_missions.hpp"
#include "test_store.hpp"

namespace staracc::api {
namespace {

// A response header, "" when it has none.
std::string header(const Response& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return "";
}

using nlohmann::json;

// Two and a bit simulated orbits ingested and their jobs run, once per test program.
// Each test opens a copy of this database, so that none sees what another changed
// (the tests pass in any order: --gtest_shuffle).
struct Prepared {
  std::filesystem::path dir;
  std::string db;  // its location (tests/support/test_store.hpp)
  telemetry::LinkCounters counters;
};

// A directory removed when the test program ends.
struct TempDir {
  std::filesystem::path path;
  ~TempDir() { std::filesystem::remove_all(path); }
};

// A simulated scenario into the store's mission as the file `name`: the link counters.
telemetry::LinkCounters ingest(store::Store& store, const mission::MissionDictionary& mission,
                               const sim::Scenario& sc, const std::string& name) {
  const sim::SimulatedData d = sim::simulate(sc);
  std::vector<std::uint8_t> bytes;
  sim::write_archive(d, mission, {}, [&](std::span<const std::uint8_t> b) {
    bytes.insert(bytes.end(), b.begin(), b.end());
  });
  auto w = store.samples().begin_ingest(mission, name, "file", std::nullopt);
  link::Decoder dec(mission, *w.value());
  dec.push(bytes);
  dec.finish();
  EXPECT_TRUE(w.value()->finish(dec.counters()).ok());
  return dec.counters();
}

// A second satellite in the same store (mission=): PuJiang-2, of PuJiang-1's build,
// with 1.3 orbits of its own and its orbits found but no job run.
void ingest_second_mission(const std::string& db) {
  const mission::MissionDictionary mission = testing::pujiang1_renamed("PuJiang-2");
  auto store = store::Store::open(db, mission).value();
  ingest(store, mission, sim::pujiang1_scenario(1.3, 11), "pj2.cadu");
  EXPECT_TRUE(store.orbits().refresh({}, 2e9).ok());
}

const Prepared& prepared() {
  static const TempDir dir{std::filesystem::temp_directory_path() /
                           ("staracc-api-" + std::to_string(getpid()))};
  static const Prepared p = [] {
    Prepared out;
    std::filesystem::create_directories(dir.path);
    out.dir = dir.path;
    out.db = testing::store_location(dir.path, "prepared.db");
    const mission::MissionDictionary mission = mission::default_mission().value();
    auto store = store::Store::open(out.db, mission).value();
    // The CCD's noise doubled: beyond its NEA specification, so the jobs open alerts.
    sim::Scenario sc = sim::pujiang1_scenario(2.2, 3);
    sim::TrackerSpec& ccd = sc.trackers[1];
    ccd.noise_arcsec = {2 * ccd.noise_arcsec.x, 2 * ccd.noise_arcsec.y, 2 * ccd.noise_arcsec.z};
    out.counters = ingest(store, mission, sc, "a.cadu");
    const alerts::AlertEngine engine(
        [&] {
          auto c = alerts::default_alert_config(mission);
          c.webhooks = {"http://127.0.0.1:9/hook"};
          // The simulated orbits are of January 2026: live, not backfill, here.
          c.backfill_age_s = 3650 * 86400.0;
          return c;
        }(),
        mission);
    jobs::OrbitJobs j(store, mission, {0, 5}, &engine);
    // Scheduled as a live daemon would be half-way through orbit 3: its nominal end is
    // ahead of this clock, so it stays open (#29 item 3) and has no job.
    EXPECT_TRUE(j.schedule(sc.start_time + 2.5 * sc.orbit_period_s).ok());
    while (j.run_next().value()) {
    }
    ingest_second_mission(out.db);
    return out;  // the store closes here: its WAL is checkpointed into the file
  }();
  return p;
}

// A service over its own copy of the prepared store.
class Service : public ServiceView {
 public:
  Service() {
    const auto name = std::string(::testing::UnitTest::GetInstance()->current_test_info()->name());
    dir_ = prepared().dir / name;
    std::filesystem::create_directories(dir_);
    location_ = testing::copy_store(prepared().db, dir_, "t.db");
    mission_ = mission::default_mission().value();
    store_.emplace(store::Store::open(location_, mission_.mission).value());
  }
  ~Service() override {
    others_.clear();
    replica_others_.clear();
    replica_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  Result<store::Store*> connection(bool primary) override {
    return primary || !replica_ ? &*store_ : &*replica_;
  }
  // What the tests read and write through: the connections the API is given.
  store::Store& store() { return *connection(false).value(); }
  store::Store& primary_store() { return *connection(true).value(); }
  // Reads from now on from another copy of the prepared store, as from a replica
  // that has not caught up.
  void read_from_replica() {
    replica_location_ = testing::copy_store(prepared().db, dir_, "replica.db");
    replica_.emplace(store::Store::open(replica_location_, mission_.mission).value());
  }
  // Another mission's connections, as the daemon keeps them (one per mission).
  Result<store::Store*> mission_store(const std::string& mission, bool primary) override {
    if (other_missions_fail) return *other_missions_fail;
    auto& kept = (primary || !replica_ ? others_ : replica_others_)[mission];
    if (!kept) {
      auto s = store::Store::open(primary || !replica_ ? location_ : replica_location_, mission,
                                  store::MissionUse::kExisting);
      if (!s) return s.failure();
      kept.emplace(std::move(s).value());
    }
    return &*kept;
  }
  const mission::MissionDictionary& mission() const override { return mission_; }
  std::vector<LinkStatus> links() const override {
    return {{"archive", LinkKind::kFile, LinkState::kIdle, prepared().counters,
             "2026-01-01T00:00:00.000Z", 0, ""}};
  }
  std::string metrics_text() const override { return "staracc_links 1\n"; }
  // Three snapshots 10 s apart and now's, 5 s later: 0, 1000, 1000, 1500 CADUs.
  std::vector<LinkCountersAt> link_history(const std::string& name) const override {
    if (name != "archive") return {};
    return {{1000, 0, 0, 0, 0, 0, 0, 0},
            {1010, 1'115'000, 1000, 990, 10, 3000, 4, 6000},
            {1020, 1'115'000, 1000, 990, 10, 3000, 4, 6000},
            {1025, 1'672'500, 1500, 1490, 10, 4500, 4, 9000}};
  }
  void log_event(const std::string& line) override { logged.push_back(line); }
  void log_error(const std::string& line) override { errors.push_back(line); }
  ServiceHealth health() const override { return health_now; }
  ServiceHealth health_now;                  // what /healthz and /readyz report
  std::optional<Error> other_missions_fail;  // what opening another mission's store gives
  const std::filesystem::path& dir() const { return dir_; }
  const std::string& location() const { return location_; }
  std::vector<std::string> logged, errors;

 private:
  std::filesystem::path dir_;
  std::string location_, replica_location_;
  mission::MissionDictionary mission_;
  std::optional<store::Store> store_, replica_;
  std::map<std::string, std::optional<store::Store>> others_, replica_others_;
};

class Api : public ::testing::Test {
 protected:
  void SetUp() override { service_ = std::make_unique<Service>(); }
  void TearDown() override { service_.reset(); }
  Response get(const std::string& target) {
    return handle_request({"GET", target, "", "", ""}, *service_, options_);
  }
  Response post(const std::string& target, const std::string& body = "",
                const std::string& auth = "Bearer admin-token-0123456789") {
    return handle_request({"POST", target, body, auth, ""}, *service_, options_);
  }
  static json body(const Response& r) { return json::parse(r.body); }
  const std::filesystem::path& service_dir() const { return service_->dir(); }
  std::unique_ptr<Service> service_;
  static const ApiOptions options_;
};
// Three tokens, one of each role; the tests act as the admin unless they say.
const ApiOptions Api::options_ = [] {
  ApiOptions o;
  o.access.tokens = {{"ops-anna", Role::kOperate, "anna-token-0123456789"},
                     {"viewer", Role::kRead, "read-token-0123456789"},
                     {"admin", Role::kAdmin, "admin-token-0123456789"}};
  return o;
}();

TEST_F(Api, HealthzAndMetrics) {
  EXPECT_EQ(get("/healthz").status, 200);
  EXPECT_EQ(body(get("/healthz"))["schema_version"], 12);
  HttpMetrics m;
  m.record(200, 0.0004);
  m.record(404, 0.02);
  const Response r = handle_request({"GET", "/metrics", "", "", ""}, *service_, options_, &m);
  EXPECT_EQ(r.content_type, "text/plain; version=0.0.4");
  EXPECT_NE(r.body.find("staracc_links 1"), std::string::npos);
  EXPECT_NE(r.body.find("staracc_http_requests_total 2"), std::string::npos);
  EXPECT_NE(r.body.find("staracc_http_request_seconds_bucket{le=\"0.0005\"} 1"), std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find("staracc_http_errors_total{class=\"4xx\"} 1"), std::string::npos);
}

// A second mission in the store, read by name (mission=); the daemon's own by default.
TEST_F(Api, TheStoresMissionsAreListedAndEachIsReadByName) {
  const json missions = body(get("/api/v1/missions"));
  EXPECT_EQ(missions["missions"], json::parse(R"([{"name": "PuJiang-1"}, {"name": "PuJiang-2"}])"));
  EXPECT_EQ(missions["default"], "PuJiang-1");
  const json own = body(get("/api/v1/orbits"));
  EXPECT_EQ(body(get("/api/v1/orbits?mission=PuJiang-1")), own);
  const json other = body(get("/api/v1/orbits?mission=PuJiang-2"));
  ASSERT_EQ(own["orbits"].size(), 3u);
  ASSERT_EQ(other["orbits"].size(), 2u);             // 1.3 orbits: the first and the one begun
  EXPECT_TRUE(other["orbits"][0]["job"].is_null());  // none ran in PuJiang-2
  EXPECT_EQ(own["orbits"][0]["job"]["state"], "done");
  const json units = body(get("/api/v1/units?mission=PuJiang-2"))["units"];
  ASSERT_EQ(units.size(), 2u);
  EXPECT_LT(units[0]["samples"].get<int>(), body(get("/api/v1/units"))["units"][0]["samples"]);
  // Its alerts are its own (the CCD's of PuJiang-1 are not), and its links none: the
  // daemon's links carry its own mission.
  EXPECT_FALSE(body(get("/api/v1/alerts"))["alerts"].empty());
  EXPECT_TRUE(body(get("/api/v1/alerts?mission=PuJiang-2"))["alerts"].empty());
  EXPECT_TRUE(body(get("/api/v1/links?mission=PuJiang-2"))["links"].empty());
  EXPECT_EQ(body(get("/api/v1/links"))["links"].size(), 1u);
  const Response unknown = get("/api/v1/orbits?mission=PuJiang-9");
  EXPECT_EQ(unknown.status, 404);
  EXPECT_EQ(body(unknown)["error"]["message"],
            "no mission PuJiang-9 in the store (GET /api/v1/missions lists them)");
}

// Another mission whose store cannot be opened is the store's failure, by its kind:
// 503 with Retry-After while it is away, 500 for anything else; never "no such mission".
TEST_F(Api, AnotherMissionsStoreThatCannotBeOpenedIsAnsweredByTheErrorsKind) {
  service_->other_missions_fail = make_error(ErrorKind::kUnavailable, "connection refused");
  const Response away = get("/api/v1/orbits?mission=PuJiang-2");
  EXPECT_EQ(away.status, 503) << away.body;
  EXPECT_EQ(body(away)["error"]["code"], "store_unavailable");
  EXPECT_TRUE(std::any_of(away.headers.begin(), away.headers.end(),
                          [](const auto& h) { return h.first == "Retry-After"; }));
  service_->other_missions_fail = make_error(ErrorKind::kFailed, "no such table");
  const Response failed = get("/api/v1/orbits?mission=PuJiang-2");
  EXPECT_EQ(failed.status, 500) << failed.body;
  EXPECT_EQ(body(failed)["error"]["code"], "internal");
  EXPECT_EQ(get("/api/v1/orbits?mission=PuJiang-9").status, 404);
}

TEST_F(Api, AReprocessOfAnotherMissionQueuesItsJobNotTheDaemons) {
  const Response r = post("/api/v1/orbits/1/reprocess?mission=PuJiang-2");
  ASSERT_EQ(r.status, 202) << r.body;
  const json jobs = body(get("/api/v1/jobs?mission=PuJiang-2"))["jobs"];
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0]["orbit"], 1);
  EXPECT_EQ(jobs[0]["state"], "queued");
  EXPECT_EQ(body(get("/api/v1/orbits/1"))["job"]["state"], "done");
}

TEST_F(Api, ACsvPageOfAnotherMissionLinksToTheNextPageOfTheSameMission) {
  const Response csv = get("/api/v1/orbits?format=csv&limit=1&mission=PuJiang-2");
  ASSERT_EQ(csv.status, 200) << csv.body;
  EXPECT_NE(header(csv, "Link").find("&mission=PuJiang-2&cursor="), std::string::npos)
      << header(csv, "Link");
}

TEST_F(Api, OrbitsArePagedWithACursor) {
  const json first = body(get("/api/v1/orbits?limit=2"));
  ASSERT_EQ(first["orbits"].size(), 2u);
  EXPECT_EQ(first["orbits"][0]["number"], 1);
  EXPECT_EQ(first["orbits"][0]["job"]["state"], "done");
  EXPECT_TRUE(first["orbits"][0]["headline"]["APS"]["nea"]["z"].is_number());
  ASSERT_TRUE(first["next_cursor"].is_string());
  const json second =
      body(get("/api/v1/orbits?limit=2&cursor=" + first["next_cursor"].get<std::string>()));
  ASSERT_EQ(second["orbits"].size(), 1u);
  EXPECT_EQ(second["orbits"][0]["number"], 3);
  EXPECT_TRUE(second["orbits"][0]["job"].is_null());  // orbit 3 is not complete
  EXPECT_TRUE(second["next_cursor"].is_null());
  const json later = body(get("/api/v1/orbits?from=2026-01-01T01:00:00Z"));
  EXPECT_EQ(later["orbits"][0]["number"], 2);
}

TEST_F(Api, OrbitsNewestFirstWithOrderDesc) {
  const json first = body(get("/api/v1/orbits?order=desc&limit=2"));
  ASSERT_EQ(first["orbits"].size(), 2u);
  EXPECT_EQ(first["orbits"][0]["number"], 3);
  EXPECT_EQ(first["orbits"][1]["number"], 2);
  // The headline carries every per-axis figure the console's overview shows.
  for (const char* figure : {"nea", "nea_white", "nea_detrended", "total", "lsfe"}) {
    EXPECT_TRUE(first["orbits"][1]["headline"]["CCD"][figure]["y"].is_number()) << figure;
  }
  const json& angle = first["orbits"][1]["headline"]["angle_aligned_3sigma"];
  EXPECT_TRUE(angle["value"].is_number());
  // Each figure carries its unit and the limit of its rule (the ICD's, from the
  // mission dictionary), null where no rule is on.
  EXPECT_EQ(angle["unit"], "arcsec");
  EXPECT_EQ(angle["limit"], 12.5);
  const json& nea = first["orbits"][1]["headline"]["CCD"]["nea"];
  EXPECT_EQ(nea["unit"], "arcsec");
  EXPECT_EQ(nea["limit"], (json{{"x", 5.0}, {"y", 5.0}, {"z", 35.0}}));
  EXPECT_TRUE(first["orbits"][1]["headline"]["CCD"]["nea_detrended"]["limit"].is_null());
  // The cursor is the last orbit's start, in full.
  const auto last_shown =
      service_->store().orbits().find(first["orbits"][1]["id"].get<std::uint32_t>()).value();
  ASSERT_TRUE(last_shown.has_value());
  char full[32];
  std::snprintf(full, sizeof full, "%.17g", last_shown->start);
  ASSERT_EQ(first["next_cursor"], full);
  const json second = body(
      get("/api/v1/orbits?order=desc&limit=2&cursor=" + first["next_cursor"].get<std::string>()));
  ASSERT_EQ(second["orbits"].size(), 1u);
  EXPECT_EQ(second["orbits"][0]["number"], 1);
  EXPECT_TRUE(second["next_cursor"].is_null());
  const Response bad = get("/api/v1/orbits?order=newest");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.body.find("order: asc"), std::string::npos) << bad.body;
}

TEST_F(Api, TheLatestOrbitIsTheNewestWithAResult) {
  const json latest = body(get("/api/v1/orbits/latest"));
  EXPECT_EQ(latest["orbit"]["number"], 2);  // orbit 3 is not complete
  EXPECT_TRUE(latest["result"].is_object());
  EXPECT_EQ(get("/api/v1/orbits/latest?x=1").status, 400);
}

TEST_F(Api, TrendsAreEachOrbitsFigureOrItsBucketsWithTheLimit) {
  const json stored = json::parse(service_->store().jobs().find(2).value()->result_json);
  const json t = body(get("/api/v1/trends?figure=nea&unit=APS&axis=z"));
  EXPECT_EQ(t["limit"], 35.0);
  EXPECT_EQ(t["orbits"]["orbit"], json::array({1, 2}));
  EXPECT_EQ(t["orbits"]["value"][1], stored["units"]["APS"]["nea"]["z"]);
  // Each orbit's 95 % interval beside its figure.
  EXPECT_EQ(t["orbits"]["lower"][1], stored["units"]["APS"]["nea"]["interval"]["z"]["lower"]);
  EXPECT_EQ(t["orbits"]["upper"][1], stored["units"]["APS"]["nea"]["interval"]["z"]["upper"]);
  const json angle = body(get("/api/v1/trends?figure=angle_aligned&bucket=day"));
  ASSERT_EQ(angle["buckets"]["count"], json::array({2}));
  const double a1 = json::parse(
      service_->store().jobs().find(1).value()->result_json)["angle"]["aligned"]["angle_3sigma"];
  const double a2 = stored["angle"]["aligned"]["angle_3sigma"];
  EXPECT_EQ(angle["buckets"]["min"][0], std::min(a1, a2));
  EXPECT_NEAR(angle["buckets"]["mean"][0].get<double>(), (a1 + a2) / 2, 1e-12);
  const Response csv = get("/api/v1/trends?figure=full_band&unit=CCD&axis=x&format=csv");
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  // full_band has no interval yet: its bounds' cells are empty.
  EXPECT_EQ(
      csv.body.rfind("orbit,start,full_band,full_band_lower,full_band_upper\n1,2026-01-01T", 0), 0u)
      << csv.body;
  EXPECT_NE(csv.body.find(",,\n"), std::string::npos) << csv.body;
  bool named = false;
  for (const auto& [k, v] : csv.headers)
    named = named || (k == "Content-Disposition" &&
                      v.find("staracc-trend-full_band-CCD-x.csv") != std::string::npos);
  EXPECT_TRUE(named);
  for (const char* bad : {"figure=sharpness", "figure=nea&axis=x", "figure=nea&unit=APS&axis=w",
                          "figure=angle_raw&axis=x", "figure=nea&unit=APS&axis=x&bucket=10",
                          "figure=nea&unit=APS&axis=x&format=xml"}) {
    EXPECT_EQ(get(std::string("/api/v1/trends?") + bad).status, 400) << bad;
  }
}

TEST_F(Api, TheOrbitListAsCsvHasARowPerOrbitAndItsNextPageInALink) {
  const Response r = get("/api/v1/orbits?format=csv&limit=2&order=desc");
  ASSERT_EQ(r.status, 200) << r.body;
  std::istringstream lines(r.body);
  std::string head, first, second, more;
  std::getline(lines, head);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_FALSE(std::getline(lines, more));
  EXPECT_EQ(
      head.rfind("orbit,id,start,end,closed,job,APS_nea_x,APS_nea_x_lower,APS_nea_x_upper,", 0), 0u)
      << head;
  EXPECT_EQ(first.rfind("3,3,", 0), 0u) << first;
  EXPECT_EQ(second.rfind("2,2,2026-01-01T", 0), 0u) << second;
  EXPECT_EQ(std::count(head.begin(), head.end(), ','),
            std::count(second.begin(), second.end(), ','));
  // Orbit 2's APS NEA x and its interval, as its headline has them.
  std::vector<std::string> cells;
  for (std::istringstream row(second); std::getline(row, more, ',');) cells.push_back(more);
  const json h = body(get("/api/v1/orbits?limit=2&order=desc"))["orbits"][1]["headline"];
  ASSERT_GE(cells.size(), 9u);
  EXPECT_DOUBLE_EQ(std::stod(cells[6]), h["APS"]["nea"]["x"].get<double>());
  EXPECT_DOUBLE_EQ(std::stod(cells[7]), h["APS"]["nea"]["interval"]["x"]["lower"].get<double>());
  EXPECT_DOUBLE_EQ(std::stod(cells[8]), h["APS"]["nea"]["interval"]["x"]["upper"].get<double>());
  std::string link;
  for (const auto& [k, v] : r.headers) {
    if (k == "Link") link = v;
  }
  EXPECT_EQ(link.rfind("</api/v1/orbits?format=csv&limit=2&order=desc&cursor=", 0), 0u) << link;
  EXPECT_NE(link.find(">; rel=\"next\""), std::string::npos) << link;
}

// The console's figure list and the trends' figures are the catalogue's, with the
// limits of this daemon's rules; the OpenAPI document names the same figures.
TEST_F(Api, TheFiguresAreTheCataloguesWithTheirRulesLimits) {
  const json list = body(get("/api/v1/figures"))["figures"];
  const auto catalogue = analysis::figures();
  ASSERT_EQ(list.size(), catalogue.size()) << list.dump();
  json names = json::array();
  for (std::size_t i = 0; i < list.size(); ++i) {
    EXPECT_EQ(list[i]["name"], catalogue[i].name);
    EXPECT_EQ(list[i]["json_pointer"], catalogue[i].json_pointer);
    EXPECT_EQ(list[i]["interval_pointer"].is_null(), catalogue[i].interval_pointer.empty());
    names.push_back(catalogue[i].name);
  }
  EXPECT_EQ(list[0]["name"], "nea");
  EXPECT_EQ(list[0]["scope"], "unit");
  EXPECT_EQ(list[0]["axes"], json::array({"x", "y", "z"}));
  EXPECT_EQ(list[0]["limit"]["z"], 35.0);
  EXPECT_EQ(list[0]["metric"]["family"], "staracc_orbit_figure_arcsec");
  const auto figure = [&list](const char* name) {
    return *std::find_if(list.begin(), list.end(),
                         [name](const json& f) { return f["name"] == name; });
  };
  EXPECT_TRUE(figure("nea_detrended")["limit"].is_null());  // its rule is off by default
  EXPECT_EQ(figure("nea_detrended")["rule_enabled"], false);
  EXPECT_EQ(figure("angle_aligned")["list_key"], "angle_aligned_3sigma");
  EXPECT_TRUE(figure("angle_aligned")["limit"].is_number());
  EXPECT_EQ(figure("full_band")["scope"], "unit_of_pair");
  EXPECT_TRUE(figure("relative")["rule"].is_null());
  EXPECT_EQ(figure("nea")["interval_pointer"], "/units/{unit}/nea/interval/{axis}");
  // Each interval is at its place in a stored result, around its figure.
  const json orbit = body(get("/api/v1/orbits/1"))["result"];
  const json& at = orbit["units"]["APS"]["nea"];
  EXPECT_LT(at["interval"]["x"]["lower"].get<double>(), at["x"].get<double>());
  EXPECT_GT(at["interval"]["x"]["upper"].get<double>(), at["x"].get<double>());
  EXPECT_GT(at["interval"]["x"]["effective_samples"].get<double>(), 100.0);
  const json doc = body(get("/api/v1/openapi.json"));
  EXPECT_EQ(doc["paths"]["/api/v1/trends"]["get"]["parameters"][0]["schema"]["enum"], names);
  // Each figure's trend is served, and is the stored figure at its place.
  const json stored = json::parse(service_->store().jobs().find(2).value()->result_json);
  for (const analysis::Figure& f : catalogue) {
    std::string q = "/api/v1/trends?figure=" + std::string(f.name);
    const std::string unit = f.scope == analysis::FigureScope::kPair ? "" : "CCD";
    if (!unit.empty()) q += "&unit=" + unit;
    if (f.per_axis) q += "&axis=y";
    const json t = body(get(q));
    ASSERT_EQ(t["orbits"]["orbit"].size(), 2u) << f.name;
    // A figure that is only its upper bound there (lsfe_corrected) is null, and its
    // bound is given.
    const std::string axis = f.per_axis ? "y" : "";
    if (const auto want = report::figure_at(stored, f, unit, axis)) {
      EXPECT_EQ(t["orbits"]["value"][1].get<double>(), *want) << f.name;
    } else {
      EXPECT_TRUE(t["orbits"]["value"][1].is_null()) << f.name;
      EXPECT_EQ(t["orbits"]["upper"][1].get<double>(),
                report::interval_at(stored, f, unit, axis).value().upper)
          << f.name;
    }
  }
  EXPECT_EQ(get("/api/v1/figures?unit=APS").status, 400);
}

TEST_F(Api, TheAlertRulesAreServedWithTheirLimits) {
  const json rules = body(get("/api/v1/alert-rules"))["rules"];
  const auto nea =
      std::find_if(rules.begin(), rules.end(), [](const json& r) { return r["name"] == "nea"; });
  ASSERT_NE(nea, rules.end()) << rules.dump();
  EXPECT_EQ((*nea)["enabled"], true);
  EXPECT_EQ((*nea)["unit"], "arcsec");
  EXPECT_EQ((*nea)["direction"], "above");
  // The ICD's specification, from the mission dictionary.
  EXPECT_EQ((*nea)["thresholds"]["x"]["limit"], 5.0);
  EXPECT_EQ((*nea)["thresholds"]["z"]["limit"], 35.0);
  EXPECT_EQ(get("/api/v1/alert-rules?x=1").status, 400);
}

TEST_F(Api, AnOrbitsResultIsTheStoredJobOutput) {
  const Response r = get("/api/v1/orbits/1");
  ASSERT_EQ(r.status, 200);
  const json j = body(r);
  EXPECT_EQ(j["orbit"]["number"], 1);
  EXPECT_EQ(j["job"]["state"], "done");
  EXPECT_EQ(j["result"], json::parse(service_->store().jobs().find(1).value()->result_json));
  EXPECT_EQ(j["limits"]["unit"], "arcsec");
  EXPECT_EQ(j["limits"]["nea"]["z"], 35.0);
  EXPECT_EQ(j["limits"]["angle_3sigma"], 12.5);
  EXPECT_EQ(get("/api/v1/orbits/99").status, 404);
  const Response bad = get("/api/v1/orbits/one");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(body(bad)["error"]["code"], "bad_parameter");
}

// METHODS §7's residuals δ for plotting: the job's engine on the orbit's stored data,
// so their 3σ is the stored result's; decimated, each bucket keeps its extremes.
TEST_F(Api, AnOrbitsRelativeResidualsAreTheSeriesItsFiguresCameFrom) {
  const Response r = get("/api/v1/orbits/1/series?kind=relative");
  ASSERT_EQ(r.status, 200) << r.body;
  const json whole = body(r);
  EXPECT_EQ(whole["orbit"], 1);
  ASSERT_EQ(whole["series"].size(), 1u);
  const json j = whole["series"][0];
  EXPECT_EQ(j["kind"], "relative");
  EXPECT_TRUE(j["tracker"].is_null());
  EXPECT_EQ(j["frame"], "APS");
  EXPECT_TRUE(j["reason"].is_null());
  const std::size_t n = j["points"];
  ASSERT_GT(n, 2000u);  // an orbit at 2 s
  ASSERT_EQ(j["returned"], n);
  const json& x = j["x"];
  ASSERT_EQ(x.size(), n);
  ASSERT_EQ(j["time_unix"].size(), n);
  double mean = 0, var = 0;
  for (const auto& v : x) mean += v.get<double>();
  mean /= static_cast<double>(n);
  for (const auto& v : x) var += (v.get<double>() - mean) * (v.get<double>() - mean);
  const json stored = json::parse(service_->store().jobs().find(1).value()->result_json);
  EXPECT_NEAR(3 * std::sqrt(var / static_cast<double>(n - 1)),
              stored["relative"]["three_sigma"]["x"].get<double>(), 1e-9);

  const json cut = body(get("/api/v1/orbits/1/series?kind=relative&max_points=60"))["series"][0];
  EXPECT_EQ(cut["points"], n);
  EXPECT_LE(cut["returned"].get<std::size_t>(), 60u);
  EXPECT_EQ(cut["x"].size(), cut["returned"].get<std::size_t>());
  for (const char* axis : {"x", "y", "z"}) {
    auto extremes = [](const json& a) {
      double lo = 1e300, hi = -1e300;
      for (const auto& v : a) {
        lo = std::min(lo, v.get<double>());
        hi = std::max(hi, v.get<double>());
      }
      return std::pair{lo, hi};
    };
    EXPECT_EQ(extremes(cut[axis]), extremes(j[axis])) << axis;  // the spikes stay
  }
  const json& t = cut["time_unix"];
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i - 1], t[i]);

  EXPECT_EQ(get("/api/v1/orbits/1/series").status, 400);  // kind is required
  EXPECT_EQ(body(get("/api/v1/orbits/1/series?kind=,"))["error"]["code"], "bad_parameter");
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=spectrum").status, 400);
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=relative,nea,relative").status, 400);
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=relative&max_points=5").status, 400);
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=relative&every=2").status, 400);
  EXPECT_EQ(get("/api/v1/orbits/99/series?kind=relative").status, 404);
  EXPECT_EQ(post("/api/v1/orbits/1/series?kind=relative").status, 405);
}

// What the engine computes goes to the server's analysis pool, off the I/O threads.
// 3σ of a column as METHODS fixes it: 3 × the sample standard deviation (N − 1).
double three_sigma(const json& column) {
  double mean = 0, var = 0;
  for (const auto& v : column) mean += v.get<double>();
  mean /= static_cast<double>(column.size());
  for (const auto& v : column) var += (v.get<double>() - mean) * (v.get<double>() - mean);
  return 3 * std::sqrt(var / static_cast<double>(column.size() - 1));
}

// The series of Fig. 2 and 3 of a unit: each is the job's own, so the stored figures
// are their 3σ, their counts and their extremes.
TEST_F(Api, AUnitsSeriesAreTheOnesItsFiguresCameFrom) {
  const json stored =
      json::parse(service_->store().jobs().find(1).value()->result_json)["units"]["CCD"];
  auto series = [&](const std::string& kind) {
    const Response r = get("/api/v1/orbits/1/series?kind=" + kind + "&unit=CCD");
    EXPECT_EQ(r.status, 200) << kind << ": " << r.body;
    json j = body(r)["series"][0];
    EXPECT_EQ(j["kind"], kind);
    EXPECT_EQ(j["tracker"], "CCD");
    EXPECT_EQ(j["frame"], "CCD");
    EXPECT_EQ(j["returned"], j["points"]);
    return j;
  };
  const json nea = series("nea");
  EXPECT_EQ(nea["columns"], json::array({"x", "y", "z"}));
  EXPECT_EQ(nea["points"], stored["nea"]["samples"]);  // the increments the 3σ is of
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_NEAR(three_sigma(nea[axis]), stored["nea"][axis].get<double>(), 1e-9) << axis;
  }
  const json residuals = series("residuals");
  EXPECT_EQ(residuals["points"], stored["total"]["samples"]);
  EXPECT_NEAR(three_sigma(residuals["z"]), stored["total"]["z"].get<double>(), 1e-9);

  const json attitude = series("attitude");
  EXPECT_EQ(attitude["columns"], json::array({"q0", "q1", "q2", "q3", "valid"}));
  EXPECT_EQ(attitude["points"], stored["samples"]);
  const double q0 = attitude["q0"][0], q1 = attitude["q1"][0], q2 = attitude["q2"][0],
               q3 = attitude["q3"][0];
  EXPECT_NEAR(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3, 1.0, 1e-6);

  const json stars = series("stars");
  EXPECT_EQ(stars["columns"], json::array({"detected", "guide", "attitude", "gray_dn"}));
  double most = 0;
  for (const auto& v : stars["attitude"]) most = std::max(most, v.get<double>());
  EXPECT_EQ(most, stored["stars"]["attitude"]["max"].get<double>());
  const json temperatures = series("temperatures");
  double lowest = 1e300;
  for (const auto& v : temperatures["mount_c"]) lowest = std::min(lowest, v.get<double>());
  EXPECT_EQ(lowest, stored["health"]["mount_temp_c"]["min"].get<double>());

  const Response other = get("/api/v1/orbits/1/series?kind=nea&unit=WFI");
  EXPECT_EQ(other.status, 400);
  EXPECT_NE(other.body.find("no samples of 'WFI'"), std::string::npos) << other.body;
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=relative&unit=CCD").status, 400);
  const json cut =
      body(get("/api/v1/orbits/1/series?kind=stars&unit=CCD&max_points=80"))["series"][0];
  EXPECT_LE(cut["returned"].get<std::size_t>(), 80u);
  double cut_most = 0;
  for (const auto& v : cut["attitude"]) cut_most = std::max(cut_most, v.get<double>());
  EXPECT_EQ(cut_most, most);  // each bucket keeps each column's extremes
}

// One request for every series of a page: kinds in the order asked, each per-unit
// kind for every unit (or the units named), all on one load of the orbit, each with
// the argument of latitude at its times.
TEST_F(Api, OneRequestGivesSeveralKindsForEveryUnitWithTheArgumentOfLatitude) {
  const Response r = get("/api/v1/orbits/1/series?kind=nea,angle,stars");
  ASSERT_EQ(r.status, 200) << r.body;
  const json whole = body(r);
  const json& series = whole["series"];
  std::vector<std::string> got;
  for (const json& one : series) {
    got.push_back(one["kind"].get<std::string>() + ":" +
                  (one["tracker"].is_null() ? "pair" : one["tracker"].get<std::string>()));
    ASSERT_EQ(one["arg_lat_deg"].size(), one["time_unix"].size()) << got.back();
  }
  EXPECT_EQ(got, (std::vector<std::string>{"nea:APS", "nea:CCD", "angle:pair", "stars:APS",
                                           "stars:CCD"}));
  // The argument of latitude rises with time over the orbit, and at the dual samples'
  // times it is theirs (the orbit starts at its ascending node).
  const json& u = series[0]["arg_lat_deg"];
  for (std::size_t i = 1; i < u.size(); ++i) ASSERT_LT(u[i - 1], u[i]) << i;
  EXPECT_GE(u[0].get<double>(), 0.0);
  EXPECT_LE(u.back().get<double>(), 361.0);
  const auto dual = service_->store().samples().load_interval(0, 1e12).value().dual;
  ASSERT_FALSE(dual.empty());
  const json& angle = series[2];
  const json& t = angle["time_unix"];
  std::size_t matched = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (const auto& d : dual) {
      if (d.time != t[i].get<double>()) continue;
      EXPECT_NEAR(angle["arg_lat_deg"][i].get<double>(), d.arg_lat_deg, 1e-9);
      ++matched;
    }
  }
  EXPECT_EQ(matched, t.size());

  const json only = body(get("/api/v1/orbits/1/series?kind=nea&unit=CCD"));
  ASSERT_EQ(only["series"].size(), 1u);
  EXPECT_EQ(only["series"][0]["x"], series[1]["x"]);
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=angle&unit=CCD").status, 400);
}

// Fig. 4: the angle over the orbit, raw and aligned, as α − nominal; their 3σ are the
// stored figures.
TEST_F(Api, TheAngleSeriesIsRawAndAlignedWithTheStoredThreeSigma) {
  const json j = body(get("/api/v1/orbits/1/series?kind=angle"))["series"][0];
  EXPECT_EQ(j["columns"], json::array({"raw", "aligned"}));
  EXPECT_EQ(j["unit"], "arcsec from the nominal angle");
  const json stored = json::parse(service_->store().jobs().find(1).value()->result_json)["angle"];
  EXPECT_EQ(j["points"], stored["samples"]);
  EXPECT_NEAR(three_sigma(j["raw"]), stored["angle_3sigma"].get<double>(), 1e-6);
  json aligned = json::array();
  for (const auto& v : j["aligned"]) {
    if (!v.is_null()) aligned.push_back(v);
  }
  EXPECT_EQ(aligned.size(), stored["aligned"]["samples"].get<std::size_t>());
  EXPECT_NEAR(three_sigma(aligned), stored["aligned"]["angle_3sigma"].get<double>(), 1e-6);
}

// Paper Fig. 2's other axis: through a node (359° to 1°) and over a gap of a whole
// orbit and a bit, u keeps rising; without dual samples, METHODS §5's clock from the
// interval's start.
TEST(ArgumentOfLatitudeAxis, RisesThroughNodesAndGapsAndFollowsTheClockWithoutDualSamples) {
  analysis::AngleOptions clock;
  clock.orbit_period_s = 5700;
  clock.node_unix = 1000;
  auto dual_at = [](double t, double u) {
    telemetry::DualSample d;
    d.time = t;
    d.arg_lat_deg = u;
    return d;
  };
  const double deg_per_s = 360.0 / 5700;
  const std::vector<telemetry::DualSample> dual = {
      dual_at(0, 358), dual_at(16, 358 + 16 * deg_per_s - 360),
      dual_at(16 + 5700 + 32, 358 + (16 + 32) * deg_per_s - 360)};  // an orbit later
  const ArgumentOfLatitude u(dual, clock, 0);
  EXPECT_DOUBLE_EQ(u.at(0), 358);
  EXPECT_NEAR(u.at(8), 358 + 8 * deg_per_s, 1e-9);                         // across the node
  EXPECT_NEAR(u.at(16 + 5700 + 32), 358 + (5700 + 48) * deg_per_s, 1e-9);  // not a turn short
  EXPECT_NEAR(u.at(-10), 358 - 10 * deg_per_s, 1e-9);                      // before the first
  const ArgumentOfLatitude by_clock({}, clock, 1000 + 2.5 * 5700);
  EXPECT_NEAR(by_clock.at(1000 + 2.5 * 5700), 180, 1e-9);
  EXPECT_NEAR(by_clock.at(1000 + 3.75 * 5700), 630, 1e-9);  // on past the node, no wrap
}

TEST(ApiRouting, AnalysesSeriesAndSamplePagesAreComputedOtherReadsAreNot) {
  auto computed = [](const char* method, const char* target) {
    return is_computed({method, target, "", "", ""});
  };
  EXPECT_TRUE(computed("POST", "/api/v1/analyses"));
  EXPECT_TRUE(computed("GET", "/api/v1/orbits/3/series?kind=relative"));
  EXPECT_TRUE(computed("GET", "/api/v1/orbits/x/series"));  // the handler says 400, there
  EXPECT_FALSE(computed("GET", "/api/v1/orbits/3"));
  EXPECT_FALSE(computed("GET", "/api/v1/analyses"));
  EXPECT_FALSE(computed("POST", "/api/v1/orbits/3/reprocess"));
  EXPECT_FALSE(computed("GET", "/api/v1/orbits/3/series/extra"));
  // A page of samples (up to 1.5 MB) is off the I/O threads too.
  EXPECT_TRUE(computed("GET", "/api/v1/units/APS/samples?format=csv&limit=10000"));
  EXPECT_FALSE(computed("GET", "/api/v1/units"));
  EXPECT_FALSE(computed("GET", "/api/v1/orbits/3/samples"));
}

TEST_F(Api, UnknownOrMalformedParametersAre400WithTheParameterNamed) {
  const Response unknown = get("/api/v1/orbits?form=2026-01-01");
  EXPECT_EQ(unknown.status, 400);
  EXPECT_NE(body(unknown)["error"]["message"].get<std::string>().find("form"), std::string::npos);
  const Response time = get("/api/v1/orbits?from=yesterday");
  EXPECT_EQ(time.status, 400);
  EXPECT_NE(body(time)["error"]["message"].get<std::string>().find("from"), std::string::npos);
  EXPECT_EQ(get("/api/v1/orbits?limit=0").status, 400);
  EXPECT_EQ(get("/api/v1/jobs?state=sleeping").status, 400);
  EXPECT_EQ(get("/api/v1/nothing").status, 404);
  EXPECT_EQ(handle_request({"DELETE", "/api/v1/orbits/1", "", "", ""}, *service_, options_).status,
            405);
}

TEST_F(Api, ReprocessNeedsAnAdminToken) {
  EXPECT_EQ(post("/api/v1/orbits/1/reprocess").status, 202);
  EXPECT_EQ(service_->store().jobs().find(1).value()->state, store::JobState::kQueued);
  EXPECT_EQ(post("/api/v1/orbits/99/reprocess").status, 404);
  const Response none = post("/api/v1/orbits/1/reprocess", "", "");
  EXPECT_EQ(none.status, 401);
  ASSERT_EQ(none.headers.size(), 1u);
  EXPECT_EQ(none.headers[0].first, "WWW-Authenticate");
  EXPECT_EQ(none.headers[0].second, "Bearer realm=\"staracc\"");
  const Response wrong = post("/api/v1/orbits/1/reprocess", "", "Bearer wrong-token-0123456789");
  EXPECT_EQ(wrong.status, 401);
  EXPECT_NE(wrong.headers[0].second.find("invalid_token"), std::string::npos);
  const Response operate = post("/api/v1/orbits/1/reprocess", "", "Bearer anna-token-0123456789");
  EXPECT_EQ(operate.status, 403);
  EXPECT_NE(operate.headers[0].second.find("insufficient_scope"), std::string::npos);
  EXPECT_EQ(post("/api/v1/orbits/1/reprocess", "", "bEaReR admin-token-0123456789").status,
            202);                                  // any case
  EXPECT_EQ(get("/api/v1/orbits/1").status, 200);  // reads are open unless configured
}

TEST_F(Api, WithoutTokensTheApiIsReadOnly) {
  const ApiOptions none;
  const Response r =
      handle_request({"POST", "/api/v1/orbits/1/reprocess", "", "Bearer x", ""}, *service_, none);
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(r.body.find("read-only"), std::string::npos);
  EXPECT_EQ(r.headers.at(0).first, "WWW-Authenticate");
  EXPECT_EQ(handle_request({"GET", "/api/v1/orbits", "", "", ""}, *service_, none).status, 200);
  ApiOptions reads = options_;
  reads.access.tokens_for_reads = true;
  EXPECT_EQ(handle_request({"GET", "/api/v1/orbits", "", "", ""}, *service_, reads).status, 401);
  EXPECT_EQ(handle_request({"GET", "/metrics", "", "", ""}, *service_, reads).status, 401);
  EXPECT_EQ(handle_request({"GET", "/api/v1/orbits", "", "Bearer read-token-0123456789", ""},
                           *service_, reads)
                .status,
            200);
  EXPECT_EQ(handle_request({"GET", "/healthz", "", "", ""}, *service_, reads).status,
            200);  // for the supervisor
}

TEST_F(Api, AnAnonymousClientLearnsNoMissionNames) {
  // With tokens_for_reads the 401 comes before any mission is looked up: a mission the
  // store lacks and one it has answer alike.
  ApiOptions reads = options_;
  reads.access.tokens_for_reads = true;
  for (const char* target : {"/api/v1/orbits?mission=Nope", "/api/v1/orbits?mission=PuJiang-1",
                             "/metrics?mission=Nope"}) {
    EXPECT_EQ(handle_request({"GET", target, "", "", ""}, *service_, reads).status, 401) << target;
  }
  EXPECT_EQ(
      handle_request({"GET", "/api/v1/orbits?mission=Nope", "", "Bearer read-token-0123456789", ""},
                     *service_, reads)
          .status,
      404);
}

TEST_F(Api, HealthAndReadinessSayWhatStandsInTheWay) {
  EXPECT_EQ(get("/readyz").status, 200);
  EXPECT_EQ(body(get("/readyz"))["status"], "ok");
  // Behind, not failing: ready no, live yes.
  service_->health_now.not_ready = {"the store writer is behind"};
  EXPECT_EQ(get("/healthz").status, 200);
  Response r = get("/readyz");
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(body(r)["status"], "not_ready");
  EXPECT_EQ(body(r)["problems"], json::array({"the store writer is behind"}));
  // Failing: both 503, the failing reasons first.
  service_->health_now.failing = {"the store cannot be written"};
  r = get("/healthz");
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(body(r)["status"], "failing");
  EXPECT_EQ(body(r)["problems"], json::array({"the store cannot be written"}));
  EXPECT_EQ(body(get("/readyz"))["problems"],
            json::array({"the store cannot be written", "the store writer is behind"}));
  EXPECT_EQ(handle_request({"POST", "/readyz", "", "", ""}, *service_, options_).status, 405);
}

TEST(Access, TheTokensFileIsStrictAndItsSecretsLong) {
  EXPECT_TRUE(
      parse_access(R"({"tokens": [{"name": "a", "role": "admin", "token": "0123456789abcdef"}]})",
                   "t.json")
          .ok());
  auto refused = [](const std::string& text) {
    const auto r = parse_access(text, "t.json");
    return r.ok() ? std::string("(accepted)") : r.error();
  };
  EXPECT_NE(refused(R"({"tokens": [{"name": "a", "role": "admin", "token": "short"}]})")
                .find("tokens[0].token: must be 16"),
            std::string::npos);
  EXPECT_NE(refused(R"({"tokens": [{"name": "a", "role": "root", "token": "0123456789abcdef"}]})")
                .find("tokens[0].role"),
            std::string::npos);
  EXPECT_NE(refused(R"({"tokens": [], "token": "x"})").find("token: unknown key"),
            std::string::npos);
  EXPECT_NE(refused(R"({"tokens": [{"name": "a", "role": "read", "token": "0123456789abcdef"},
                                   {"name": "a", "role": "read", "token": "0123456789abcdeg"}]})")
                .find("appears twice"),
            std::string::npos);
  EXPECT_NE(
      refused(R"({"tokens": [{"name": "a\nb", "role": "read", "token": "0123456789abcdef"}]})")
          .find("printable"),
      std::string::npos);
  Access a =
      parse_access(R"({"tokens": [{"name": "a", "role": "operate", "token": "0123456789abcdef"}]})",
                   "t")
          .value();
  EXPECT_EQ(authenticate(a, "Bearer 0123456789abcdef")->name, "a");
  EXPECT_EQ(authenticate(a, "bearer 0123456789abcdef")->role, Role::kOperate);
  EXPECT_FALSE(authenticate(a, "Bearer 0123456789abcde"));
  EXPECT_FALSE(authenticate(a, "Bearer 0123456789abcdefg"));
  EXPECT_FALSE(authenticate(a, "Basic 0123456789abcdef"));
  EXPECT_FALSE(authenticate(a, ""));
}

TEST_F(Api, AnalysesOfAnyIntervalHaveTheResultShape) {
  const Response r =
      post("/api/v1/analyses", R"({"from": "2026-01-01T00:10:00Z", "to": "2026-01-01T00:40:00Z"})");
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body(r);
  EXPECT_EQ(j["interval"]["from"], "2026-01-01T00:10:00.000Z");
  EXPECT_TRUE(j["units"]["CCD"]["nea"]["x"].is_number());
  EXPECT_EQ(post("/api/v1/analyses", "{").status, 400);
  EXPECT_EQ(post("/api/v1/analyses", R"({"from": "2026-01-01T00:10:00Z"})").status, 400);
  EXPECT_EQ(
      post("/api/v1/analyses", R"({"from": "2026-01-02T00:00:00Z", "to": "2026-01-01T00:00:00Z"})")
          .status,
      400);
  EXPECT_EQ(
      post("/api/v1/analyses", R"({"from": "2026-01-01T00:00:00Z", "to": "2026-03-01T00:00:00Z"})")
          .status,
      400);
  // The query strings' time forms: unix seconds as a number or as text give the same.
  const Response unix_number =
      post("/api/v1/analyses", R"({"from": 1767226200, "to": "1767228000"})");
  ASSERT_EQ(unix_number.status, 200) << unix_number.body;
  EXPECT_EQ(body(unix_number), j);
  EXPECT_EQ(post("/api/v1/analyses", R"({"from": true, "to": 1767228000})").status, 400);
}

TEST_F(Api, AWrongMethodIs405WithTheMethodsThePathTakes) {
  const auto allow = [](const Response& r) {
    for (const auto& [name, value] : r.headers) {
      if (name == "Allow") return value;
    }
    return std::string("(none)");
  };
  const Response put = handle_request({"PUT", "/api/v1/orbits", "", "", ""}, *service_, options_);
  EXPECT_EQ(put.status, 405);
  EXPECT_EQ(allow(put), "GET, HEAD");
  const Response get_reprocess = get("/api/v1/orbits/1/reprocess");
  EXPECT_EQ(get_reprocess.status, 405);
  EXPECT_EQ(allow(get_reprocess), "POST");
  EXPECT_EQ(allow(get("/api/v1/analyses")), "POST");
  EXPECT_EQ(allow(get("/api/v1/alerts/1/ack")), "POST");
  const Response options =
      handle_request({"OPTIONS", "/api/v1/orbits", "", "", ""}, *service_, options_);
  EXPECT_EQ(options.status, 204);
  EXPECT_EQ(allow(options), "GET, HEAD, OPTIONS");  // the path's own methods
  EXPECT_EQ(
      allow(handle_request({"OPTIONS", "/api/v1/alerts/1/ack", "", "", ""}, *service_, options_)),
      "POST, OPTIONS");
}

// The routing table and the OpenAPI document name the same endpoints, each with the
// same methods; the computed ones are the analyses, series and sample pages.
TEST(ApiRouting, TheRoutingTableIsTheOpenApiDocumentsEndpoints) {
  const json doc = json::parse(openapi_document());
  std::set<std::string> documented, routed, heavy;
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      std::transform(m.begin(), m.end(), m.begin(),
                     [](unsigned char c) { return std::toupper(c); });
      documented.insert(m + " " + path);
    }
  }
  for (const Endpoint& e : endpoints()) {
    EXPECT_TRUE(routed.insert(std::string(e.method) + " " + std::string(e.pattern)).second)
        << e.pattern << " is routed twice";
    if (e.heavy) heavy.insert(std::string(e.method) + " " + std::string(e.pattern));
  }
  EXPECT_EQ(routed, documented);
  EXPECT_EQ(heavy, (std::set<std::string>{"POST /api/v1/analyses", "GET /api/v1/orbits/{n}/series",
                                          "GET /api/v1/units/{name}/samples"}));
}

TEST_F(Api, BrowsersOfTheConfiguredOriginsMayReadTheApiAndNoOthers) {
  ApiOptions cors = options_;
  cors.cors_origins = {"https://grafana.example:3000"};
  Request from_grafana{"GET", "/healthz", "", "", "", "https://grafana.example:3000"};
  const Response allowed = handle_request(from_grafana, *service_, cors);
  EXPECT_EQ(header(allowed, "Access-Control-Allow-Origin"), "https://grafana.example:3000");
  EXPECT_EQ(header(allowed, "Vary"), "Origin");
  Request elsewhere{"GET", "/healthz", "", "", "", "https://evil.example"};
  EXPECT_EQ(header(handle_request(elsewhere, *service_, cors), "Access-Control-Allow-Origin"), "");
  // The browser's preflight before a POST with a token.
  Request preflight{"OPTIONS", "/api/v1/alerts/1/ack", "", "", "", "https://grafana.example:3000"};
  const Response pre = handle_request(preflight, *service_, cors);
  EXPECT_EQ(pre.status, 204);
  EXPECT_EQ(header(pre, "Access-Control-Allow-Headers"), "Authorization, Content-Type");
  EXPECT_EQ(header(pre, "Access-Control-Allow-Origin"), "https://grafana.example:3000");
  // Without cors_origins nothing is said about origins at all.
  EXPECT_EQ(header(handle_request(from_grafana, *service_, options_), "Vary"), "");
}

TEST_F(Api, UnitsAndTheirSamplesAsJsonAndCsv) {
  const json units = body(get("/api/v1/units"));
  ASSERT_EQ(units["units"].size(), 2u);
  EXPECT_EQ(units["units"][0]["name"], "APS");
  const json page = body(get("/api/v1/units/APS/samples?limit=3"));
  ASSERT_EQ(page["samples"].size(), 3u);
  const json next = body(
      get("/api/v1/units/APS/samples?limit=3&cursor=" + page["next_cursor"].get<std::string>()));
  EXPECT_GT(next["samples"][0]["t"].get<double>(), page["samples"][2]["t"].get<double>());
  // Each attitude sample with its star counts, temperatures and gray value.
  const json& aux = page["samples"][0]["aux"];
  EXPECT_TRUE(aux["stars"]["attitude"].is_number()) << aux;
  EXPECT_TRUE(aux["mount_temp_c"].is_number()) << aux;
  const Response csv =
      get("/api/v1/units/CCD/samples?limit=2&format=csv&from=2026-01-01T00:00:00Z");
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  const std::string head =
      "unit,time,q0,q1,q2,q3,valid,mode,detected,guide,attitude_stars,mount_temp_c,"
      "detector_temp_c,gray_dn\nCCD,";
  EXPECT_EQ(csv.body.rfind(head, 0), 0u) << csv.body;
  EXPECT_EQ(csv.body.find('#'), std::string::npos) << csv.body;  // no trailing comment
  // The next page in a Link header, with the query as it was.
  const std::string link = header(csv, "Link");
  EXPECT_EQ(link.rfind("</api/v1/units/CCD/samples?format=csv&from=2026-01-01T00%3A00%3A00Z&limit=2"
                       "&cursor=",
                       0),
            0u)
      << link;
  EXPECT_NE(link.find(">; rel=\"next\""), std::string::npos) << link;
  // A page in CSV reads back into the samples `staracc analyze --csv` takes.
  std::istringstream in(csv.body);
  const auto back = csv::read_samples(in, "page.csv");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back.value()[0].attitude.size(), 2u);
  ASSERT_EQ(back.value()[0].aux.size(), 2u);
  EXPECT_TRUE(back.value()[0].aux[0].stars);
  EXPECT_EQ(get("/api/v1/units/XYZ/samples").status, 404);
  EXPECT_EQ(get("/api/v1/units/APS/samples?format=xml").status, 400);
}

// #29: a number two orbits have (an older archive, an on-board reset) is a 409 that
// lists both with the id that names each; "@ID" names one whatever the store holds.
TEST_F(Api, AnOrbitNumberTwoOrbitsHaveIsA409WithTheCandidatesAndAnIdNamesOne) {
  store::Store& st = service_->primary_store();
  const auto mission = mission::default_mission().value();
  sim::Scenario older = sim::pujiang1_scenario(1.2, 5);  // orbits 1 and 2, a month before
  older.start_time -= 31 * 86400.0;
  older.node_epoch = older.start_time;
  ingest(st, mission, older, "older.cadu");
  ASSERT_TRUE(st.orbits().refresh(jobs::orbit_rules(mission, 5), 0).ok());

  const Response r = get("/api/v1/orbits/1");
  EXPECT_EQ(r.status, 409);
  const json b = body(r);
  EXPECT_EQ(b["error"]["code"], "ambiguous_orbit");
  ASSERT_EQ(b["error"]["candidates"].size(), 2u);
  const json older_one = b["error"]["candidates"][0];
  EXPECT_EQ(older_one["number"], 1);
  EXPECT_LT(older_one["start"].get<std::string>(),
            b["error"]["candidates"][1]["start"].get<std::string>());
  const std::string ref = older_one["ref"];
  EXPECT_EQ(ref, "@" + std::to_string(older_one["id"].get<int>()));
  const Response one = get("/api/v1/orbits/" + ref);
  ASSERT_EQ(one.status, 200);
  EXPECT_EQ(body(one)["orbit"]["id"], older_one["id"]);
  EXPECT_EQ(body(one)["orbit"]["start"], older_one["start"]);
  EXPECT_EQ(get("/api/v1/orbits/3").status, 200);  // January's alone
  EXPECT_EQ(get("/api/v1/orbits/@99999").status, 404);
  EXPECT_EQ(get("/api/v1/orbits/@x").status, 400);
  EXPECT_EQ(get("/api/v1/orbits/1/series?kind=nea").status, 409);
  const Response series = get("/api/v1/orbits/" + ref + "/series?kind=nea&unit=APS");
  ASSERT_EQ(series.status, 200);
  EXPECT_EQ(body(series)["orbit_id"], older_one["id"]);
  EXPECT_EQ(post("/api/v1/orbits/1/reprocess").status, 409);
  // The list is in time order, the older orbits first, each with its id.
  const json list = body(get("/api/v1/orbits?limit=2"));
  EXPECT_EQ(list["orbits"][0]["id"], older_one["id"]);
  EXPECT_EQ(list["orbits"][1]["number"], 2);
  const json next =
      body(get("/api/v1/orbits?limit=2&cursor=" + list["next_cursor"].get<std::string>()));
  // The month between is shown as the orbits it lacks: a row of its own, at the head
  // of the page that follows December's last orbit.
  ASSERT_TRUE(next["orbits"][0].contains("gap")) << next["orbits"][0].dump();
  const json& gap = next["orbits"][0]["gap"];
  EXPECT_EQ(gap["after_id"], list["orbits"][1]["id"]);
  EXPECT_EQ(gap["to"], next["orbits"][1]["start"]);
  const double month = parse_time(gap["to"].get<std::string>()).value() -
                       parse_time(list["orbits"][1]["start"].get<std::string>()).value();
  EXPECT_EQ(gap["missing_orbits"], std::llround(month / 5700) - 1);
  EXPECT_EQ(next["orbits"][1]["number"], 1);  // January's
  EXPECT_GT(next["orbits"][1]["start"].get<std::string>(),
            list["orbits"][1]["start"].get<std::string>());
  const json whole = body(get("/api/v1/orbits?limit=100"));
  std::size_t gaps = 0;
  for (const json& row : whole["orbits"]) gaps += row.contains("gap") ? 1U : 0U;
  EXPECT_EQ(gaps, 1u);
  const Response csv = get("/api/v1/orbits?limit=100&format=csv");
  EXPECT_NE(
      csv.body.find(",0,missing " + std::to_string(gap["missing_orbits"].get<long long>()) + ","),
      std::string::npos)
      << csv.body.substr(0, 600);
}

TEST_F(Api, JobsAndLinks) {
  const json jobs = body(get("/api/v1/jobs?state=done"));
  EXPECT_GE(jobs["jobs"].size(), 1u);
  const json links = body(get("/api/v1/links"));
  EXPECT_EQ(links["links"][0]["name"], "archive");
  EXPECT_GT(links["links"][0]["counters"]["cadus"].get<int>(), 0);
}

// A link's rates: each counter's increase over each interval between snapshots, per
// second, at the interval's end; a quiet interval is a rate of 0.
TEST_F(Api, ALinksRatesOverTimeAreItsCountersDifferencesPerSecond) {
  const json r = body(get("/api/v1/links/archive/rates"));
  EXPECT_EQ(r["link"], "archive");
  EXPECT_EQ(r["step_s"], 10.0);
  EXPECT_EQ(r["start_unix"], json::array({1000.0, 1010.0, 1020.0}));
  EXPECT_EQ(r["time_unix"], json::array({1010.0, 1020.0, 1025.0}));
  EXPECT_EQ(r["cadus_per_s"], json::array({100.0, 0.0, 100.0}));
  EXPECT_EQ(r["frame_errors_per_s"], json::array({1.0, 0.0, 0.0}));
  EXPECT_EQ(r["samples_per_s"], json::array({600.0, 0.0, 600.0}));
  EXPECT_EQ(r["columns"].size(), 7u);
  const json later = body(get("/api/v1/links/archive/rates?from=1015"));
  EXPECT_EQ(later["time_unix"], json::array({1020.0, 1025.0}));
  EXPECT_EQ(get("/api/v1/links/station-9/rates").status, 404);
  EXPECT_EQ(get("/api/v1/links/archive/rates?step=5").status, 400);
  EXPECT_EQ(post("/api/v1/links/archive/rates").status, 405);
}

TEST_F(Api, AlertsAreListedFilteredAndShownWithTheirHistory) {
  const json all = body(get("/api/v1/alerts?limit=1000"));
  ASSERT_FALSE(all["alerts"].empty());
  for (const json& a : all["alerts"]) {
    EXPECT_FALSE(a["backfill"].get<bool>());
    EXPECT_EQ(a["state"], "open");
    EXPECT_GE(a["count"].get<int>(), 1);
  }
  const json critical =
      body(get("/api/v1/alerts?severity=critical&state=open&since=2020-01-01T00:00:00Z"));
  for (const json& a : critical["alerts"]) EXPECT_EQ(a["severity"], "critical");
  EXPECT_TRUE(body(get("/api/v1/alerts?since=2999-01-01T00:00:00Z"))["alerts"].empty());
  // Pages, newest first, by cursor.
  const json page = body(get("/api/v1/alerts?limit=2"));
  ASSERT_EQ(page["alerts"].size(), 2u);
  const json next =
      body(get("/api/v1/alerts?limit=2&cursor=" + page["next_cursor"].get<std::string>()));
  EXPECT_LT(next["alerts"][0]["id"].get<int>(), page["alerts"][1]["id"].get<int>());

  const int id = all["alerts"].back()["id"];
  const json one = body(get("/api/v1/alerts/" + std::to_string(id)));
  EXPECT_EQ(one["alert"]["id"], id);
  EXPECT_EQ(one["history"][0]["kind"], "open");
  EXPECT_EQ(one["deliveries"][0]["state"], "pending");
  EXPECT_EQ(one["deliveries"][0]["url"], "http://127.0.0.1:9/hook");
  EXPECT_EQ(get("/api/v1/alerts/99999").status, 404);
  EXPECT_EQ(get("/api/v1/alerts/x").status, 400);
  EXPECT_EQ(get("/api/v1/alerts?state=burning").status, 400);
  EXPECT_EQ(get("/api/v1/alerts?severity=minor").status, 400);
  EXPECT_EQ(get("/api/v1/alerts?colour=red").status, 400);
}

// Filters on what an alert is of: its rule, its unit, an orbit, the orbits' on-board
// time (the fixture's orbits are of 2027, stored today).
TEST_F(Api, AlertsAreFilteredByRuleUnitOrbitAndOnBoardTime) {
  const json all = body(get("/api/v1/alerts?limit=1000"))["alerts"];
  auto ids = [](const json& list) {
    std::set<int> out;
    for (const json& a : list) out.insert(a["id"].get<int>());
    return out;
  };
  auto expected = [&](const std::function<bool(const json&)>& keep) {
    std::set<int> out;
    for (const json& a : all) {
      if (keep(a)) out.insert(a["id"].get<int>());
    }
    return out;
  };
  const std::string rule = all[0]["rule"];
  EXPECT_EQ(ids(body(get("/api/v1/alerts?limit=1000&rule=" + rule))["alerts"]),
            expected([&](const json& a) { return a["rule"] == rule; }));
  const auto ccd = ids(body(get("/api/v1/alerts?limit=1000&unit=CCD"))["alerts"]);
  EXPECT_EQ(ccd, expected([](const json& a) {
              return a["subject"].get<std::string>().rfind("CCD ", 0) == 0;
            }));
  EXPECT_FALSE(ccd.empty());
  EXPECT_TRUE(body(get("/api/v1/alerts?unit=CC"))["alerts"].empty());  // a whole unit name
  EXPECT_EQ(ids(body(get("/api/v1/alerts?limit=1000&orbit=2"))["alerts"]),
            expected([](const json& a) {
              const int first = a["first_orbit"],
                        last = a["last_orbit"].is_null() ? first : a["last_orbit"].get<int>();
              return first <= 2 && 2 <= last;
            }));
  EXPECT_EQ(ids(body(get("/api/v1/alerts?limit=1000&onboard_from=2026-01-01T00:00:00Z"
                         "&onboard_to=2026-01-02T00:00:00Z"))["alerts"]),
            ids(all));
  EXPECT_TRUE(body(get("/api/v1/alerts?onboard_from=2030-01-01T00:00:00Z"))["alerts"].empty());
  EXPECT_TRUE(body(get("/api/v1/alerts?onboard_to=2026-01-01T00:00:00Z"))["alerts"].empty());
  EXPECT_EQ(get("/api/v1/alerts?orbit=none").status, 400);
}

// Alerts with their history for a spreadsheet: a row per event with its alert's
// columns; text with a comma or a quote is quoted (RFC 4180); more alerts than the
// page go in a Link header.
TEST_F(Api, AlertsAsCsvAreARowPerEventWithItsAlertsColumns) {
  const json open = body(get("/api/v1/alerts?limit=1000"));
  ASSERT_GE(open["alerts"].size(), 3u);
  const int id = open["alerts"][0]["id"];
  ASSERT_EQ(post("/api/v1/alerts/" + std::to_string(id) + "/ack",
                 R"({"comment":"baffle, \"known\""})", "Bearer anna-token-0123456789")
                .status,
            200);
  const Response csv = get("/api/v1/alerts?format=csv&limit=2&severity=warning");
  ASSERT_EQ(csv.status, 200) << csv.body;
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  EXPECT_EQ(header(csv, "Content-Disposition"), "attachment; filename=\"staracc-alerts.csv\"");
  std::vector<std::string> lines;
  std::istringstream in(csv.body);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0],
            "alert_id,rule,subject,severity,state,first_orbit,last_orbit,limit,peak_value,"
            "event_at,event,event_severity,event_orbit,event_value,by,comment");
  // As many rows as the page's two alerts have events.
  const json page = body(get("/api/v1/alerts?limit=2&severity=warning"));
  std::size_t events = 0;
  for (const json& a : page["alerts"]) {
    events += body(get("/api/v1/alerts/" + std::to_string(a["id"].get<int>())))["history"].size();
  }
  EXPECT_EQ(lines.size(), 1 + events);
  EXPECT_EQ(header(csv, "Link"), "</api/v1/alerts?format=csv&severity=warning&limit=2&cursor=" +
                                     page["next_cursor"].get<std::string>() + ">; rel=\"next\"");
  const Response acked = get("/api/v1/alerts?format=csv&limit=1000");
  EXPECT_NE(acked.body.find(",ack,warning,,,ops-anna,\"baffle, \"\"known\"\"\"\n"),
            std::string::npos)
      << acked.body;
  EXPECT_EQ(get("/api/v1/alerts?format=xml").status, 400);
}

// serve --read-db: the API reads from the replica, and writes to the primary only.
TEST_F(Api, WithAReadReplicaReadsGoThereAndWritesToThePrimary) {
  service_->read_from_replica();
  const int id = body(get("/api/v1/alerts?state=open"))["alerts"][0]["id"];
  const std::string at = "/api/v1/alerts/" + std::to_string(id);
  const Response r = post(at + "/ack", R"({"comment":"seen"})", "Bearer anna-token-0123456789");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body(r)["alert"]["state"], "acknowledged");  // the primary's answer
  EXPECT_EQ(service_->primary_store().alerts().find(id).value()->acked_by, "ops-anna");
  EXPECT_EQ(body(get(at))["alert"]["state"], "open") << "the replica has not caught up";
  ASSERT_EQ(post("/api/v1/orbits/1/reprocess").status, 202);
  EXPECT_EQ(service_->primary_store().jobs().find(1).value()->state, store::JobState::kQueued);
  EXPECT_EQ(service_->store().jobs().find(1).value()->state, store::JobState::kDone);
}

TEST_F(Api, OperatorsAcknowledgeAndShelveAlerts) {
  const int id = body(get("/api/v1/alerts?state=open"))["alerts"][0]["id"];
  const std::string at = "/api/v1/alerts/" + std::to_string(id);
  const std::string anna = "Bearer anna-token-0123456789";
  EXPECT_EQ(post(at + "/ack", R"({"colour":1})", anna).status, 400);
  EXPECT_EQ(post(at + "/ack", R"({"by":"someone-else"})", anna).status,
            400);  // who acts is the token's name
  EXPECT_EQ(post(at + "/ack", "{}", "Bearer read-token-0123456789").status,
            403);  // a viewer cannot
  Response r = post(at + "/ack", R"({"comment":"known: CCD baffle"})", anna);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body(r)["alert"]["state"], "acknowledged");
  EXPECT_EQ(body(r)["alert"]["ack"]["by"], "ops-anna");
  EXPECT_EQ(body(r)["history"].back()["kind"], "ack");
  EXPECT_EQ(service_->logged.back(),
            "alert " + std::to_string(id) + " acknowledged by ops-anna: known: CCD baffle");
  r = post(at + "/shelve", R"({"duration_s":3600})", anna);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body(r)["alert"]["state"], "shelved");
  EXPECT_NE(body(r)["alert"]["shelved"]["until"], nullptr);
  const json shelved = body(get("/api/v1/alerts?state=shelved"));
  ASSERT_EQ(shelved["alerts"].size(), 1u) << shelved.dump();
  EXPECT_EQ(shelved["alerts"][0]["id"], id);
  EXPECT_EQ(post(at + "/shelve", R"({"duration_s":-1})", anna).status, 400);
  r = post(at + "/shelve", R"({"by":"ops-anna","duration_s":0})", anna);
  EXPECT_EQ(body(r)["alert"]["state"], "acknowledged");
  EXPECT_EQ(post("/api/v1/alerts/99999/ack", "", anna).status, 404);
  EXPECT_EQ(get(at + "/ack").status, 405);
  // Without a token, no write.
  EXPECT_EQ(post(at + "/ack", "{}", "").status, 401);
}

TEST_F(Api, TextThatIsNotUtf8IsA400NeverACrash) {
  // Each of these once aborted the daemon: the error reply quoting the parameter threw
  // inside its own catch block.
  for (const char* target :
       {"/api/v1/jobs?%FF=1", "/api/v1/orbits?from=%FF", "/api/v1/alerts?since=%C0%AF",
        "/api/v1/units/APS/samples?%80", "/api/v1/units/%FF/samples", "/api/v1/orbits/%FF",
        "/api/v1/\xFF", "/api/v1/jobs?state=%ED%A0%80"}) {
    const Response r = get(target);
    EXPECT_EQ(r.status, 400) << target << ": " << r.body;
    const json b = body(r);  // and the answer is JSON
    EXPECT_TRUE(b["error"]["message"].is_string()) << target;
  }
  const Response raw = get(std::string("/api/v1/orbits/\xC3"));
  EXPECT_EQ(raw.status, 400) << raw.body;
  EXPECT_EQ(get("/api/v1/jobs?state=done&state=failed").status, 400);  // which one?
  EXPECT_EQ(get("/api/v1/jobs?state=done&&").status, 200);             // empty pairs are nothing
}

TEST_F(Api, AStoreThatFailsIsA500NotANotFound) {
  // The tables gone behind the service's back (a broken or foreign file): every read
  // fails, and no endpoint may answer "no orbit" or an empty list for it.
  testing::execute_sql(service_->location(),
                       testing::testing_postgres()
                           ? "DROP TABLE job, orbit, alert_event CASCADE"
                           : "DROP TABLE job; DROP TABLE orbit; DROP TABLE alert_event;");
  for (const char* target :
       {"/api/v1/orbits/1", "/api/v1/orbits", "/api/v1/jobs", "/api/v1/alerts/1"}) {
    const Response r = get(target);
    EXPECT_EQ(r.status, 500) << target << ": " << r.body;
    EXPECT_EQ(r.body.find("no such table"), std::string::npos)
        << r.body;  // the store's text stays in the log
  }
  EXPECT_EQ(post("/api/v1/orbits/1/reprocess").status, 500);
}

// A service whose store cannot be opened: what every endpoint meets when the file is
// damaged (`kind` kCorrupt: a 500) or the disk or the server is away (kUnavailable: a
// 503, try again).
class BrokenService : public ServiceView {
 public:
  explicit BrokenService(ErrorKind kind = ErrorKind::kCorrupt) : kind_(kind) {}
  Result<store::Store*> connection(bool) override {
    return make_error(kind_, "/var/lib/secret/staracc.db: database disk image is malformed");
  }
  ErrorKind kind_;
  const mission::MissionDictionary& mission() const override { return mission_; }
  std::vector<LinkStatus> links() const override { return {}; }
  std::string metrics_text() const override { return ""; }
  void log_error(const std::string& line) override { errors.push_back(line); }
  std::vector<std::string> errors;
  mission::MissionDictionary mission_;
};

TEST(ApiFailure, A500NamesARequestIdThatTheLogCarriesAndNoLibraryText) {
  BrokenService broken;
  const Response r = handle_request({"GET", "/api/v1/orbits", "", "", "r1-42"}, broken, {});
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(r.body.find("/var/lib"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("r1-42"), std::string::npos) << r.body;
  ASSERT_EQ(broken.errors.size(), 1u);
  EXPECT_NE(broken.errors[0].find("r1-42"), std::string::npos);
  EXPECT_NE(broken.errors[0].find("malformed"), std::string::npos);
  // Without an id from the server, one is made up.
  const Response again = handle_request({"GET", "/api/v1/jobs", "", "", ""}, broken, {});
  EXPECT_EQ(again.status, 500);
  EXPECT_NE(again.body.find('r'), std::string::npos);
  // /healthz tells the truth: failing, why in words, and no path for the anonymous.
  const Response health = handle_request({"GET", "/healthz", "", "", ""}, broken, {});
  EXPECT_EQ(health.status, 503);
  EXPECT_NE(health.body.find("the store cannot be opened"), std::string::npos) << health.body;
  EXPECT_EQ(health.body.find("/var/lib"), std::string::npos) << health.body;
  EXPECT_NE(broken.errors.back().find("/var/lib/secret/staracc.db"), std::string::npos);
}

// A store that cannot be reached now (a PostgreSQL restart, a disk away) is a 503 the
// client may try again, for reads and writes alike; its text stays in the log.
TEST(ApiFailure, AStoreThatCannotBeReachedIsA503WithRetryAfter) {
  BrokenService away(ErrorKind::kUnavailable);
  ApiOptions o;
  o.access.tokens = {{"admin", Role::kAdmin, "admin-token-0123456789"}};
  for (const auto& [method, target] :
       {std::pair{"GET", "/api/v1/orbits"}, std::pair{"GET", "/api/v1/alerts/1"},
        std::pair{"POST", "/api/v1/orbits/1/reprocess"}}) {
    const Response r =
        handle_request({method, target, "", "Bearer admin-token-0123456789", ""}, away, o);
    EXPECT_EQ(r.status, 503) << method << " " << target << ": " << r.body;
    EXPECT_EQ(header(r, "Retry-After"), "5") << target;
    EXPECT_EQ(r.body.find("/var/lib"), std::string::npos) << r.body;
  }
  EXPECT_EQ(handle_request({"GET", "/healthz", "", "", ""}, away, {}).status, 503);
}

TEST_F(Api, TheOpenApiDocumentParsesAndEveryPathInItIsServed) {
  const Response r = get("/api/v1/openapi.json");
  ASSERT_EQ(r.status, 200);
  const json doc = body(r);
  EXPECT_EQ(doc["openapi"], "3.0.3");
  for (const auto& [path, ops] : doc["paths"].items()) {
    std::string target = path;
    if (auto i = target.find("{n}"); i != std::string::npos) target.replace(i, 3, "1");
    if (auto i = target.find("/links/{name}"); i != std::string::npos)
      target.replace(i + 7, 6, "archive");
    if (auto i = target.find("{name}"); i != std::string::npos) target.replace(i, 6, "APS");
    if (auto i = target.find("{id}"); i != std::string::npos) target.replace(i, 4, "1");
    if (target.ends_with("/series")) target += "?kind=nea&unit=APS";
    if (target == "/api/v1/trends") target += "?figure=nea&unit=APS&axis=x";
    for (const auto& [method, op] : ops.items()) {
      const std::string m = method == "get" ? "GET" : "POST";
      std::string b = target == "/api/v1/analyses"
                          ? R"({"from":"2026-01-01T00:00:00Z","to":"2026-01-01T00:30:00Z"})"
                          : "";
      if (target == "/api/v1/alerts/1/ack") b = R"({"comment":"openapi test"})";
      if (target == "/api/v1/alerts/1/shelve") b = R"({"duration_s":0})";
      const Response x =
          handle_request({m, target, b, "Bearer admin-token-0123456789", ""}, *service_, options_);
      EXPECT_LT(x.status, 300) << m << " " << target << ": " << x.body;
    }
  }
}

// A GET of the console with the request headers a browser sends.
Response console_get(ServiceView& s, const ApiOptions& o, const std::string& target,
                     const std::string& if_none_match = "",
                     const std::string& accept_encoding = "") {
  return handle_request({"GET", target, "", "", "", "", if_none_match, accept_encoding}, s, o);
}

TEST_F(Api, TheConsoleIsServedAtEachOfItsUrlsWithItsETagAndGzip) {
  const Response page = console_get(*service_, options_, "/");
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<title>StarAcc</title>"), std::string::npos);
  EXPECT_EQ(header(page, "Cache-Control"), "no-cache");
  EXPECT_NE(header(page, "Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  // Every page is the same shell, which routes in the browser.
  for (const char* url : {"/orbits/12", "/alerts", "/alerts/3", "/links"}) {
    const Response r = console_get(*service_, options_, url);
    EXPECT_EQ(r.status, 200) << url;
    EXPECT_EQ(r.body, page.body) << url;
  }
  EXPECT_EQ(console_get(*service_, options_, "/orbits/twelve").status, 404);
  EXPECT_EQ(console_get(*service_, options_, "/assets/nothing.js").status, 404);
  EXPECT_EQ(post("/").status, 405);

  const Response js = console_get(*service_, options_, "/assets/app.js");
  ASSERT_EQ(js.status, 200);
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  const std::string etag = header(js, "ETag");
  ASSERT_EQ(etag.size(), 22u) << etag;  // a quoted 20-digit hash
  EXPECT_EQ(header(js, "Vary"), "Accept-Encoding");
  EXPECT_TRUE(header(js, "Content-Encoding").empty());
  // Revalidation: the same ETag (weak or strong, or among others) is a 304 with no body.
  for (const std::string& tag : {etag, "W/" + etag, "\"other\", " + etag, std::string("*")}) {
    const Response again = console_get(*service_, options_, "/assets/app.js", tag);
    EXPECT_EQ(again.status, 304) << tag;
    EXPECT_TRUE(again.body.empty());
  }
  EXPECT_EQ(console_get(*service_, options_, "/assets/app.js", "\"other\"").status, 200);
  // gzip to a client that accepts it, and only then.
  const Response gz = console_get(*service_, options_, "/assets/app.js", "", "br, gzip;q=0.8");
  EXPECT_EQ(header(gz, "Content-Encoding"), "gzip");
  ASSERT_GE(gz.body.size(), 2u);
  EXPECT_EQ(gz.body.substr(0, 2), "\x1f\x8b");
  EXPECT_LT(gz.body.size(), js.body.size() / 2);
  for (const char* accepted : {"*", "br;q=1, *;q=0.1", "GZIP", "x-gzip", "gzip;q=0.5, *;q=0"}) {
    EXPECT_EQ(header(console_get(*service_, options_, "/assets/app.js", "", accepted),
                     "Content-Encoding"),
              "gzip")
        << accepted;
  }
  // "*" stands only for the codings not named: gzip;q=0 refuses gzip whatever it says.
  for (const char* refused : {"gzip;q=0", "identity", "br", "gzip;q=0, *", "*, gzip;q=0"}) {
    EXPECT_TRUE(
        header(console_get(*service_, options_, "/assets/app.js", "", refused), "Content-Encoding")
            .empty())
        << refused;
  }
}

}  // namespace
}  // namespace staracc::api
