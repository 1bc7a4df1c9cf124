// SPDX-License-Identifier: Apache-2.0
// The daemon as its users meet it: started on free loopback ports with a temporary
// database, fed over TCP, UDP and the drop directory, queried over HTTP, stopped
// with SIGTERM and killed with SIGKILL.

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_store.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

// A loopback port nothing listens on, never one this process was given before: the
// kernel may hand a port out again once its probe socket is closed, and a test that
// listens on a "free" port the daemon was told to use (a station's server on the
// daemon's --tcp-listen port) kept the daemon from starting, once in a few runs.
unsigned short free_port(int type) {
  static std::set<unsigned short> given;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int s = socket(AF_INET, type, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      close(s);
      return 0;
    }
    socklen_t n = sizeof a;
    getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
    close(s);
    const unsigned short port = ntohs(a.sin_port);
    if (given.insert(port).second) return port;
  }
  return 0;
}

int connect_tcp(unsigned short port) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(s);
    return -1;
  }
  return s;
}

// A TCP listener on a loopback port, as a station's server or a webhook receiver.
int listen_on(unsigned short port) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  const int yes = 1;
  setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(s, 16) != 0) {
    close(s);
    return -1;
  }
  return s;
}

struct HttpReply {
  int status = 0;
  std::string body;
};

HttpReply http(unsigned short port, const std::string& method, const std::string& target,
               const std::string& body = "", const std::string& token = "") {
  HttpReply r;
  const int s = connect_tcp(port);
  if (s < 0) return r;
  const std::string req =
      method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" +
      (token.empty() ? "" : "Authorization: Bearer " + token + "\r\n") +
      "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
      "\r\n\r\n" + body;
  (void)!write(s, req.data(), req.size());
  std::string raw;
  char buf[65536];
  ssize_t n;
  while ((n = read(s, buf, sizeof buf)) > 0) raw.append(buf, static_cast<std::size_t>(n));
  close(s);
  if (raw.size() > 12) r.status = std::stoi(raw.substr(9, 3));
  const auto split = raw.find("\r\n\r\n");
  if (split != std::string::npos) r.body = raw.substr(split + 4);
  return r;
}

std::vector<char> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A pass as datagrams of eight CADUs, a millisecond apart.
void send_udp(unsigned short port, const std::vector<char>& bytes) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  constexpr std::size_t kDatagram = std::size_t{8} * 1028;  // eight CADUs
  for (std::size_t i = 0; i < bytes.size(); i += kDatagram) {
    const auto n = std::min(kDatagram, bytes.size() - i);
    sendto(s, bytes.data() + i, n, 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
    std::this_thread::sleep_for(1ms);
  }
  close(s);
}

// The --db of the store `name` in `dir` (tests/support/test_store.hpp: an SQLite
// file, or under pg.* a PostgreSQL database of its own), quoted for the shell.
std::string db_arg(const fs::path& dir, const std::string& name = "s.db") {
  return "'" + staracc::testing::store_location(dir, name) + "'";
}

// A shell command printing a query's rows, '|' between columns: sqlite3 or psql.
std::string query_command(const fs::path& dir, const std::string& sql) {
  // psql takes the query after -c: a second plain argument would be its user name.
  return (staracc::testing::testing_postgres() ? "psql -X -q -At -F '|' " + db_arg(dir) + " -c"
                                               : "sqlite3 -separator '|' " + db_arg(dir)) +
         " \"" + sql + "\"";
}

