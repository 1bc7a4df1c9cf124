// SPDX-License-Identifier: Apache-2.0
// The staracc command line, run as a user runs it: a child process, its output, its
// exit status.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Outcome {
  int status = -1;
  std::string out;      // stdout and stderr together, for the messages
  std::string std_out;  // stdout alone, for the JSON (stderr may carry progress lines)
};

Outcome run(const std::string& args) {
  const std::string err_file =
      std::filesystem::temp_directory_path() / ("staracc-cli-stderr-" + std::to_string(getpid()));
  const std::string cmd = std::string(STARACC_BINARY) + " " + args + " 2>" + err_file;
  Outcome r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.std_out.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream err(err_file);
  std::stringstream err_text;
  err_text << err.rdbuf();
  std::filesystem::remove(err_file);
  r.out = r.std_out + err_text.str();
  return r;
}

// One simulated orbit shared by the tests of this file.
class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("staracc-cli-" + std::to_string(getpid())));
    const Outcome r = run("simulate --orbits 1 --seed 7 --create-dirs --csv-dir " + dir_->string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::string path(const char* name) { return (*dir_ / name).string(); }
  static std::filesystem::path* dir_;
};
std::filesystem::path* Cli::dir_ = nullptr;

TEST_F(Cli, HelpNamesEveryCommandAndOption) {
  const Outcome top = run("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("analyze"), std::string::npos);
  EXPECT_NE(top.out.find("simulate"), std::string::npos);
  const Outcome analyze = run("analyze --help");
  EXPECT_EQ(analyze.status, 0);
  for (const char* opt : {"--csv", "--dual", "--unit", "--from", "--to", "--json"}) {
    EXPECT_NE(analyze.out.find(opt), std::string::npos) << opt;
  }
  EXPECT_EQ(run("simulate --help").status, 0);
  // staracc help COMMAND is COMMAND --help; --version works on every command.
  EXPECT_EQ(run("help analyze").out, analyze.out);
  EXPECT_EQ(run("help frobnicate").status, 2);
  for (const char* command : {"", "serve ", "ingest ", "process ", "analyze ", "simulate "}) {
    const Outcome v = run(std::string(command) + "--version");
    EXPECT_EQ(v.status, 0) << command;
    EXPECT_EQ(v.out.rfind("staracc ", 0), 0u) << command << v.out;
  }
}

TEST_F(Cli, CheckConfigSaysWhatAConfigSetsUpOrItsFirstProblem) {
  const std::filesystem::path good = *dir_ / "good.json", bad = *dir_ / "bad.json";
  // Port 0: any free port, so that the check's trial bind never meets another test.
  std::ofstream(good) << R"({"listen": "127.0.0.1:0", "tcp_listen": "0.0.0.0:0",
                             "log_format": "json", "db": ")"
                      << (*dir_ / "good.db").string() << R"(",
                             "alerts": {"rules": {"nea": {"enabled": false}}}})";
  std::ofstream(bad) << R"({"tcp_listen": "0.0.0.0:7000", "mission": "no-such-mission"})";
  const Outcome ok = run("check-config " + good.string());
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("ok: mission PuJiang-1, 1 link(s), "), std::string::npos) << ok.out;
  const Outcome refused = run("check-config " + bad.string());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.out.find("mission: no mission dictionary named 'no-such-mission'"),
            std::string::npos)
      << refused.out;
  EXPECT_EQ(run("check-config").status, 2);
}

// A socket listening on a free loopback port, held for the test: a port in use.
class HeldPort {
 public:
  HeldPort() : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof a;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), n) != 0 || ::listen(fd_, 1) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n) != 0)
      ADD_FAILURE() << "cannot hold a port";
    port_ = ntohs(a.sin_port);
  }
  ~HeldPort() { ::close(fd_); }
  HeldPort(const HeldPort&) = delete;
  HeldPort& operator=(const HeldPort&) = delete;
  unsigned short port() const { return port_; }

 private:
  int fd_;
  unsigned short port_ = 0;
};

// check-config and serve make one set of checks
// (lib/daemon/include/staracc/daemon/start_checks.hpp): over every bad config below both exit 2
// with the same words, and serve leaves nothing behind (no database made for a start that was never
// going to run).
TEST_F(Cli, CheckConfigRefusesEveryConfigServeRefusesWithTheSameWords) {
  namespace fs = std::filesystem;
  const fs::path dir = *dir_ / "matrix";
  fs::create_directories(dir / "a-directory");
  std::ofstream(dir / "a-file") << "x";
  std::ofstream(dir / "open-tokens.json") << R"({"tokens": []})";
  fs::permissions(dir / "open-tokens.json", fs::perms(0644));
  const HeldPort taken;
  const std::string db = (dir / "x.db").string(), held = std::to_string(taken.port());
  // Each case: the settings besides "db", and what the error says.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("drop_dir": ")" + (dir / "missing").string() + "\"", "drop_dir: "},
      {R"("drop_dir": ")" + (dir / "a-file").string() + "\"", "is a file, not a directory"},
      {R"("raw_dir": ")" + (dir / "a-file").string() + "\"", "raw_dir: "},
      {R"("mission": "no-such-mission")", "mission: no mission dictionary named"},
      {R"("alerts": {"rules": {"nea": {"limit": "high"}}})", "alerts.rules.nea"},
      {R"("tokens_file": ")" + (dir / "no-tokens.json").string() + "\"", "tokens_file"},
      {R"("tokens_file": ")" + (dir / "open-tokens.json").string() + "\"", "tokens_file"},
      {R"("tls": {"certificate": "/no/cert.pem", "key": "/no/key.pem"})", "tls: cannot read"},
      {R"("listen": "localhost:0")", "listen: 'localhost' is not an IP address"},
      {R"("listen": "127.0.0.1:0", "tcp_listen": "localhost:0")", "tcp_listen: 'localhost'"},
      {R"("listen": "127.0.0.1:0", "tcp_connect": ["station.example:7000"])",
       "tcp_connect: 'station.example' is not an IP address"},
      {R"("listen": "127.0.0.1:7123", "tcp_listen": "0.0.0.0:7123")",
       "tcp_listen: 0.0.0.0:7123 is the port of listen"},
      {R"("listen": "::1:7125", "tcp_listen": "0:0:0:0:0:0:0:1:7125")",
       "tcp_listen: [0:0:0:0:0:0:0:1]:7125 is the port of listen ([::1]:7125)"},
      {R"("listen": "127.0.0.1:0", "tcp_listen": "0.0.0.0:7124", "udp_listen": "127.0.0.1:7124")",
       ""},  // one TCP and one UDP port of one number: no conflict, and free
      {R"("listen": "127.0.0.1:)" + held + "\"", "listen: cannot listen on 127.0.0.1:" + held},
      {R"("listen": "127.0.0.1:0", "tcp_listen": "127.0.0.1:)" + held + "\"",
       "tcp_listen: cannot listen on 127.0.0.1:" + held},
      {R"("log_level": "loud")", "log_level"},
  };
  int i = 0;
  for (const auto& [settings, says] : cases) {
    const fs::path config = dir / ("case-" + std::to_string(i++) + ".json");
    const std::string db_of = R"("db": ")" + db + "\"";
    std::ofstream(config) << "{" << db_of << ", " << settings << "}";
    const Outcome checked = run("check-config " + config.string());
    if (says.empty()) {  // a good one: checked, not served
      EXPECT_EQ(checked.status, 0) << settings << "\n" << checked.out;
      continue;
    }
    const Outcome served = run("serve --config " + config.string());
    EXPECT_EQ(checked.status, 2) << settings << "\n" << checked.out;
    EXPECT_EQ(served.status, 2) << settings << "\n" << served.out;
    EXPECT_NE(checked.out.find(says), std::string::npos) << settings << "\n" << checked.out;
    const std::string prefix_checked = "staracc check-config: ", prefix_served = "staracc serve: ";
    ASSERT_EQ(checked.out.rfind(prefix_checked, 0), 0u) << checked.out;
    ASSERT_EQ(served.out.rfind(prefix_served, 0), 0u) << served.out;
    EXPECT_EQ(checked.out.substr(prefix_checked.size()), served.out.substr(prefix_served.size()))
        << settings;
    EXPECT_FALSE(fs::exists(db)) << settings << ": serve made the database";
    fs::remove(db);
  }
  // A reload's check leaves out the ports, which the running daemon holds.
  const fs::path running = dir / "running.json";
  std::ofstream(running) << R"({"db": ")" << db << R"(", "listen": "127.0.0.1:)" << held << "\"}";
  EXPECT_EQ(run("check-config " + running.string()).status, 2);
  const Outcome reload = run("check-config --running " + running.string());
  EXPECT_EQ(reload.status, 0) << reload.out;
  EXPECT_NE(reload.out.find("ports not tried (--running)"), std::string::npos) << reload.out;
}

TEST_F(Cli, AMissingOutputDirectoryIsAnErrorUnlessAskedToMakeIt) {
  const std::filesystem::path missing = *dir_ / "no" / "such";
  const Outcome refused = run("simulate --orbits 0.05 --out " + (missing / "a.cadu").string());
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.out.find("no such directory (give --create-dirs to make it)"),
            std::string::npos)
      << refused.out;
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_EQ(run("simulate --orbits 0.05 --csv-dir " + missing.string()).status, 1);
  const Outcome made =
      run("simulate --orbits 0.05 --create-dirs --out " + (missing / "a.cadu").string());
  EXPECT_EQ(made.status, 0) << made.out;
  EXPECT_TRUE(std::filesystem::exists(missing / "a.cadu"));
  const Outcome serve = run("serve --db " + (*dir_ / "s.db").string() +
                            " --listen 127.0.0.1:0 "
                            "--drop-dir " +
                            (*dir_ / "no-drop").string());
  // A bad config (exit 2), found before anything is made.
  EXPECT_EQ(serve.status, 2);
  EXPECT_NE(serve.out.find("no such directory (make it, or give --create-dirs)"), std::string::npos)
      << serve.out;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "s.db"));
}

TEST_F(Cli, BadUsageExitsTwoAndSaysWhy) {
  const Outcome unknown = run("analyze --cvs x.csv");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.out.find("unknown option --cvs"), std::string::npos) << unknown.out;
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("analyze").status, 2);
  const Outcome bad_time = run("analyze --csv " + path("samples.csv") + " --from yesterday");
  EXPECT_EQ(bad_time.status, 2);
  EXPECT_NE(bad_time.out.find("--from"), std::string::npos) << bad_time.out;
}

TEST_F(Cli, AnalyzeJsonRecoversTheSimulatedNoise) {
  const Outcome r =
      run("analyze --csv " + path("samples.csv") + " --dual " + path("dual.csv") + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.std_out);
  std::ifstream truth_file(path("truth.json"));
  const auto truth = nlohmann::json::parse(truth_file);
  for (const char* unit : {"APS", "CCD"}) {
    for (const char* axis : {"x", "y", "z"}) {
      const double got = j["units"][unit]["nea_white"][axis];
      const double want = truth["units"][unit]["noise_3sigma_arcsec"][axis];
      EXPECT_NEAR(got, want, 0.1 * want) << unit << " " << axis;
    }
  }
  const double aligned = j["angle"]["aligned"]["angle_3sigma"];
  const double want = truth["angle_error_3sigma_arcsec"];
  EXPECT_NEAR(aligned, want, 0.15 * want);
}