std::string run(const std::string& args) {
  std::string out;
  FILE* p = popen((std::string(STARACC_BINARY) + " " + args + " 2>/dev/null").c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

class Daemon {
 public:
  Daemon(const fs::path& dir, unsigned short http_port, unsigned short tcp, unsigned short udp,
         std::vector<std::string> extra = {}, rlim_t descriptors = 0, bool plain_http = true)
      : http_(http_port) {
    // The store's location is found before the fork: on PostgreSQL, its first call
    // makes the database, which a restarted daemon must find again.
    const std::string db = staracc::testing::store_location(dir, "s.db");
    pid_ = fork();
    if (pid_ == 0) {
      if (descriptors > 0) {
        const rlimit l{descriptors, descriptors};  // as `prlimit --nofile=N:N` would
        setrlimit(RLIMIT_NOFILE, &l);
      }
      const int log = open((dir / "serve.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(log, 2);
      dup2(log, 1);
      const std::string listen = "127.0.0.1:" + std::to_string(http_port),
                        t = "127.0.0.1:" + std::to_string(tcp),
                        u = "127.0.0.1:" + std::to_string(udp), drop = (dir / "drop").string(),
                        raw = (dir / "s.db.raw").string();
      std::vector<std::string> args = {STARACC_BINARY,
                                       "serve",
                                       "--db",
                                       db,
                                       "--listen",
                                       listen,
                                       "--tcp-listen",
                                       t,
                                       "--udp-listen",
                                       u,
                                       "--drop-dir",
                                       drop,
                                       "--raw-dir",
                                       raw,
                                       "--settle",
                                       "0",
                                       "--create-dirs",
                                       "--drop-settle",
                                       "0"};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(STARACC_BINARY, argv.data());
      _exit(127);
    }
    // (Over TLS the test waits for the API itself.)
    for (int i = 0; plain_http && i < 200 && http(http_, "GET", "/healthz").status != 200; ++i) {
      std::this_thread::sleep_for(50ms);
    }
  }
  ~Daemon() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  int terminate() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void kill_now() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  bool up() const { return http(http_, "GET", "/healthz").status == 200; }
  void hangup() const { kill(pid_, SIGHUP); }

 private:
  pid_t pid_ = -1;
  unsigned short http_;
};

// A shell command's exit status and its output (defined below).
std::pair<int, std::string> shell(const std::string& cmd);

// /metrics as Prometheus reads it: promtool (Debian's prometheus package) finds no
// problem, and the latest orbit's figures are the job's own.
void check_metrics(unsigned short port) {
  const std::string metrics = http(port, "GET", "/metrics").body;
  const fs::path file = fs::temp_directory_path() / ("metrics-" + std::to_string(getpid()));
  std::ofstream(file) << metrics;
  const auto [status, out] = shell("promtool check metrics < " + file.string() + " 2>&1");
  fs::remove(file);
  EXPECT_EQ(status, 0) << "promtool check metrics: " << out;
  for (const char* family :
       {"staracc_build_info{version=", "process_resident_memory_bytes ", "process_open_fds ",
        "staracc_link_up{link=", "staracc_link_bytes_total{link=", "staracc_link_crc_errors_total{",
        "staracc_link_frames_lost_total{link=", "staracc_jobs{state=\"done\"}",
        "staracc_alerts_open{severity=", "staracc_last_orbit_end_timestamp_seconds "}) {
    EXPECT_NE(metrics.find(family), std::string::npos) << family << " missing from\n" << metrics;
  }
  const std::string nea_x = "staracc_orbit_figure_arcsec{unit=\"APS\",axis=\"x\",figure=\"nea\"} ";
  const std::size_t at = metrics.find(nea_x);
  ASSERT_NE(at, std::string::npos) << metrics;
  const std::string last_orbit = "\nstaracc_last_orbit_id ";  // the sample, not its HELP
  const std::size_t orbit_at = metrics.find(last_orbit);
  ASSERT_NE(orbit_at, std::string::npos);
  // The newest orbit whose coverage is complete, and its figures as the API serves its
  // job's result (#29: never a partial orbit's).
  const int id = std::stoi(metrics.substr(orbit_at + last_orbit.size()));
  const json result =
      json::parse(http(port, "GET", "/api/v1/orbits/@" + std::to_string(id)).body)["result"];
  EXPECT_TRUE(result["coverage"]["complete"].get<bool>()) << result["coverage"].dump();
  EXPECT_NEAR(std::stod(metrics.substr(at + nea_x.size())),
              result["units"]["APS"]["nea"]["x"].get<double>(), 1e-12);
  // Its 95 % interval's bounds, each a gauge of its own.
  for (const char* bound : {"lower", "upper"}) {
    const std::string name = std::string("staracc_orbit_figure_") + bound +
                             "_arcsec{unit=\"APS\",axis=\"x\",figure=\"nea\"} ";
    const std::size_t b = metrics.find(name);
    ASSERT_NE(b, std::string::npos) << name << " missing from\n" << metrics;
    EXPECT_NEAR(std::stod(metrics.substr(b + name.size())),
                result["units"]["APS"]["nea"]["interval"]["x"][bound].get<double>(), 1e-12);
  }
  EXPECT_NE(metrics.find("staracc_orbit_angle_upper_arcsec{figure=\"aligned_3sigma\"} "),
            std::string::npos);
}

class Serve : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("staracc-serve-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    http_ = free_port(SOCK_STREAM);
    tcp_ = free_port(SOCK_STREAM);
    udp_ = free_port(SOCK_DGRAM);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path simulate(const std::string& name, double orbits, const std::string& start) {
    fs::path p = dir_ / name;
    run("simulate --orbits " + std::to_string(orbits) + " --start " + start + " --out " +
        p.string());
    return p;
  }

  void stream_tcp(const fs::path& file, std::size_t stop_after = 0) {
    const auto bytes = read_file(file);
    const int s = connect_tcp(tcp_);
    ASSERT_GE(s, 0);
    const std::size_t end = stop_after ? stop_after : bytes.size();
    for (std::size_t i = 0; i < end; i += 65536) {
      const auto n = std::min<std::size_t>(65536, end - i);
      ASSERT_EQ(write(s, bytes.data() + i, n), static_cast<ssize_t>(n));
    }
    close(s);
  }

  // Waits until at least `n` jobs are done, or the time runs out.
  json wait_for_done_jobs(std::size_t n, std::chrono::seconds limit = 120s) {
    const auto until = std::chrono::steady_clock::now() + limit;
    json jobs;
    while (std::chrono::steady_clock::now() < until) {
      const auto r = http(http_, "GET", "/api/v1/jobs?state=done");
      if (r.status == 200) {
        jobs = json::parse(r.body)["jobs"];
        if (jobs.size() >= n) return jobs;
      }
      std::this_thread::sleep_for(200ms);
    }
    return jobs;
  }

  fs::path dir_;
  unsigned short http_ = 0, tcp_ = 0, udp_ = 0;
};

TEST_F(Serve, FedOverTcpUdpAndTheDropDirectoryItServesEachOrbitsResult) {
  const fs::path jan = simulate("jan.cadu", 2.2, "2026-01-01T00:00:00Z");
  const fs::path feb = simulate("feb.cadu", 1.1, "2026-02-01T00:00:00Z");
  const fs::path mar = simulate("mar.cadu", 1.1, "2026-03-01T00:00:00Z");
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();

  stream_tcp(jan);
  send_udp(udp_, read_file(feb));
  fs::copy_file(mar, dir_ / "drop" / "mar.cadu.tmp");
  fs::rename(dir_ / "drop" / "mar.cadu.tmp", dir_ / "drop" / "mar.cadu");

  // Orbits 1 and 2 of January, one of February, one of March are complete.
  const json done = wait_for_done_jobs(4);
  ASSERT_GE(done.size(), 4u) << http(http_, "GET", "/api/v1/jobs").body;
  // March's orbit can be done before its file is: the ingest commits as it goes, and
  // the file moves to done/ once the whole of it is stored.
  for (int i = 0; i < 100 && !fs::exists(dir_ / "drop" / "done" / "mar.cadu"); ++i)
    std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(fs::exists(dir_ / "drop" / "done" / "mar.cadu"));

  // A served result equals staracc analyze of the same interval. (The jobs run in the
  // order their orbits settle: the four done need not include orbit 1's.)
  json orbit = json::parse(http(http_, "GET", "/api/v1/orbits/1").body);
  for (int i = 0; i < 150 && orbit["job"]["state"] != "done"; ++i) {
    std::this_thread::sleep_for(200ms);
    orbit = json::parse(http(http_, "GET", "/api/v1/orbits/1").body);
  }
  ASSERT_EQ(orbit["job"]["state"], "done");
  json result = orbit["result"];
  result.erase("orbit");
  // The job's own: what the figures were computed from (the whole of orbit 1).
  EXPECT_TRUE(result["coverage"]["complete"].get<bool>()) << result["coverage"].dump();
  result.erase("coverage");
  const json analyzed = json::parse(run("analyze --db " + db_arg(dir_) + " --json --from " +
                                        orbit["orbit"]["start"].get<std::string>() + " --to " +
                                        orbit["orbit"]["end"].get<std::string>()));
  EXPECT_EQ(result, analyzed);

  // Every link has brought its pass. (Orbits close by the clock, so four done jobs can
  // come from two of the feeds: wait for the third's counters rather than assume them.)
  json links;
  const auto all_fed = [&] {
    links = json::parse(http(http_, "GET", "/api/v1/links").body)["links"];
    return links.size() == 3 && std::all_of(links.begin(), links.end(), [](const json& l) {
             return l["counters"]["cadus"].get<int>() > 0;
           });
  };
  for (int i = 0; i < 100 && !all_fed(); ++i) std::this_thread::sleep_for(100ms);
  ASSERT_EQ(links.size(), 3u);
  for (const auto& l : links) EXPECT_GT(l["counters"]["cadus"].get<int>(), 0) << l["name"];
  EXPECT_EQ(http(http_, "GET", "/api/v1/orbits?limit=abc").status, 400);
  EXPECT_EQ(http(http_, "POST", "/api/v1/orbits/1/reprocess").status,
            403);  // no tokens_file: read-only
  check_metrics(http_);

  EXPECT_EQ(d.terminate(), 0);  // SIGTERM: a clean stop
}

// A level-0 mission (packets back to back, no frames) without dual-unit packets: its
// files arrive over TCP and in the drop directory, its orbits come from its clock
// (METHODS §5) and its angle from unit A's 2 s series (§4, first paragraph).
// #29 through the daemon. A day's pass over TCP: its newest orbit, with no pass after it,
// is closed by the clock and done within the settle time + 10 s of the stream's end.
// Then an older archive numbered from 1 again, in the drop directory: its orbits are
// orbits of their own, the day's keep their ids, bounds and figures, and the repeat is
// counted.
TEST_F(Serve, TheNewestOrbitIsDoneWithoutANextPassAndAnOlderArchiveMovesNoOrbit) {
  const fs::path day = simulate("day.cadu", 3, "2026-01-01T00:00:00Z");
  const fs::path old = simulate("old.cadu", 2, "2025-12-01T00:00:00Z");
  Daemon d(dir_, http_, tcp_, udp_, {"--settle", "2"});
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();
  stream_tcp(day);
  const auto sent = std::chrono::steady_clock::now();
  const json done = wait_for_done_jobs(3, 60s);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_EQ(done.size(), 3u) << http(http_, "GET", "/api/v1/jobs").body;
  std::printf("the newest orbit was done %.1f s after the stream's end (settle 2 s)\n", took);
  EXPECT_LT(took, 2 + 10.0);
  const json before = json::parse(http(http_, "GET", "/api/v1/orbits").body)["orbits"];
  ASSERT_EQ(before.size(), 3u) << before.dump();
  const json newest = json::parse(
      http(http_, "GET", "/api/v1/orbits/@" + std::to_string(before[2]["id"].get<int>())).body);
  EXPECT_EQ(newest["result"]["coverage"]["end"],
            "one nominal period after its start: the next orbit has not arrived");

  fs::copy_file(old, dir_ / "drop" / "old.cadu.tmp");
  fs::rename(dir_ / "drop" / "old.cadu.tmp", dir_ / "drop" / "old.cadu");
  json after;
  auto all_done = [&] {
    after = json::parse(http(http_, "GET", "/api/v1/orbits").body)["orbits"];
    std::size_t orbits = 0, jobs_done = 0;
    for (const json& o : after) {
      if (!o.contains("id")) continue;  // a gap row
      ++orbits;
      jobs_done += o["job"].is_object() && o["job"]["state"] == "done" ? 1u : 0u;
    }
    return orbits > 3 && jobs_done == orbits;
  };
  for (int i = 0; i < 300 && !(fs::exists(dir_ / "drop" / "done" / "old.cadu") && all_done()); ++i)
    std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(all_done()) << after.dump();
  std::map<int, json> by_id;
  std::size_t december = 0;
  for (const json& o : after) {
    if (!o.contains("id")) continue;
    by_id[o["id"].get<int>()] = o;
    december += o["start"].get<std::string>().rfind("2025-12-01T", 0) == 0 ? 1u : 0u;
  }
  EXPECT_GE(december, 2u);
  EXPECT_EQ(by_id.size(), 3 + december);
  for (const json& o : before) {
    const json& now = by_id[o["id"].get<int>()];
    EXPECT_EQ(now["number"], o["number"]);
    EXPECT_EQ(now["start"], o["start"]);
    EXPECT_EQ(now["end"], o["end"]);
    EXPECT_EQ(now["headline"], o["headline"]) << "orbit " << o["number"] << " was run again";
  }
  const std::string metrics = http(http_, "GET", "/metrics").body;
  const std::string repeat = "staracc_orbit_numbering_events_total{kind=\"repeat\"} ";
  const std::size_t at = metrics.find(repeat);
  ASSERT_NE(at, std::string::npos) << metrics;
  EXPECT_GE(std::stoi(metrics.substr(at + repeat.size())), 2);
  EXPECT_EQ(d.terminate(), 0);
}

TEST_F(Serve, ALevel0MissionWithoutDualPacketsIsFedOverTcpAndTheDropDirectory) {
  std::ifstream in(STARACC_MISSION_FILE);
  json m = json::parse(in);
  auto& packets = m["packets"];
  packets.erase(std::remove_if(packets.begin(), packets.end(),
                               [](const json& p) { return p["kind"] == "dual"; }),
                packets.end());
  m["link"]["input"] = "packets";
  m["constants"]["node_time"] = "2026-01-01T00:00:00Z";
  const std::string mission = (dir_ / "pair.json").string();
  std::ofstream(mission) << m.dump();
  const fs::path jan = dir_ / "jan.l0", mar = dir_ / "mar.l0";
  run("simulate --mission " + mission + " --packets --orbits 2.2 --out " + jan.string());
  run("simulate --mission " + mission + " --packets --orbits 1.1 --start 2026-03-01T00:00:00Z " +
      "--out " + mar.string());
  Daemon d(dir_, http_, tcp_, udp_, {"--mission", mission});
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();

  stream_tcp(jan);
  fs::copy_file(mar, dir_ / "drop" / "mar.l0.tmp");
  fs::rename(dir_ / "drop" / "mar.l0.tmp", dir_ / "drop" / "mar.l0");

  // January's orbits 1 and 2, and March's first whole orbit of the clock.
  const json done = wait_for_done_jobs(3);
  ASSERT_GE(done.size(), 3u) << http(http_, "GET", "/api/v1/jobs").body;
  const json orbit = json::parse(http(http_, "GET", "/api/v1/orbits/2").body);
  EXPECT_EQ(orbit["orbit"]["start"], "2026-01-01T01:35:00.000Z");
  const json& angle = orbit["result"]["angle"];
  EXPECT_EQ(angle["samples_from"], "unit A's 2 s series") << angle.dump();
  EXPECT_TRUE(angle["aligned"]["angle_3sigma"].is_number()) << angle.dump();

  const json links = json::parse(http(http_, "GET", "/api/v1/links").body)["links"];
  std::size_t packets_in = 0;
  for (const auto& l : links) {
    EXPECT_EQ(l["counters"]["cadus"], 0) << l.dump();
    EXPECT_EQ(l["counters"]["truncated_packets"], 0) << l.dump();
    packets_in += l["counters"]["packets"].get<std::size_t>();
  }
  EXPECT_GT(packets_in, 3u * 5700 / 2 * 4) << links.dump();
  EXPECT_EQ(d.terminate(), 0);
}

TEST_F(Serve, KilledMidStreamAndRestartedItLosesNothingAndStoresNothingTwice) {
  const fs::path jan = simulate("jan.cadu", 2.2, "2026-01-01T00:00:00Z");
  const std::string clean_db = db_arg(dir_, "clean.db");
  run("ingest --db " + clean_db + " " + jan.string());
  const json want = json::parse(run("analyze --db " + clean_db + " --json"));
  {
    Daemon d(dir_, http_, tcp_, udp_);
    ASSERT_TRUE(d.up());
    stream_tcp(jan, read_file(jan).size() / 2);
    std::this_thread::sleep_for(1500ms);  // past a commit
    d.kill_now();
  }
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up());
  stream_tcp(jan);  // the station sends the pass again
  // Until the store holds the whole pass (the first life's jobs may be done already:
  // its orbits closed by the clock on half the pass), then until its orbits' jobs are.
  const auto samples = [&] {
    const json a = json::parse(run("analyze --db " + db_arg(dir_) + " --json"), nullptr, false);
    return a.is_object() ? a["units"]["APS"]["samples"] : json();
  };
  for (int i = 0; i < 120 && samples() != want["units"]["APS"]["samples"]; ++i)
    std::this_thread::sleep_for(500ms);
  const json done = wait_for_done_jobs(3);
  ASSERT_GE(done.size(), 3u);
  ASSERT_EQ(d.terminate(), 0);
  const json got = json::parse(run("analyze --db " + db_arg(dir_) + " --json"));
  for (const char* unit : {"APS", "CCD"}) {
    EXPECT_EQ(got["units"][unit]["samples"], want["units"][unit]["samples"]) << unit;
    EXPECT_EQ(got["units"][unit]["stars"]["samples"], want["units"][unit]["stars"]["samples"])
        << unit;
  }
  EXPECT_EQ(got["angle"]["input"], want["angle"]["input"]);
  EXPECT_EQ(got["units"]["APS"]["nea"], want["units"]["APS"]["nea"]);
}

TEST_F(Serve, ConnectsToAStationsServerAndReconnectsWhenItDrops) {
  const fs::path jan = simulate("jan.cadu", 1.1, "2026-01-01T00:00:00Z");
  const unsigned short station = free_port(SOCK_STREAM);
  const int listener = listen_on(station);
  ASSERT_GE(listener, 0);
  Daemon d(dir_, http_, tcp_, udp_, {"--tcp-connect", "127.0.0.1:" + std::to_string(station)});
  ASSERT_TRUE(d.up());
  // The daemon connects: send the pass and hang up, as a station ending its pass does.
  const int first = accept(listener, nullptr, nullptr);
  ASSERT_GE(first, 0);
  const auto bytes = read_file(jan);
  ASSERT_EQ(write(first, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  close(first);
  // It comes back for the next pass.
  const int second = accept(listener, nullptr, nullptr);
  EXPECT_GE(second, 0);
  if (second >= 0) close(second);
  close(listener);
  const json done = wait_for_done_jobs(1);
  EXPECT_GE(done.size(), 1u);
  // (An orbit may close by the clock before the whole pass is read: wait for the bytes.)
  const auto client_bytes = [&]() -> std::optional<std::size_t> {
    const json links = json::parse(http(http_, "GET", "/api/v1/links").body)["links"];
    for (const auto& l : links) {
      if (l["kind"] == "tcp-client") return l["counters"]["bytes"].get<std::size_t>();
    }
    return std::nullopt;
  };
  for (int i = 0; i < 100 && client_bytes() != bytes.size(); ++i)
    std::this_thread::sleep_for(100ms);
  EXPECT_EQ(client_bytes(), std::optional<std::size_t>(bytes.size()))
      << http(http_, "GET", "/api/v1/links").body;
  EXPECT_EQ(d.terminate(), 0);
}

// A webhook receiver on loopback: records the Idempotency-Key of each POST and
// answers 200.
class HookReceiver {
 public:
  explicit HookReceiver(unsigned short port) : listener_(listen_on(port)), port_(port) {
    if (listener_ >= 0) thread_ = std::thread([this] { serve(); });
  }
  ~HookReceiver() {
    if (listener_ < 0) return;
    stop_ = true;
    close(connect_tcp(port_));  // wakes the accept
    thread_.join();
    close(listener_);
  }
  bool bound() const { return listener_ >= 0; }
  std::vector<std::string> keys() const {
    const std::lock_guard lock(mutex_);
    return keys_;
  }

 private:
  void serve() {
    while (!stop_) {
      const int c = accept(listener_, nullptr, nullptr);
      if (c < 0 || stop_) {
        if (c >= 0) close(c);
        return;
      }
      std::string req;
      char buf[8192];
      ssize_t n;
      // Headers, then the body its Content-Length gives.
      while (req.find("\r\n\r\n") == std::string::npos && (n = read(c, buf, sizeof buf)) > 0) {
        req.append(buf, static_cast<std::size_t>(n));
      }
      const auto head_end = req.find("\r\n\r\n");
      std::string lower = req.substr(0, head_end);
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      const auto cl = lower.find("content-length: ");
      const std::size_t length = cl == std::string::npos ? 0 : std::stoul(lower.substr(cl + 16));
      while (head_end != std::string::npos && req.size() < head_end + 4 + length &&
             (n = read(c, buf, sizeof buf)) > 0) {
        req.append(buf, static_cast<std::size_t>(n));
      }
      const auto k = lower.find("idempotency-key: ");
      if (k != std::string::npos) {
        const auto end = req.find("\r\n", k);
        const std::lock_guard lock(mutex_);
        keys_.push_back(req.substr(k + 17, end - k - 17));
      }
      const std::string res = "HTTP/1.1 200 OK\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
      (void)!send(c, res.data(), res.size(), MSG_NOSIGNAL);  // the daemon may have given up
      close(c);
    }
  }
  int listener_ = -1;
  unsigned short port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<std::string> keys_;
};

TEST_F(Serve, KilledBetweenOpeningAnAlertAndDeliveringItDeliversItAfterRestart) {
  // Six hours ago, so that its orbits are live rather than backfill; the CCD noisier.
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const long start = std::chrono::duration_cast<std::chrono::seconds>(now).count() - 6L * 3600;
  const fs::path pass = dir_ / "pass.cadu";
  run("simulate --orbits 2.2 --noise CCD=2 --start " + std::to_string(start) + " --out " +
      pass.string());
  const unsigned short hook = free_port(SOCK_STREAM);
  std::ofstream(dir_ / "tokens.json")
      << R"({"tokens": [{"name": "ops-anna", "role": "operate", "token": "anna-0123456789abcdef"}]})";
  fs::permissions(dir_ / "tokens.json", fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(dir_ / "c.json")
      << R"({"tokens_file": ")" << (dir_ / "tokens.json").string()
      << R"(", "alerts": {"webhooks": ["http://127.0.0.1:)" << hook
      << R"(/hook"], "delivery": {"retry_base_s": 0.2, "retry_max_s": 0.5, "timeout_s": 2}}})";
  const std::vector<std::string> config = {"--config", (dir_ / "c.json").string()};
  auto alerts_with_deliveries = [&] {
    json all = json::array();
    const auto r = http(http_, "GET", "/api/v1/alerts?limit=1000");
    if (r.status != 200) return all;
    const json list = json::parse(r.body);
    for (const json& a : list["alerts"]) {
      all.push_back(json::parse(
          http(http_, "GET", "/api/v1/alerts/" + std::to_string(a["id"].get<int>())).body));
    }
    return all;
  };
  std::set<std::string> keys;
  {
    // The receiver is down: the alerts open, their notifications wait in the outbox.
    Daemon d(dir_, http_, tcp_, udp_, config);
    ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();
    fs::copy_file(pass, dir_ / "drop" / "pass.cadu");
    ASSERT_GE(wait_for_done_jobs(2).size(), 2u);
    // Everything the pass brings is stored and evaluated before the kill: the file is
    // done, a scheduling round has seen the last of it, and no job is queued or
    // running. (A job that ran on part of its orbit runs again once the rest is
    // stored, and may open another alert: on a slower store, after the restart.)
    for (int i = 0; i < 300 && !fs::exists(dir_ / "drop" / "done" / "pass.cadu"); ++i)
      std::this_thread::sleep_for(100ms);
    ASSERT_TRUE(fs::exists(dir_ / "drop" / "done" / "pass.cadu"));
    std::this_thread::sleep_for(1500ms);
    for (int i = 0; i < 300; ++i) {
      const json jobs = json::parse(http(http_, "GET", "/api/v1/jobs").body)["jobs"];
      if (std::none_of(jobs.begin(), jobs.end(), [](const json& j) {
            return j["state"] == "queued" || j["state"] == "running";
          }))
        break;
      std::this_thread::sleep_for(100ms);
    }
    // One notification at a time per URL: the oldest has been tried, the rest wait.
    json alerts;
    for (int i = 0; i < 100; ++i) {
      alerts = alerts_with_deliveries();
      if (!alerts.empty() && alerts.back()["deliveries"][0]["attempts"] >= 1) break;
      std::this_thread::sleep_for(100ms);
    }
    ASSERT_FALSE(alerts.empty()) << read_file(dir_ / "serve.log").data();
    for (const json& a : alerts) {
      for (const json& del : a["deliveries"]) {
        EXPECT_EQ(del["state"], "pending");
        keys.insert(del["idempotency_key"].get<std::string>());
      }
    }
    d.kill_now();
  }
  HookReceiver receiver(hook);
  ASSERT_TRUE(receiver.bound());
  Daemon d(dir_, http_, tcp_, udp_, config);
  ASSERT_TRUE(d.up());
  for (int i = 0; i < 300; ++i) {
    const auto got = receiver.keys();
    if (std::set<std::string>(got.begin(), got.end()).size() >= keys.size()) break;
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(500ms);  // nothing more should come
  const auto got = receiver.keys();
  EXPECT_EQ(std::set<std::string>(got.begin(), got.end()), keys);
  EXPECT_EQ(got.size(), keys.size()) << "a notification was sent twice";
  for (const json& a : alerts_with_deliveries()) {
    for (const json& del : a["deliveries"]) EXPECT_EQ(del["state"], "delivered") << del.dump();
  }
  const std::string metrics = http(http_, "GET", "/metrics").body;
  EXPECT_NE(metrics.find("staracc_alerts_open{severity=\"warning\"}"), std::string::npos);
  EXPECT_NE(
      metrics.find("staracc_alert_deliveries{state=\"delivered\"} " + std::to_string(keys.size())),
      std::string::npos)
      << metrics;
  // An operator acknowledges with their token; the log names them, from the token.
  const int first =
      json::parse(http(http_, "GET", "/api/v1/alerts?state=open").body)["alerts"][0]["id"];
  const std::string ack = "/api/v1/alerts/" + std::to_string(first) + "/ack";
  EXPECT_EQ(http(http_, "POST", ack, R"({"comment":"seen\nforged line"})").status, 401);
  const HttpReply acked =
      http(http_, "POST", ack, R"({"comment":"seen\nforged line"})", "anna-0123456789abcdef");
  EXPECT_EQ(acked.status, 200) << acked.body;
  EXPECT_EQ(json::parse(acked.body)["alert"]["ack"]["by"], "ops-anna");
  const std::string log(read_file(dir_ / "serve.log").data(), read_file(dir_ / "serve.log").size());
  EXPECT_NE(log.find("acknowledged by ops-anna: seen\\x0Aforged line"), std::string::npos) << log;
  EXPECT_EQ(d.terminate(), 0);
}

// Sample counts per unit as the API serves them.
std::map<std::string, long> unit_counts(unsigned short port) {
  std::map<std::string, long> out;
  const auto r = http(port, "GET", "/api/v1/units");
  if (r.status != 200) return out;
  const json units = json::parse(r.body)["units"];
  for (const auto& u : units) out[u["name"]] = u["samples"].get<long>();
  return out;
}

// What a clean `staracc ingest` of the files stores, per unit.
std::map<std::string, long> clean_counts(const fs::path& dir, const std::vector<fs::path>& files) {
  const std::string db = db_arg(dir, "clean.db");
  std::string args = "ingest --db " + db;
  for (const auto& f : files) args += " " + f.string();
  run(args);
  std::map<std::string, long> out;
  const json units = json::parse(run("analyze --db " + db + " --json"))["units"];
  for (const auto& [name, u] : units.items()) out[name] = u["samples"].get<long>();
  return out;
}

TEST_F(Serve, TwoStationsAUdpStreamAndADroppedFileAtOnceStoreEverySample) {
  // Each station's pass is a day apart, so every sample is its own; the second
  // station sends the first one's pass too (two stations seeing one pass).
  const fs::path a = simulate("a.cadu", 1.1, "2026-01-01T00:00:00Z");
  const fs::path b = simulate("b.cadu", 1.1, "2026-01-02T00:00:00Z");
  const fs::path u = simulate("u.cadu", 1.1, "2026-01-03T00:00:00Z");
  const fs::path f = simulate("f.cadu", 1.1, "2026-01-04T00:00:00Z");
  const auto want = clean_counts(dir_, {a, b, u, f});
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();
  std::thread first([&] { stream_tcp(a); });
  std::thread second([&] {
    stream_tcp(b);
    stream_tcp(a);
  });
  std::thread datagrams([&] { send_udp(udp_, read_file(u)); });
  fs::copy_file(f, dir_ / "drop" / "f.cadu");
  first.join();
  second.join();
  datagrams.join();
  std::map<std::string, long> got;
  for (int i = 0; i < 200 && !(got == want && fs::exists(dir_ / "drop" / "done" / "f.cadu")); ++i) {
    std::this_thread::sleep_for(100ms);
    got = unit_counts(http_);
  }
  EXPECT_EQ(got, want);
  EXPECT_TRUE(fs::exists(dir_ / "drop" / "done" / "f.cadu"));
  const std::string log(read_file(dir_ / "serve.log").data(), read_file(dir_ / "serve.log").size());
  EXPECT_EQ(log.find("locked"), std::string::npos) << log;
  EXPECT_EQ(d.terminate(), 0);
}

TEST_F(Serve, KilledBeforeItsFirstCommitItStoresWhatArrivedFromTheRawArchive) {
  const fs::path jan = simulate("jan.cadu", 1.1, "2026-01-01T00:00:00Z");
  const auto want = clean_counts(dir_, {jan});
  const auto bytes = read_file(jan);
  {
    Daemon d(dir_, http_, tcp_, udp_);
    ASSERT_TRUE(d.up());
    const int s = connect_tcp(tcp_);
    ASSERT_GE(s, 0);
    ASSERT_EQ(write(s, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
    // Killed as soon as every byte is in the raw archive, the connection still open:
    // the station has nothing more to send and will not send it again.
    const auto archived = [&] {
      std::uintmax_t n = 0;
      std::error_code ec;
      for (auto it = fs::recursive_directory_iterator(dir_ / "s.db.raw", ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file()) n += it->file_size();
      }
      return n;
    };
    for (int i = 0; i < 500 && archived() < bytes.size(); ++i) std::this_thread::sleep_for(2ms);
    d.kill_now();
    close(s);
    ASSERT_EQ(archived(), bytes.size());
  }
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();
  EXPECT_EQ(unit_counts(http_), want);
  const std::string log(read_file(dir_ / "serve.log").data(), read_file(dir_ / "serve.log").size());
  EXPECT_NE(log.find("recovery: "), std::string::npos) << log;
  EXPECT_EQ(d.terminate(), 0);
  // The raw archive alone rebuilds the store.
  std::string raws;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "s.db.raw")) {
    if (e.is_regular_file()) raws += " " + e.path().string();
  }
  run("ingest --db " + db_arg(dir_, "rebuilt.db") + raws);
  const json rebuilt =
      json::parse(run("analyze --db " + db_arg(dir_, "rebuilt.db") + " --json"))["units"];
  for (const auto& [name, n] : want) EXPECT_EQ(rebuilt[name]["samples"].get<long>(), n) << name;
}

// Raw bytes to the API and what comes back.
std::string raw_http(unsigned short port, const std::string& request) {
  const int s = connect_tcp(port);
  if (s < 0) return "";
  (void)!write(s, request.data(), request.size());
  shutdown(s, SHUT_WR);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(s, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(s);
  return out;
}

TEST_F(Serve, RequestsThatAreNotHttpGetAJsonAnswerAndTheDaemonStaysUp) {
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up());
  const std::string garbage = raw_http(http_, "GARBAGE\r\n\r\n");
  EXPECT_EQ(garbage.substr(0, 12), "HTTP/1.1 400") << garbage;
  EXPECT_NE(garbage.find("\"error\""), std::string::npos) << garbage;
  const std::string huge = raw_http(
      http_, "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(9000, 'a') + "\r\n\r\n");
  EXPECT_EQ(huge.substr(0, 12), "HTTP/1.1 431") << huge;
  const std::string length =
      raw_http(http_, "POST /api/v1/analyses HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n");
  EXPECT_EQ(length.substr(0, 12), "HTTP/1.1 400") << length;
  for (const char* target :
       {"/api/v1/jobs?%FF=1", "/api/v1/orbits?from=%FF", "/api/v1/alerts?since=%C0%AF",
        "/api/v1/units/APS/samples?%80", "/api/v1/%FF"}) {
    EXPECT_EQ(http(http_, "GET", target).status, 400) << target;
  }
  EXPECT_TRUE(d.up());
  EXPECT_EQ(d.terminate(), 0);
}

TEST_F(Serve, HeadAnswersAsGetWithoutTheBodyAndEveryAnswerIsDated) {
  Daemon d(dir_, http_, tcp_, udp_);
  ASSERT_TRUE(d.up());
  const std::string get = raw_http(http_, "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
  const std::string head = raw_http(http_, "HEAD /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto header_end = [](const std::string& r) { return r.find("\r\n\r\n") + 4; };
  const std::string get_body = get.substr(header_end(get));
  ASSERT_FALSE(get_body.empty()) << get;
  EXPECT_EQ(head.substr(0, 12), "HTTP/1.1 200") << head;
  EXPECT_EQ(head.size(), header_end(head)) << "HEAD sent a body: " << head;
  EXPECT_NE(head.find("Content-Length: " + std::to_string(get_body.size()) + "\r\n"),
            std::string::npos)
      << head;
  // Date: Tue, 15 Dec 2026 14:05:42 GMT (RFC 9110 §5.6.7).
  const std::size_t date = get.find("\r\nDate: ");
  ASSERT_NE(date, std::string::npos) << get;
  const std::string value = get.substr(date + 8, get.find("\r\n", date + 2) - date - 8);
  EXPECT_EQ(value.size(), 29u) << value;
  EXPECT_EQ(value.substr(25), " GMT") << value;
  EXPECT_EQ(d.terminate(), 0);
}

TEST_F(Serve, ItsJsonLogIsAnObjectPerLineWithAnAccessLineAtDebug) {
  Daemon d(dir_, http_, tcp_, udp_, {"--log-level", "debug", "--log-format", "json"});
  ASSERT_TRUE(d.up());
  EXPECT_EQ(http(http_, "GET", "/api/v1/orbits?limit=1").status, 200);
  EXPECT_EQ(d.terminate(), 0);
  std::ifstream log(dir_ / "serve.log");
  std::string line;
  std::size_t lines = 0;
  bool access = false;
  while (std::getline(log, line)) {
    const json j = json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << "not a JSON object: " << line;
    EXPECT_TRUE(j["time"].is_string() && j["level"].is_string() && j["message"].is_string())
        << line;
    ++lines;
    const std::string m = j["message"];
    access = access || (j["level"] == "debug" && m.starts_with("http: ") &&
                        m.find(" 127.0.0.1:") != std::string::npos &&
                        m.find(" GET /api/v1/orbits?limit=1 200 ") != std::string::npos);
  }
  EXPECT_GT(lines, 3u);
  EXPECT_TRUE(access) << "no access line for the request";
}

TEST_F(Serve, AtTheDescriptorLimitItBacksOffAndAcceptsAgainOnceDescriptorsAreFree) {
#ifdef STARACC_SANITIZED
  // UBSan's vptr check opens a pipe to test whether memory is readable; out of
  // descriptors it fails and reports a valid object as invalid. The dev build runs it.
  GTEST_SKIP() << "not under the sanitizers: they need descriptors of their own";
#endif
  const fs::path jan = simulate("jan.cadu", 0.3, "2026-01-01T00:00:00Z");
  Daemon d(dir_, http_, tcp_, udp_, {}, 128);
  ASSERT_TRUE(d.up()) << read_file(dir_ / "serve.log").data();
  std::vector<int> idle;
  for (int i = 0; i < 200; ++i) {
    const int s = connect_tcp(tcp_);
    if (s >= 0) idle.push_back(s);
  }
  std::this_thread::sleep_for(500ms);  // the daemon runs out of descriptors accepting them
  for (int s : idle) close(s);
  // It answers again once its backoff (at most 2 s a pause) has passed.
  bool up = false;
  for (int i = 0; i < 100 && !up; ++i) {
    up = d.up();
    if (!up) std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(up) << "the API stopped answering";
  stream_tcp(jan);  // a station after the storm is read and stored
  std::map<std::string, long> got;
  for (int i = 0; i < 100 && got["APS"] == 0; ++i) {
    std::this_thread::sleep_for(100ms);
    got = unit_counts(http_);
  }
  EXPECT_GT(got["APS"], 0);
  const json links = json::parse(http(http_, "GET", "/api/v1/links").body)["links"];
  long accept_errors = 0;
  for (const auto& l : links) accept_errors += l["accept_errors"].get<long>();
  // Where the descriptors ran out first depends on timing: in the accept (counted in
  // /links) or in opening the station's raw archive (the station is refused). Either
  // way it was said, and the daemon went on.
  const std::string log(read_file(dir_ / "serve.log").data(), read_file(dir_ / "serve.log").size());
  EXPECT_TRUE(accept_errors > 0 || log.find("Too many open files") != std::string::npos)
      << links.dump() << log;
  EXPECT_EQ(d.terminate(), 0);
}

// Under the sanitizers a third of the data and of each analysis: the same paths (one
// analysis thread, four slots, eight requests at once), at a third of the minute.
#ifdef STARACC_SANITIZED
constexpr double kAnalysedOrbits = 10;
constexpr const char* kAnalysedBody =
    R"({"from":"2026-01-01T00:00:00Z","to":"2026-01-01T16:00:00Z"})";
#else
constexpr double kAnalysedOrbits = 30;
constexpr const char* kAnalysedBody =
    R"({"from":"2026-01-01T00:00:00Z","to":"2026-01-03T00:00:00Z"})";
#endif

TEST_F(Serve, AnalysesRunOffTheIoThreadsAndA503SaysWhenToComeBack) {
  const fs::path days = simulate("days.cadu", kAnalysedOrbits, "2026-01-01T00:00:00Z");
  std::ofstream(dir_ / "tokens.json")
      << R"({"tokens": [{"name": "admin", "role": "admin", "token": "admin-0123456789abcdef"}]})";
  fs::permissions(dir_ / "tokens.json", fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(dir_ / "c.json") << R"({"tokens_file": ")" << (dir_ / "tokens.json").string()
                                 << R"("})";
  Daemon d(dir_, http_, tcp_, udp_, {"--config", (dir_ / "c.json").string()});
  ASSERT_TRUE(d.up());
  fs::copy_file(days, dir_ / "drop" / "days.cadu");
  for (int i = 0; i < 300 && !fs::exists(dir_ / "drop" / "done" / "days.cadu"); ++i)
    std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(fs::exists(dir_ / "drop" / "done" / "days.cadu"));
  // Eight analyses of two days (under the sanitizers 16 h) at once: one thread, four slots.
  std::vector<std::thread> clients;
  std::mutex m;
  std::vector<std::string> replies;
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([&] {
      const std::string body = kAnalysedBody;
      // Raw, for the Retry-After header that http() does not keep.
      const std::string raw =
          raw_http(http_,
                   "POST /api/v1/analyses HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
                   "Authorization: Bearer admin-0123456789abcdef\r\nContent-Length: " +
                       std::to_string(body.size()) + "\r\n\r\n" + body);
      const std::lock_guard lock(m);
      replies.push_back(raw);
    });
  }
  // Meanwhile the health check answers at once.
  std::this_thread::sleep_for(100ms);
  double worst_ms = 0;
  for (int i = 0; i < 10; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(http(http_, "GET", "/healthz").status, 200);
    worst_ms = std::max(
        worst_ms,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    std::this_thread::sleep_for(20ms);
  }
  for (auto& c : clients) c.join();
  EXPECT_LT(worst_ms, 100.0);
  int ok = 0, busy = 0;
  for (const std::string& r : replies) {
    if (r.rfind("HTTP/1.1 200", 0) == 0) ++ok;
    if (r.rfind("HTTP/1.1 503", 0) == 0) {
      ++busy;
      EXPECT_NE(r.find("Retry-After: 5"), std::string::npos) << r.substr(0, 300);
    }
  }
  EXPECT_EQ(ok + busy, 8);
  EXPECT_GE(ok, 4);
  EXPECT_GE(busy, 1);
  EXPECT_EQ(d.terminate(), 0);
}

// Everything the kill loop compares: rows per unit, each orbit's job and headline
// figures, and each alert with its state and count.
struct StoreState {
  std::map<std::string, long> units;
  std::map<int, std::string> jobs;  // orbit -> state and the APS NEA
  std::map<std::string, std::string> alerts;
  bool operator==(const StoreState&) const = default;
};

StoreState store_state(unsigned short port) {
  StoreState st;
  st.units = unit_counts(port);
  const auto orbits = http(port, "GET", "/api/v1/orbits?limit=1000");
  if (orbits.status == 200) {
    const json list = json::parse(orbits.body)["orbits"];
    for (const auto& o : list) {
      if (o.contains("gap")) continue;  // orbits not received between two passes
      const json job = o.value("job", json());
      st.jobs[o.value("number", 0)] =
          job.is_null() ? "none"
                        : job.value("state", "?") + " " + o.value("headline", json()).dump();
    }
  }
  const auto alerts = http(port, "GET", "/api/v1/alerts?limit=1000");
  if (alerts.status == 200) {
    const json list = json::parse(alerts.body)["alerts"];
    for (const auto& a : list) {
      st.alerts[a.value("rule", "?") + " " + a.value("subject", "?") + " " +
                a.value("axis", json()).dump()] =
          a.value("state", "?") + " count " + a.value("count", json()).dump();
    }
  }
  return st;
}

// Each alert and its state, without its count.
std::map<std::string, std::string> alert_states(const StoreState& st) {
  std::map<std::string, std::string> out;
  for (const auto& [key, state] : st.alerts) out[key] = state.substr(0, state.find(' '));
  return out;
}

long count_of(const std::string& state_and_count) {
  return std::stol(state_and_count.substr(state_and_count.rfind(' ') + 1));
}

// Every track's evaluated orbits in the order their events were written, one line per
// track, ending "twice" where an orbit was applied to the track again.
std::string event_orbits(const fs::path& dir) {
  // Each event's orbit id and on-board start (ids are in the order orbits were found,
  // which four feeds and the kills shuffle; the engine goes by the start).
  const auto rows = shell(query_command(
      dir,
      "SELECT a.rule || ' ' || a.subject || ' ' || a.backfill || '|' || e.orbit, o.start FROM "
      "alert_event e JOIN alert a ON a.id = e.alert_id JOIN orbit o ON o.id = e.orbit "
      "WHERE e.orbit IS NOT NULL ORDER BY e.id"));
  EXPECT_EQ(rows.first, 0) << "the alert events could not be read: " << rows.second;
  std::map<std::string, std::vector<std::pair<long, double>>> tracks;
  std::istringstream in(rows.second);
  for (std::string line; std::getline(in, line);) {
    const auto bar = line.rfind('|');
    const auto id_bar = bar == std::string::npos ? bar : line.rfind('|', bar - 1);
    if (id_bar != std::string::npos) {
      tracks[line.substr(0, id_bar)].emplace_back(
          std::stol(line.substr(id_bar + 1, bar - id_bar - 1)), std::stod(line.substr(bar + 1)));
    }
  }
  std::string out;
  for (const auto& [name, orbits] : tracks) {
    out += name + ":";
    for (const auto& o : orbits) out += " " + std::to_string(o.first);
    // An alert's events each come from an orbit newer on board than the last: the
    // engine applies an orbit once (the track's last orbit), whatever the kills.
    for (std::size_t i = 1; i < orbits.size(); ++i) {
      if (orbits[i].second <= orbits[i - 1].second) {
        out += " twice";
        break;
      }
    }
    out += "\n";
  }
  return out;
}

// The four feeds of a busy ground segment, sending their passes once.
void feed_everything(unsigned short tcp, unsigned short udp,
                     const std::vector<std::vector<char>>& passes) {
  auto station = [tcp](const std::vector<char>& bytes) {
    const int s = connect_tcp(tcp);
    if (s < 0) return;
    for (std::size_t i = 0; i < bytes.size(); i += 65536) {
      const auto n = std::min<std::size_t>(65536, bytes.size() - i);
      if (send(s, bytes.data() + i, n, MSG_NOSIGNAL) <= 0) break;  // the daemon was killed
    }
    close(s);
  };
  std::thread a([&] { station(passes[0]); });
  std::thread b([&] { station(passes[1]); });
  std::thread u([&] { send_udp(udp, passes[2]); });
  a.join();
  b.join();
  u.join();
}

TEST_F(Serve, KilledTwentyTimesWhileFourFeedsStreamItEndsAsACleanRunDoes) {
  signal(SIGPIPE, SIG_IGN);  // the feeds write to a daemon that is killed under them
  const std::vector<fs::path> files = {simulate("a.cadu", 1.1, "2026-01-01T00:00:00Z"),
                                       simulate("b.cadu", 1.1, "2026-01-02T00:00:00Z"),
                                       simulate("u.cadu", 1.1, "2026-01-03T00:00:00Z"),
                                       simulate("f.cadu", 1.1, "2026-01-04T00:00:00Z")};
  std::vector<std::vector<char>> passes;
  for (const auto& f : files) passes.push_back(read_file(f));
  const std::vector<std::string> settle = {"--settle", "2"};
  // Each daemon below waits until every sample is stored, every complete orbit's job
  // is done and the dropped file is in done/.
  auto finish = [&](const fs::path& dir, unsigned short port) {
    const auto want = clean_counts(dir, files);
    StoreState st;
    bool finished = false;
    std::size_t done = 0;
    for (int i = 0; i < 600 && !finished; ++i) {
      if (i > 0) std::this_thread::sleep_for(100ms);
      st = store_state(port);
      done = 0;
      for (const auto& [orbit, job] : st.jobs) done += job.rfind("done", 0) == 0 ? 1u : 0u;
      // Four passes of 1.1 orbits: eight orbits, the last closed by the clock (#29).
      finished = st.units == want && st.jobs.size() == 8 && done == 8 &&
                 fs::exists(dir / "drop" / "done" / "f.cadu");
    }
    EXPECT_TRUE(finished) << st.jobs.size() << " orbits, " << done << " done, units "
                          << (st.units == want ? "as a clean ingest" : "differ");
    // A job's alerts are written after it is done, by its evaluation, whose last
    // transaction marks the job evaluated: wait for that, not for a guess of how long it
    // takes (under ASan, with the store writer busy, 1.5 s was once too short).
    const std::string unevaluated = query_command(
        dir, "SELECT count(*) FROM job WHERE evaluated = 0 AND state IN ('done', 'failed')");
    std::string left = shell(unevaluated).second;
    for (int i = 0; i < 300 && left != "0\n"; ++i) {
      std::this_thread::sleep_for(100ms);
      left = shell(unevaluated).second;
    }
    EXPECT_EQ(left, "0\n") << "jobs done but not evaluated";
    return store_state(port);
  };

  // The clean run, in a directory of its own.
  const fs::path clean_dir = dir_ / "clean";
  fs::create_directories(clean_dir / "drop");
  StoreState clean;
  {
    Daemon d(clean_dir, http_, tcp_, udp_, settle);
    ASSERT_TRUE(d.up());
    fs::copy_file(files[3], clean_dir / "drop" / "f.cadu");
    feed_everything(tcp_, udp_, passes);
    clean = finish(clean_dir, http_);
    EXPECT_EQ(d.terminate(), 0);
  }
  ASSERT_GE(clean.jobs.size(), 4u);

  // Twenty lives, each SIGKILLed at a random moment while the feeds stream; under the
  // sanitizers ten (each life is the same paths, at three times the cost).
#ifdef STARACC_SANITIZED
  constexpr int kLives = 10;
#else
  constexpr int kLives = 20;
#endif
  fs::create_directories(dir_ / "drop");
  fs::copy_file(files[3], dir_ / "drop" / "f.cadu");
  std::srand(2027);
  for (int life = 0; life < kLives; ++life) {
    Daemon d(dir_, http_, tcp_, udp_, settle);
    ASSERT_TRUE(d.up()) << "life " << life << ": " << read_file(dir_ / "serve.log").data();
    std::thread feeds([&] { feed_everything(tcp_, udp_, passes); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50 + std::rand() % 1500));
    d.kill_now();
    feeds.join();
  }
  // Then a life that is let finish, the stations sending their passes once more.
  Daemon d(dir_, http_, tcp_, udp_, settle);
  ASSERT_TRUE(d.up());
  feed_everything(tcp_, udp_, passes);
  const StoreState killed = finish(dir_, http_);
  EXPECT_EQ(killed.units, clean.units);
  EXPECT_EQ(killed.jobs, clean.jobs);
  // Alerts follow the orbits in the order their jobs are evaluated, and an orbit
  // evaluated after a newer one changes no alert (docs/alerts.md, "Lifecycle"). The
  // kills reorder the orbits (a pass cut by a kill completes in a later life, after a
  // newer day's orbit), and so do four feeds at once in the clean run itself (under
  // ASan its day-1 orbit was once evaluated after day 2's): an alert's count may differ
  // from the clean run's by the orbits either run skipped. A data gap is raised by a
  // pass's last, partial orbit only where that orbit is judged before the next pass's
  // (it is held until more data comes, docs/store.md): which comes first is the order
  // of arrival (issue 31), which the kills change, so data_gap alerts are left out of
  // the comparison. What a kill must never do is lose an evaluation or apply one twice:
  const auto without_gaps = [](std::map<std::string, std::string> states) {
    std::erase_if(states, [](const auto& kv) { return kv.first.rfind("data_gap ", 0) == 0; });
    return states;
  };
  EXPECT_EQ(without_gaps(alert_states(killed)), without_gaps(alert_states(clean)));
  const std::string killed_events = event_orbits(dir_);
  const std::string clean_events = event_orbits(clean_dir);
  EXPECT_EQ(killed_events.find("twice"), std::string::npos) << killed_events;
  EXPECT_EQ(clean_events.find("twice"), std::string::npos) << clean_events;
  // Each of the 8 orbits applied at most once: no count above 8.
  for (const auto& [key, state] : killed.alerts) {
    EXPECT_LE(count_of(state), 8) << key << "\n" << killed_events << "\n" << clean_events;
  }
  EXPECT_EQ(d.terminate(), 0);
  if (!staracc::testing::testing_postgres()) {  // PostgreSQL has no integrity_check
    const auto check = shell(query_command(dir_, "PRAGMA integrity_check"));
    EXPECT_EQ(check.second, "ok\n");
  }
}

// What a shell command printed (stdout), and its exit status.
std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST_F(Serve, OverTlsCurlReadsAndWritesWithItsToken) {
  const std::string cert = (dir_ / "cert.pem").string(), key = (dir_ / "key.pem").string();
  ASSERT_EQ(shell("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
                  "-addext subjectAltName=IP:127.0.0.1 -keyout " +
                  key + " -out " + cert + " 2>/dev/null")
                .first,
            0);
  std::ofstream(dir_ / "tokens.json")
      << R"({"tokens": [{"name": "admin", "role": "admin", "token": "admin-0123456789abcdef"}]})";
  fs::permissions(dir_ / "tokens.json", fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(dir_ / "c.json") << R"({"tokens_file": ")" << (dir_ / "tokens.json").string()
                                 << R"(", "tls": {"certificate": ")" << cert << R"(", "key": ")"
                                 << key << R"("}})";
  Daemon d(dir_, http_, tcp_, udp_, {"--config", (dir_ / "c.json").string()}, 0,
           /*plain_http=*/false);
  const std::string url = "https://127.0.0.1:" + std::to_string(http_);
  const std::string curl = "curl -s --max-time 5 --cacert " + cert + " ";
  std::pair<int, std::string> health{-1, ""};
  for (int i = 0; i < 100 && health.first != 0; ++i) {
    health = shell(curl + url + "/healthz");
    if (health.first != 0) std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(health.first, 0) << read_file(dir_ / "serve.log").data();
  EXPECT_NE(health.second.find("\"ok\""), std::string::npos) << health.second;
  // A write with the token over TLS; without it, 401 and the challenge.
  const auto refused =
      shell(curl + "-o /dev/null -w '%{http_code}' -X POST " + url + "/api/v1/orbits/1/reprocess");
  EXPECT_EQ(refused.second, "401");
  const auto analysed = shell(
      curl +
      "-o /dev/null -w '%{http_code}' -X POST -H 'Authorization: Bearer admin-0123456789abcdef' "
      "-d '{\"from\":\"2026-01-01T00:00:00Z\",\"to\":\"2026-01-01T00:10:00Z\"}' " +
      url + "/api/v1/analyses");
  EXPECT_EQ(analysed.second, "200");
  // Plain HTTP to the TLS port is not served, and the daemon stays up.
  EXPECT_EQ(http(http_, "GET", "/healthz").status, 0);
  EXPECT_EQ(shell(curl + url + "/healthz").first, 0);
  EXPECT_EQ(d.terminate(), 0);
}

}  // namespace

namespace {

// A notify socket as systemd gives one (sd_notify(3)): the datagrams the daemon sends.
class NotifySocket {
 public:
  NotifySocket() : path_(fs::temp_directory_path() / ("sa-notify-" + std::to_string(getpid()))) {
    fs::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
    const timeval tv{0, 100000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() {
    close(fd_);
    fs::remove(path_);
  }
  const fs::path& path() const { return path_; }
  // Every message that arrives within `d`.
  std::vector<std::string> read_for(std::chrono::milliseconds d) {
    std::vector<std::string> out;
    const auto until = std::chrono::steady_clock::now() + d;
    char buf[4096];
    while (std::chrono::steady_clock::now() < until) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n > 0) out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

TEST_F(Serve, UnderSystemdItSaysReadyWithItsStatusPingsTheWatchdogAndSaysWhenItStops) {
  NotifySocket notify;
  ::setenv("NOTIFY_SOCKET", notify.path().c_str(), 1);
  // Pings every second while every loop has beaten within 1.5 s (they beat each second).
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  Daemon d(dir_, http_, tcp_, udp_, {"--workers", "2"});
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ASSERT_TRUE(d.up());
  const std::vector<std::string> running = notify.read_for(3500ms);
  // What it is doing while it starts, then READY with the first status of the running
  // daemon.
  const auto ready = std::find_if(running.begin(), running.end(), [](const std::string& m) {
    return m.find("READY=1") != std::string::npos;
  });
  ASSERT_NE(ready, running.end());
  ASSERT_NE(ready, running.begin());
  EXPECT_EQ(running.front(), "STATUS=starting: opening and migrating the store");
  EXPECT_NE(ready->find("STATUS=links: 2 listening, 1 watching; jobs queued: 0; alerts open: 0"),
            std::string::npos)
      << *ready;
  const auto pings = std::count(running.begin(), running.end(), std::string("WATCHDOG=1"));
  EXPECT_GE(pings, 3) << "in 3.5 s at a ping every second";
  EXPECT_EQ(d.terminate(), 0);
  const std::vector<std::string> stopped = notify.read_for(300ms);
  EXPECT_TRUE(std::any_of(stopped.begin(), stopped.end(), [](const std::string& m) {
    return m.find("STOPPING=1") != std::string::npos;
  }));
}

TEST(ServeConfig, ABadConfigIsRefusedAtStartWithTheKeyAndTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("staracc-config-" + std::to_string(getpid()));
  fs::create_directories(dir);
  auto refused = [&](const std::string& text) {
    std::ofstream(dir / "c.json") << text;
    std::string out;
    FILE* p = popen(
        (std::string(STARACC_BINARY) + " serve --config " + (dir / "c.json").string() + " 2>&1")
            .c_str(),
        "r");
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = pclose(p);
    EXPECT_EQ(WEXITSTATUS(status), 2) << out;
    return out;
  };
  EXPECT_NE(refused(R"({"settle_s": -5})").find("settle_s: must be a number of seconds, 0 or more"),
            std::string::npos);
  EXPECT_NE(refused(R"({"listen": "localhost"})").find("listen: 'localhost' is not HOST:PORT"),
            std::string::npos);
  EXPECT_NE(refused(R"({"dropdir": "/tmp"})").find("dropdir: unknown setting"), std::string::npos);
  EXPECT_NE(refused(R"({"db": 7})").find("db: must be a string"), std::string::npos);
  EXPECT_NE(refused(R"({"token": "s3cret"})").find("token: tokens are no longer given here"),
            std::string::npos);
  std::ofstream(dir / "open.json")
      << R"({"tokens": [{"name": "a", "role": "admin", "token": "0123456789abcdef"}]})";
  fs::permissions(dir / "open.json", fs::perms::all);
  EXPECT_NE(refused(R"({"tokens_file": ")" + (dir / "open.json").string() + R"("})")
                .find("readable by its owner only"),
            std::string::npos);
  EXPECT_NE(refused(R"({"alerts": {"rules": {"nea": {"limit": "high"}}}})")
                .find("alerts.rules.nea.limit: must be a number"),
            std::string::npos);
  // The commented sample parses.
  std::string out;
  FILE* p = popen((std::string(STARACC_BINARY) + " serve --help 2>&1").c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  EXPECT_EQ(pclose(p), 0);
  EXPECT_NE(out.find("--tcp-connect"), std::string::npos);
  fs::remove_all(dir);
}

// The serve.log text, and how often `line` is in it.
std::string log_text(const fs::path& dir) {
  const auto bytes = read_file(dir / "serve.log");
  return {bytes.data(), bytes.size()};
}
std::size_t occurrences(const std::string& text, const std::string& line) {
  std::size_t n = 0;
  for (auto at = text.find(line); at != std::string::npos; at = text.find(line, at + 1)) ++n;
  return n;
}

TEST_F(Serve, ASighupReloadsTokensWebhooksAndTheLogLevelWithoutDroppingAStation) {
  // Live orbits (six hours ago), the CCD noisy enough to open alerts.
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const long start = std::chrono::duration_cast<std::chrono::seconds>(now).count() - 6L * 3600;
  const fs::path pass = dir_ / "pass.cadu";
  run("simulate --orbits 2.2 --noise CCD=2 --start " + std::to_string(start) + " --out " +
      pass.string());
  const auto want = clean_counts(dir_, {pass});
  const unsigned short hook = free_port(SOCK_STREAM);
  HookReceiver receiver(hook);
  ASSERT_TRUE(receiver.bound());
  const fs::path config = dir_ / "c.json";
  std::ofstream(config) << R"({"log_level": "info"})";
  NotifySocket notify;
  ::setenv("NOTIFY_SOCKET", notify.path().c_str(), 1);
  Daemon d(dir_, http_, tcp_, udp_, {"--config", config.string()});
  ::unsetenv("NOTIFY_SOCKET");
  ASSERT_TRUE(d.up()) << log_text(dir_);
  const std::string token = "anna-0123456789abcdef";
  EXPECT_EQ(http(http_, "POST", "/api/v1/alerts/1/ack", "{}", token).status, 403);  // read-only

  // A station streams the first third, and stays connected through the reload.
  const auto bytes = read_file(pass);
  const int station = connect_tcp(tcp_);
  ASSERT_GE(station, 0);
  const std::size_t third = bytes.size() / 3;
  ASSERT_EQ(write(station, bytes.data(), third), static_cast<ssize_t>(third));

  std::ofstream(dir_ / "tokens.json")
      << R"({"tokens": [{"name": "ops-anna", "role": "operate", "token": ")" << token << R"("}]})";
  fs::permissions(dir_ / "tokens.json", fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(config) << R"({"log_level": "debug", "workers": 2, "tokens_file": ")"
                        << (dir_ / "tokens.json").string()
                        << R"(", "alerts": {"webhooks": ["http://127.0.0.1:)" << hook
                        << R"(/hook"]}})";
  (void)notify.read_for(100ms);  // what it said while starting
  d.hangup();
  for (int i = 0; i < 100 && log_text(dir_).find("reload: done") == std::string::npos; ++i)
    std::this_thread::sleep_for(50ms);
  const std::string reloaded = log_text(dir_);
  EXPECT_NE(reloaded.find("reload: done: 16 alert rule(s) on, 1 webhook(s), 1 token(s)"),
            std::string::npos)
      << reloaded;
  EXPECT_NE(reloaded.find("reload: workers changed; it takes effect at a restart"),
            std::string::npos);
  const std::vector<std::string> said = notify.read_for(300ms);
  const auto reloading = std::find_if(said.begin(), said.end(), [](const std::string& m) {
    return m.rfind("RELOADING=1\nSTATUS=reloading the config\nMONOTONIC_USEC=", 0) == 0;
  });
  ASSERT_NE(reloading, said.end());
  EXPECT_TRUE(std::any_of(reloading, said.end(), [](const std::string& m) {
    return m.rfind("READY=1\nSTATUS=links: ", 0) == 0;
  }));

  // The rest of the pass on the same connection; its orbits' alerts go to the webhook
  // the reload added, and the operator acknowledges with the token it loaded.
  ASSERT_EQ(write(station, bytes.data() + third, bytes.size() - third),
            static_cast<ssize_t>(bytes.size() - third));
  close(station);
  ASSERT_GE(wait_for_done_jobs(2).size(), 2u) << log_text(dir_);
  std::map<std::string, long> got;
  for (int i = 0; i < 100 && got != want; ++i) {
    got = unit_counts(http_);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(got, want);
  for (int i = 0; i < 100 && receiver.keys().empty(); ++i) std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(receiver.keys().empty()) << log_text(dir_);
  EXPECT_EQ(http(http_, "POST", "/api/v1/alerts/1/ack", "{}").status, 401);
  EXPECT_EQ(http(http_, "POST", "/api/v1/alerts/1/ack", "{}", token).status, 200);
  const std::string after = log_text(dir_);
  EXPECT_EQ(occurrences(after, "station connected from"), 1u) << after;
  EXPECT_NE(after.find(" POST /api/v1/alerts/1/ack 200 "), std::string::npos)
      << "the access log of debug level\n"
      << after;

  // A config with a mistake changes nothing, and says why.
  std::ofstream(config) << R"({"log_level": "loud"})";
  d.hangup();
  for (int i = 0; i < 100 && log_text(dir_).find("the running settings stay") == std::string::npos;
       ++i)
    std::this_thread::sleep_for(50ms);
  EXPECT_NE(
      log_text(dir_).find(
          "c.json: log_level: must be debug, info, warning or error; the running settings stay"),
      std::string::npos)
      << log_text(dir_);
  EXPECT_EQ(http(http_, "POST", "/api/v1/alerts/1/shelve", R"({"duration_s": 3600})", token).status,
            200);
  EXPECT_NE(log_text(dir_).find(" POST /api/v1/alerts/1/shelve 200 "), std::string::npos);
  EXPECT_EQ(d.terminate(), 0);
}

}  // namespace