// What the paper's methods cannot see, put in by simulate's flags and recovered by the
// methods beyond it: a pitch rate swinging by 1 % over the orbit (METHODS §2 step 8)
// and errors with periods of 5 and 15 min (§7), against the truth file.
TEST_F(Cli, SimulatedRateSwingAndSlowErrorsAreRecoveredWhereThePapersMethodsMissThem) {
  const std::filesystem::path dir = *dir_ / "beyond";
  const Outcome sim =
      run("simulate --orbits 2 --seed 5 --rate-swing 1 --slow-error APS=3@900 "
          "--slow-error CCD=4@300 --create-dirs --csv-dir " +
          dir.string());
  ASSERT_EQ(sim.status, 0) << sim.out;
  const Outcome r = run("analyze --csv " + (dir / "samples.csv").string() + " --dual " +
                        (dir / "dual.csv").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.std_out);
  std::ifstream truth_file(dir / "truth.json");
  const auto truth = nlohmann::json::parse(truth_file);
  EXPECT_DOUBLE_EQ(truth["pitch_rate_swing_percent"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(truth["units"]["APS"]["slow_error_period_s"].get<double>(), 900.0);
  ASSERT_TRUE(j["relative"].is_object()) << j["relative_reason"];
  for (const char* unit : {"APS", "CCD"}) {
    const auto& u = j["units"][unit];
    const auto& t = truth["units"][unit];
    // An increment is the difference of two samples: √2 times their noise.
    const double white_y = std::sqrt(2.0) * t["noise_3sigma_arcsec"]["y"].get<double>();
    EXPECT_GT(u["nea"]["y"].get<double>(), 1.5 * white_y) << unit;
    EXPECT_NEAR(u["nea_detrended"]["y"].get<double>(), white_y, 0.1 * white_y) << unit;
    const double roll = t["error_3sigma_arcsec"]["z"];
    EXPECT_LT(u["total"]["z"].get<double>(), 0.85 * roll) << unit;
    EXPECT_NEAR(j["relative"]["per_unit"][unit]["z"].get<double>(), roll, 0.05 * roll) << unit;
  }
  EXPECT_EQ(run("simulate --csv-dir " + dir.string() + " --rate-swing 6").status, 2);
  for (const char* bad : {"APS", "APS=0", "XYZ=3", "APS=3@10", "APS=3@90000", "APS=3@"})
    EXPECT_EQ(run("simulate --csv-dir " + dir.string() + " --slow-error " + bad).status, 2) << bad;
}

// The truth per orbit and term, and the flags that set each term (docs/methods.md,
// "Validation against the simulator's truth").
TEST_F(Cli, SimulateWritesEachOrbitsTruthPerTermWithTheTermsItWasGiven) {
  const std::filesystem::path dir = *dir_ / "terms";
  const Outcome sim =
      run("simulate --orbits 1 --seed 9 --vary-systematics 0.3 --gauss-markov APS=2@600 "
          "--thermal CCD=0 --fov-error APS=1.5@2.5 --stars CCD=6 --create-dirs --csv-dir " +
          dir.string());
  ASSERT_EQ(sim.status, 0) << sim.out;
  std::ifstream truth_file(dir / "truth.json");
  const auto truth = nlohmann::json::parse(truth_file);
  ASSERT_GE(truth["orbits"].size(), 1u);
  const auto& o = truth["orbits"][0];
  EXPECT_EQ(o["orbit"], 1);
  const auto& aps = o["units"]["APS"];
  const auto& ccd = o["units"]["CCD"];
  EXPECT_GT(aps["gauss_markov_3sigma"]["x"].get<double>(), 0.0);
  EXPECT_EQ(ccd["gauss_markov_3sigma"]["x"].get<double>(), 0.0);
  EXPECT_EQ(ccd["thermal_3sigma"]["x"].get<double>(), 0.0);
  EXPECT_LT(o["orbit_amplitude_arcsec"].get<double>(), 1e-6);  // no thermal term at all
  // A sine of 1.5″ (±30 %) has 3σ 3·1.5/√2 = 3.18″ times its factor.
  EXPECT_GT(aps["fov_3sigma"]["x"].get<double>(), 0.69 * 3.18);
  EXPECT_LT(aps["fov_3sigma"]["x"].get<double>(), 1.31 * 3.18);
  // Fewer stars, more noise (σ·√(reference / N)).
  EXPECT_GT(ccd["white_3sigma"]["x"].get<double>(), 1.1 * aps["white_3sigma"]["x"].get<double>());
  for (const char* key : {"white_drawn_3sigma", "fov_3sigma", "slow_3sigma", "total_3sigma"})
    EXPECT_TRUE(aps[key]["z"].is_number()) << key;
  EXPECT_TRUE(o["relative_3sigma"]["x"].is_number());
  EXPECT_TRUE(o["angle_error_3sigma_arcsec"].is_number());
  for (const char* bad : {"--vary-systematics 2", "--gauss-markov APS=2", "--gauss-markov APS=2@5",
                          "--thermal CCD=4@w", "--fov-error APS=1@30", "--stars CCD=2"}) {
    EXPECT_EQ(run("simulate --csv-dir " + dir.string() + " " + bad).status, 2) << bad;
  }
}

TEST_F(Cli, AnalyzeTableAndUnitAndInterval) {
  const Outcome r = run("analyze --csv " + path("samples.csv") +
                        " --unit CCD --from 1767225600 --to 2026-01-01T00:30:00Z");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Unit CCD: 900 samples"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Unit APS"), std::string::npos);
  EXPECT_NE(r.out.find("2026-01-01T00:30:00.000Z"), std::string::npos);
  const Outcome missing = run("analyze --csv " + path("samples.csv") + " --unit XYZ");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.out.find("no such unit"), std::string::npos);
}

TEST_F(Cli, AMalformedLineIsReportedWithItsLineNumber) {
  const std::string bad = path("bad.csv");
  std::ofstream(bad)
      << "unit,time,q0,q1,q2,q3,valid,mode\nAPS,0,1,0,0,0,1,2\nAPS,2,1,0,0,oops,1,2\n";
  const Outcome r = run("analyze --csv " + bad);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(bad + ":3: column 'q3' (6): 'oops' is not a finite number"),
            std::string::npos)
      << r.out;
}

}  // namespace

namespace {

// A simulated day as an archive with faults, shared by the ingest tests.
class Ingest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("staracc-ingest-" + std::to_string(getpid())));
    std::filesystem::create_directories(*dir_);
    const Outcome r = run("simulate --orbits 15 --seed 11 --faults --out " + path("day.cadu"));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  static nlohmann::json json_of(const Outcome& r) { return nlohmann::json::parse(r.std_out); }
  static std::filesystem::path* dir_;
};
std::filesystem::path* Ingest::dir_ = nullptr;

std::uint64_t stored_total(const nlohmann::json& summary) {
  std::uint64_t n = 0;
  for (const auto& s : summary["sources"]) n += s["stored"].get<std::uint64_t>();
  return n;
}

TEST_F(Ingest, ASimulatedDayThroughIngestAndAnalyzeRecoversTheNoise) {
  const Outcome ing =
      run("ingest --db " + path("day.db") + " " + path("day.cadu") + " 2>/dev/null");
  ASSERT_EQ(ing.status, 0) << ing.out;
  const auto summary = json_of(ing);
  std::ifstream tf(path("day.cadu.truth.json"));
  const auto truth = nlohmann::json::parse(tf);
  const auto& c = summary["counters"];
  EXPECT_EQ(c["crc_errors"], truth["archive"]["corrupted"]);
  EXPECT_EQ(c["sync_losses"], truth["archive"]["garbage_insertions"]);
  EXPECT_EQ(c["truncated_cadus"], 1);
  EXPECT_EQ(c["wrong_spacecraft"], truth["archive"]["foreign_frames"]);
  EXPECT_EQ(c["vc"]["1"]["frames_lost"].get<std::uint64_t>(),
            truth["archive"]["dropped_aocs"].get<std::uint64_t>() +
                truth["archive"]["corrupted_aocs"].get<std::uint64_t>());
  EXPECT_GT(stored_total(summary), 250000u);

  const Outcome an = run("analyze --db " + path("day.db") + " --json");
  ASSERT_EQ(an.status, 0) << an.out;
  const auto j = nlohmann::json::parse(an.std_out);
  for (const char* unit : {"APS", "CCD"}) {
    for (const char* axis : {"x", "y", "z"}) {
      const double got = j["units"][unit]["nea_white"][axis];
      const double want = truth["units"][unit]["noise_3sigma_arcsec"][axis];
      EXPECT_NEAR(got, want, 0.1 * want) << unit << " " << axis;
    }
  }
}

TEST_F(Ingest, AgainStoresNothingAndCountsDuplicates) {
  const std::string db = path("again.db");
  const auto first = json_of(run("ingest --db " + db + " " + path("day.cadu") + " 2>/dev/null"));
  const Outcome second = run("ingest --db " + db + " " + path("day.cadu") + " 2>/dev/null");
  ASSERT_EQ(second.status, 0);
  const auto j = json_of(second);
  EXPECT_EQ(stored_total(j), 0u);
  EXPECT_EQ(j["sources"][0]["duplicates"].get<std::uint64_t>(), stored_total(first));
}

TEST_F(Ingest, AFileThatIsNoCaduStreamIsAnErrorNamingIt) {
  const std::string junk = path("notes.txt");
  std::ofstream(junk) << "these are not the frames you are looking for\n";
  const Outcome r = run("ingest --db " + path("junk.db") + " " + junk);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(junk + ": not a CADU stream"), std::string::npos) << r.out;
  const Outcome missing = run("ingest --db " + path("junk.db") + " " + path("absent.cadu"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.out.find("absent.cadu: cannot read"), std::string::npos) << missing.out;
}

// CYGNSS FM7's real level-0 file (tests/data/cygnss-fm7) with its shipped dictionary:
// ingested as any user would, then analysed at the NST's 1 s period (METHODS §2).
TEST_F(Ingest, TheRealCygnssLevel0FileIsStoredAndAnalysedWithItsDictionary) {
  const std::string mission = std::string(STARACC_SCHEMA_DIR) + "/cygnss-nst.json";
  const std::string tlm = std::string(STARACC_TEST_DATA_DIR) +
                          "/cygnss-fm7/CYGNSS_F7_L0_2022_086_10_15_V01_F__first101pkts.tlm";
  const std::string db = path("cygnss.db");
  const Outcome ing =
      run("ingest --db " + db + " --mission " + mission + " " + tlm + " 2>/dev/null");
  ASSERT_EQ(ing.status, 0) << ing.out;
  const auto summary = json_of(ing);
  const auto& c = summary["counters"];
  EXPECT_EQ(c["packets_by_apid"]["0x189"], 40);
  EXPECT_EQ(c["sequence_gaps"], 9);
  EXPECT_EQ(c["attitude_samples"], 40);
  EXPECT_EQ(stored_total(summary), 80u);  // 40 attitude samples and their 40 aux
  // Again: stored once.
  EXPECT_EQ(stored_total(json_of(
                run("ingest --db " + db + " --mission " + mission + " " + tlm + " 2>/dev/null"))),
            0u);
  const Outcome an = run("analyze --db " + db + " --mission " + mission + " --json");
  ASSERT_EQ(an.status, 0) << an.out;
  const auto j = nlohmann::json::parse(an.std_out);
  const auto& nst = j["units"]["NST"];
  EXPECT_EQ(nst["used"], 40) << nst.dump();
  EXPECT_EQ(j["parameters"]["nea"]["grid_period_s"], 1.0);
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_TRUE(nst["nea"][axis].is_number()) << nst["nea"].dump();
  }
  // Across the boresight a few arcseconds, about it tens (3 sigma at T = 1 s).
  EXPECT_LT(nst["nea"]["x"].get<double>(), 20.0);
  EXPECT_GT(nst["nea"]["z"].get<double>(), nst["nea"]["x"].get<double>());
  EXPECT_EQ(j["angle"]["reason"], "no pair: the mission has no units of roles A and B");
  // Read as CADUs, it is not: the error says what to try.
  const Outcome wrong = run("ingest --db " + path("cygnss-wrong.db") + " --mission " + mission +
                            " --input cadu " + tlm);
  EXPECT_EQ(wrong.status, 1);
  EXPECT_NE(wrong.out.find("names no link.spacecraft_id"), std::string::npos) << wrong.out;
  const Outcome pujiang = run("ingest --db " + path("cygnss-wrong.db") + " " + tlm);
  EXPECT_EQ(pujiang.status, 1);
  EXPECT_NE(pujiang.out.find("--input packets"), std::string::npos) << pujiang.out;
}

// A simulated level-0 file stores exactly what the same data in CADUs does.
TEST_F(Ingest, ALevel0FileOfTheSimulatedPacketsStoresWhatItsCadusStore) {
  ASSERT_EQ(run("simulate --orbits 0.3 --packets --out " + path("l0.pkt")).status, 0);
  ASSERT_EQ(run("simulate --orbits 0.3 --out " + path("l0.cadu")).status, 0);
  const auto packets = json_of(
      run("ingest --db " + path("l0p.db") + " --input packets " + path("l0.pkt") + " 2>/dev/null"));
  const auto cadus =
      json_of(run("ingest --db " + path("l0c.db") + " " + path("l0.cadu") + " 2>/dev/null"));
  EXPECT_GT(stored_total(packets), 5000u);
  EXPECT_EQ(packets["sources"][0]["samples"], cadus["sources"][0]["samples"]);
  EXPECT_EQ(packets["counters"]["sequence_gaps"], 0);
  EXPECT_EQ(packets["counters"]["truncated_packets"], 0);
}

// #28: an archive part of which is dated before the mission's launch stores the rest,
// exits 0, and says how many samples it did not store and why, beside the counters.
TEST_F(Ingest, SamplesDatedBeforeTheLaunchAreNotStoredAndSaid) {
  std::ifstream in(STARACC_MISSION_FILE);
  auto m = nlohmann::json::parse(in);
  m["constants"]["launch_time"] = "2026-01-01T00:15:00Z";  // half-way through the archive
  std::ofstream(path("late-launch.json")) << m.dump();
  ASSERT_EQ(run("simulate --orbits 0.3 --out " + path("early.cadu")).status, 0);
  const Outcome got = run("ingest --db " + path("early.db") + " --mission " +
                          path("late-launch.json") + " " + path("early.cadu"));
  ASSERT_EQ(got.status, 0) << got.out;
  const auto j = json_of(got);
  const auto refused = j["counters"]["before_launch"].get<std::uint64_t>();
  EXPECT_GT(refused, 0u);
  EXPECT_GT(j["sources"][0]["stored"].get<std::uint64_t>(), 0u);
  EXPECT_NE(got.out.find(": warning: samples not stored: " + std::to_string(refused) +
                         " dated before the mission's launch (2026-01-01T00:15:00.000Z)"),
            std::string::npos)
      << got.out;
}

// A dictionary of AOS frames with Reed-Solomon (I = 5, 1115-byte frames, no FECF) and
// randomisation: simulate writes such CADUs and ingest reads them back, every sample.
TEST_F(Ingest, AosFramesWithReedSolomonAreSimulatedAndIngestedLikeTmFrames) {
  std::ifstream in(STARACC_MISSION_FILE);
  auto m = nlohmann::json::parse(in);
  m["link"] = {{"input", "cadu"},
               {"frame_type", "aos"},
               {"frame_length", 1115},
               {"spacecraft_id", 165},
               {"randomized", true},
               {"fecf", false},
               {"reed_solomon", {{"interleave", 5}}}};
  std::ofstream(path("aos.json")) << m.dump();
  ASSERT_EQ(
      run("simulate --orbits 0.3 --mission " + path("aos.json") + " --out " + path("aos.cadu"))
          .status,
      0);
  ASSERT_EQ(run("simulate --orbits 0.3 --out " + path("tm.cadu")).status, 0);
  const Outcome aos = run("ingest --db " + path("aos.db") + " --mission " + path("aos.json") + " " +
                          path("aos.cadu") + " 2>/dev/null");
  ASSERT_EQ(aos.status, 0) << aos.out;
  const auto a = json_of(aos);
  const auto tm =
      json_of(run("ingest --db " + path("tm.db") + " " + path("tm.cadu") + " 2>/dev/null"));
  EXPECT_EQ(a["sources"][0]["samples"], tm["sources"][0]["samples"]);
  EXPECT_GT(a["counters"]["rs_codeblocks"].get<std::uint64_t>(), 100u);
  EXPECT_EQ(a["counters"]["rs_uncorrectable"], 0);
  // Read as the TM frames of the ICD, it is refused with a hint at the frame type.
  const Outcome wrong = run("ingest --db " + path("aos-wrong.db") + " " + path("aos.cadu"));
  EXPECT_EQ(wrong.status, 1);
  EXPECT_NE(wrong.out.find("not a CADU stream"), std::string::npos) << wrong.out;
}

// METHODS §4's first paragraph from the command line: PuJiang-1's dictionary without
// its dual-unit packet and with a node time. simulate leaves the packet out, the orbits
// come from the clock (§5) and the angle is formed from unit A's 2 s series.
TEST_F(Ingest, APairWithoutDualPacketsIsSimulatedProcessedAndAnalysedOnItsClock) {
  std::ifstream in(STARACC_MISSION_FILE);
  auto m = nlohmann::json::parse(in);
  auto& packets = m["packets"];
  packets.erase(std::remove_if(packets.begin(), packets.end(),
                               [](const nlohmann::json& p) { return p["kind"] == "dual"; }),
                packets.end());
  m["constants"]["node_time"] = "2026-01-01T00:00:00Z";
  const std::string mission = path("pair.json");
  std::ofstream(mission) << m.dump();
  const std::string with = " --mission " + mission;
  ASSERT_EQ(run("simulate --orbits 2.2" + with + " --out " + path("pair.cadu")).status, 0);
  const Outcome ing =
      run("ingest --db " + path("pair.db") + with + " " + path("pair.cadu") + " 2>/dev/null");
  ASSERT_EQ(ing.status, 0) << ing.out;
  EXPECT_EQ(json_of(ing)["counters"]["dual_samples"], 0);

  const Outcome proc = run("process --db " + path("pair.db") + with + " --settle 0 --json");
  ASSERT_EQ(proc.status, 0) << proc.out;
  const auto orbits = nlohmann::json::parse(proc.std_out);
  ASSERT_EQ(orbits.size(), 3u);
  EXPECT_EQ(orbits[1]["start"], "2026-01-01T01:35:00.000Z");
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& angle = orbits[i]["result"]["angle"];
    EXPECT_EQ(angle["samples_from"], "unit A's 2 s series") << angle.dump();
    EXPECT_TRUE(angle["angle_3sigma"].is_null());
    EXPECT_TRUE(angle["aligned"]["angle_3sigma"].is_number()) << angle.dump();
  }
  const Outcome an = run("analyze --db " + path("pair.db") + with);
  ASSERT_EQ(an.status, 0) << an.out;
  EXPECT_NE(an.out.find("samples formed from unit A's 2 s series (no dual-unit packets)"),
            std::string::npos)
      << an.out;
}

// `staracc ingest --db DB FILE` as a child process, its stdout discarded and its
// stderr into `err` (or discarded); returns its pid.
pid_t spawn_ingest(const std::string& db, const std::string& file,
                   const std::string& err = "/dev/null") {
  const pid_t child = fork();
  if (child == 0) {
    const int null = open("/dev/null", O_WRONLY);
    const int log = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(null, 1);
    dup2(log, 2);
    execl(STARACC_BINARY, STARACC_BINARY, "ingest", "--db", db.c_str(), file.c_str(), nullptr);
    _exit(127);
  }
  return child;
}

// Each of these once aborted the process (exit 134) or exited 0 having stored nothing.
TEST_F(Ingest, BadNamesPathsAndDictionariesAreMessagesWithExitCodesNeverAborts) {
  // A file name that is not UTF-8: ingested, the summary still JSON.
  const std::string odd = path("pass-\xff\xfe.cadu");
  std::filesystem::copy_file(path("day.cadu"), odd);
  const Outcome named = run("ingest --db " + path("odd.db") + " '" + odd + "' 2>/dev/null");
  EXPECT_EQ(named.status, 0) << named.out;
  EXPECT_NO_THROW((void)json_of(named));
  std::filesystem::remove(odd);
  // A database path too long for the system, and one that cannot be opened.
  const Outcome too_long =
      run("ingest --db " + path(std::string(5000, 'd') + ".db") + " " + path("day.cadu"));
  EXPECT_EQ(too_long.status, 1) << too_long.out.substr(0, 300);
  EXPECT_NE(too_long.out.find("cannot open"), std::string::npos) << too_long.out.substr(0, 300);
  const Outcome not_a_dir = run("ingest --db " + path("day.cadu") + "/x.db " + path("day.cadu"));
  EXPECT_EQ(not_a_dir.status, 1) << not_a_dir.out;
  const Outcome analyze_bad = run("analyze --db /proc/nonexistent/x.db --json");
  EXPECT_EQ(analyze_bad.status, 1) << analyze_bad.out;
  // A dictionary of another spacecraft: exit 1 and why, not 0 with nothing stored.
  std::ifstream in(STARACC_MISSION_FILE);
  auto m = nlohmann::json::parse(in);
  m["link"]["spacecraft_id"] = 7;
  std::ofstream(path("other.json")) << m.dump();
  const Outcome other = run("ingest --db " + path("other.db") + " --mission " + path("other.json") +
                            " " + path("day.cadu"));
  EXPECT_EQ(other.status, 1) << other.out.substr(0, 500);
  EXPECT_NE(other.out.find("another spacecraft"), std::string::npos) << other.out.substr(0, 500);
  // A dictionary without a unit the simulator writes (and so without the pair's packet).
  m["link"]["spacecraft_id"] = 421;
  m["units"].erase(1);
  nlohmann::json kept = nlohmann::json::array();
  for (auto& p : m["packets"]) {
    if (p.contains("unit") && p["unit"] != "CCD") kept.push_back(p);
  }
  m["packets"] = kept;
  std::ofstream(path("one.json")) << m.dump();
  const Outcome sim =
      run("simulate --orbits 0.1 --mission " + path("one.json") + " --out " + path("one.cadu"));
  EXPECT_EQ(sim.status, 1) << sim.out;
  EXPECT_NE(sim.out.find("has no unit CCD"), std::string::npos) << sim.out;
}

TEST_F(Ingest, TwoFirstIngestsOfANewStoreAtOnceBothSucceed) {
  for (int round = 0; round < 3; ++round) {
    const std::string db = path("race" + std::to_string(round) + ".db");
    std::vector<pid_t> children;
    for (int i = 0; i < 2; ++i)
      children.push_back(spawn_ingest(db, path("day.cadu"), db + "." + std::to_string(i) + ".err"));
    for (std::size_t i = 0; i < children.size(); ++i) {
      int status = 0;
      waitpid(children[i], &status, 0);
      std::ifstream in(db + "." + std::to_string(i) + ".err");
      const std::string err{std::istreambuf_iterator<char>(in), {}};
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
          << "round " << round << ": " << err;
    }
  }
}

// A kill loop: SIGKILLed at random moments 20 times, then let finish, the store holds
// what a clean run's does and is sound.
TEST_F(Ingest, KilledAtRandomMomentsTwentyTimesThenFinishedEqualsACleanRun) {
  const std::string clean = path("kclean.db"), killed = path("kloop.db");
  ASSERT_EQ(run("ingest --db " + clean + " " + path("day.cadu") + " >/dev/null").status, 0);
  std::srand(12345);
  for (int i = 0; i < 20; ++i) {
    const pid_t child = spawn_ingest(killed, path("day.cadu"));
    ASSERT_GE(child, 0);
    usleep(static_cast<useconds_t>(5000 + std::rand() % 400000));  // 5 to 405 ms
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
  }
  ASSERT_EQ(run("ingest --db " + killed + " " + path("day.cadu") + " >/dev/null").status, 0);
  auto counts = [&](const std::string& db) {
    const auto j = nlohmann::json::parse(run("analyze --db " + db + " --json").std_out);
    return std::vector<std::uint64_t>{j["units"]["APS"]["samples"], j["units"]["CCD"]["samples"],
                                      j["angle"]["input"], j["units"]["APS"]["stars"]["samples"]};
  };
  EXPECT_EQ(counts(killed), counts(clean));
  FILE* p = popen(("sqlite3 " + killed + " 'PRAGMA integrity_check' 2>&1").c_str(), "r");
  char buf[256] = {};
  const std::size_t n = fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  EXPECT_EQ(std::string(buf, n), "ok\n");
}

}  // namespace

namespace {

// The day's last orbit has no successor, but its nominal end is a year past: closed by
// the clock, its job runs with the others (#29 item 3).
TEST_F(Ingest, ProcessRunsEveryClosedOrbitsJobOnceAndSaysWhichAreOpen) {
  const std::string db = path("process.db");
  ASSERT_EQ(run("ingest --db " + db + " " + path("day.cadu") + " >/dev/null").status, 0);
  const Outcome first = run("process --db " + db + " --json");
  ASSERT_EQ(first.status, 0) << first.out;
  const auto orbits = nlohmann::json::parse(first.std_out);
  ASSERT_EQ(orbits.size(), 15u);
  for (std::size_t i = 0; i < orbits.size(); ++i) {
    EXPECT_EQ(orbits[i]["job"], "done") << i;
    EXPECT_TRUE(orbits[i]["result"]["units"]["APS"]["nea"]["x"].is_number());
    EXPECT_EQ(orbits[i]["result"]["orbit"]["number"], orbits[i]["orbit"]);
  }
  EXPECT_EQ(orbits.back()["result"]["coverage"]["end"],
            "one nominal period after its start: the next orbit has not arrived");
  EXPECT_TRUE(orbits.back()["result"]["coverage"]["complete"].get<bool>());
  const Outcome again = run("process --db " + db);
  EXPECT_EQ(again.status, 0);
  EXPECT_NE(again.out.find("0 job(s) run"), std::string::npos) << again.out;
  // --reprocess runs every closed orbit's job again, to the same figures.
  const Outcome reprocessed = run("process --db " + db + " --reprocess");
  ASSERT_EQ(reprocessed.status, 0) << reprocessed.out;
  EXPECT_NE(reprocessed.out.find("15 job(s) run"), std::string::npos) << reprocessed.out;
  const Outcome listed = run("process --db " + db + " --json");
  ASSERT_EQ(listed.status, 0) << listed.out;
  const auto second = nlohmann::json::parse(listed.std_out);
  ASSERT_EQ(second.size(), orbits.size());
  for (std::size_t i = 0; i < orbits.size(); ++i)
    EXPECT_EQ(second[i]["result"]["units"], orbits[i]["result"]["units"]) << i;
  // A pass that ends now: its last orbit's nominal end is still ahead, so it stays open
  // (more of it may come down at the next pass).
  // The simulator's orbits begin every 5,700 s from 2026-01-01T00:00:00Z: the pass
  // starts half-way through the orbit before last and ends 20 s ago, inside the orbit
  // that began last (waited for, should it have begun less than a minute ago).
  const std::time_t epoch = 1767225600, period = 5700;
  const auto last_begun = [&] { return epoch + (std::time(nullptr) - epoch) / period * period; };
  if (std::time(nullptr) - last_begun() < 60)
    sleep(static_cast<unsigned>(60 - (std::time(nullptr) - last_begun())));
  const std::string live = path("live.db");
  const std::time_t started = last_begun() - period - period / 2;
  const double live_orbits = static_cast<double>(std::time(nullptr) - 20 - started) / period;
  char start[32];
  std::strftime(start, sizeof start, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&started));
  ASSERT_EQ(run("simulate --orbits " + std::to_string(live_orbits) + " --start " + start +
                " --out " + path("live.cadu"))
                .status,
            0);
  ASSERT_EQ(run("ingest --db " + live + " " + path("live.cadu") + " >/dev/null").status, 0);
  const Outcome open = run("process --db " + live + " --json");
  ASSERT_EQ(open.status, 0) << open.out;
  const auto pass = nlohmann::json::parse(open.std_out);
  ASSERT_GE(pass.size(), 2u) << open.std_out.substr(0, 2000);
  for (std::size_t i = 0; i + 1 < pass.size(); ++i) EXPECT_EQ(pass[i]["job"], "done") << i;
  EXPECT_EQ(pass.back()["job"], "open");
  EXPECT_TRUE(pass.back()["end"].is_null());
  EXPECT_EQ(run("process --db " + path("none.db")).status, 1);
  EXPECT_EQ(run("process --db " + db + " --settle soon").status, 2);
}

// #29, the reproduction: an older archive numbered 1 to 5 again, ingested and processed
// after a newer day. Both days' orbits are there with their own times and figures, none
// moved, and each of the older orbits is recorded where the counter repeated.
TEST_F(Ingest, AnOlderArchiveOfRepeatedOrbitNumbersKeepsBothDaysOrbitsApart) {
  const std::string db = path("repeat.db");
  ASSERT_EQ(run("ingest --db " + db + " " + path("day.cadu") + " >/dev/null").status, 0);
  const Outcome first = run("process --db " + db + " --json");
  ASSERT_EQ(first.status, 0) << first.out;
  const auto day = nlohmann::json::parse(first.std_out);
  ASSERT_EQ(day.size(), 15u);
  ASSERT_EQ(run("simulate --orbits 4 --noise CCD=2 --start 2025-12-01T00:00:00Z --out " +
                path("old.cadu"))
                .status,
            0);
  ASSERT_EQ(run("ingest --db " + db + " " + path("old.cadu") + " >/dev/null").status, 0);
  const Outcome second = run("process --db " + db + " --json");
  ASSERT_EQ(second.status, 0) << second.out;
  const auto all = nlohmann::json::parse(second.std_out);
  ASSERT_EQ(all.size(), 20u);  // December's 1 to 5, then the day's 15
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(all[i]["orbit"], i + 1);
    EXPECT_EQ(all[i]["start"].get<std::string>().rfind("2025-12-01T", 0), 0u) << all[i]["start"];
    EXPECT_EQ(all[i]["job"], "done") << i;
  }
  for (std::size_t i = 0; i < day.size(); ++i) {
    const auto& now = all[5 + i];
    EXPECT_EQ(now["id"], day[i]["id"]) << i;
    EXPECT_EQ(now["start"], day[i]["start"]) << i;
    EXPECT_EQ(now["end"], day[i]["end"]) << i;
    EXPECT_EQ(now["result"], day[i]["result"]) << i;  // not run again, not moved
  }
  // December's CCD is twice as noisy: its figures are its own.
  const auto ccd_z = [](const nlohmann::json& o) {
    return o["result"]["units"]["CCD"]["nea"]["z"].get<double>();
  };
  EXPECT_GT(ccd_z(all[2]), 1.6 * ccd_z(all[7]));
  EXPECT_EQ(all[2]["result"]["orbit"]["id"], all[2]["id"]);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  int repeats = 0;
  sqlite3_exec(
      raw, "SELECT count(*) FROM orbit_counter_event WHERE kind = 'repeat'",
      [](void* n, int, char** v, char**) {
        *static_cast<int*>(n) = std::atoi(v[0]);
        return 0;
      },
      &repeats, nullptr);
  sqlite3_close(raw);
  EXPECT_EQ(repeats, 5);
}

// Two job threads on one store: every orbit's job once, with the results of one thread.
TEST_F(Ingest, ProcessWithTwoWorkersGivesTheResultsOfOne) {
  const std::string one = path("one-worker.db"), two = path("two-workers.db");
  for (const std::string& db : {one, two})
    ASSERT_EQ(run("ingest --db " + db + " " + path("day.cadu") + " >/dev/null").status, 0);
  const Outcome a = run("process --db " + one + " --json");
  const Outcome b = run("process --db " + two + " --workers 2 --json");
  ASSERT_EQ(a.status, 0) << a.out;
  ASSERT_EQ(b.status, 0) << b.out;
  const nlohmann::json ra = nlohmann::json::parse(a.std_out), rb = nlohmann::json::parse(b.std_out);
  ASSERT_EQ(rb.size(), 15u);
  EXPECT_EQ(ra, rb);
  std::size_t done = 0;
  for (const auto& o : rb) done += o["job"] == "done" ? 1u : 0u;
  EXPECT_EQ(done, 15u);
  for (const char* bad : {"65", "two", "-1", ""})
    EXPECT_EQ(run("process --db " + two + " --workers '" + bad + "'").status, 2) << bad;
  // --workers 0 only queues; staracc worker runs the jobs, to the same figures.
  const Outcome queued = run("process --db " + two + " --reprocess --workers 0");
  ASSERT_EQ(queued.status, 0) << queued.out;
  EXPECT_NE(queued.std_out.find("15 job(s) queued for staracc worker"), std::string::npos)
      << queued.std_out;
  const Outcome worked = run("worker --db " + two + " --once --threads 2");
  ASSERT_EQ(worked.status, 0) << worked.out;
  EXPECT_NE(worked.out.find("15 job(s) run"), std::string::npos) << worked.out;
  const Outcome c = run("process --db " + two + " --json");
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_EQ(nlohmann::json::parse(c.std_out), ra);
}

}  // namespace
