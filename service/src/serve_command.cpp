// SPDX-License-Identifier: Apache-2.0
// staracc serve: the daemon. Links feed the store, a worker finds the orbits and runs
// their jobs, and the HTTP API answers operators (docs/operations.md).

#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/api/http_server.hpp"
#include "staracc/core/time.hpp"
#include "staracc/daemon/alert_threads.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/daemon.hpp"
#include "staracc/daemon/links.hpp"
#include "staracc/daemon/log.hpp"
#include "staracc/daemon/metrics.hpp"
#include "staracc/daemon/settings.hpp"
#include "staracc/daemon/start_checks.hpp"
#include "staracc/daemon/store_writer.hpp"
#include "staracc/daemon/systemd.hpp"
#include "staracc/jobs/lease_keeper.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/jobs/worker_pool.hpp"

namespace staracc::service {
namespace {

// Stations and clients each hold a descriptor: the soft limit (often 1024) is raised
// to the hard one, so that the limit is the system's and not a default's.
void raise_descriptor_limit() {
  rlimit l{};
  if (getrlimit(RLIMIT_NOFILE, &l) != 0 || l.rlim_cur >= l.rlim_max) return;
  const rlim_t before = l.rlim_cur;
  l.rlim_cur = l.rlim_max;
  if (setrlimit(RLIMIT_NOFILE, &l) == 0) {
    log(Level::kDebug, "descriptor limit raised from " + std::to_string(before) + " to " +
                           std::to_string(l.rlim_max));
  }
}

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};
void on_signal(int) { g_stop = true; }
void on_hangup(int) { g_reload = true; }

// The flags of staracc serve as given; empty is not given.
struct ServeFlags {
  std::string config_path, db, read_db, mission_path, listen, tcp_listen, udp_listen, drop_dir,
      raw_dir, settle, drop_settle, workers;
  std::vector<std::string> tcp_connect;
  bool create_dirs = false;
  std::string log_level, log_format;
};

// The flags; an exit code when there is nothing to run (--help, or a usage error).
std::optional<int> parse_serve_flags(std::span<char* const> args, ServeFlags& f) {
  OptionParser p(
      "staracc serve [--config FILE] [--db PATH] [--listen HOST:PORT] [--tcp-listen HOST:PORT] ...",
      "Runs the daemon: ingests the links continuously, finds each orbit, runs its\n"
      "accuracy job once the orbit is complete and its data has settled (again when\n"
      "late data arrives), and answers the JSON HTTP API (docs/operations.md). The\n"
      "flags override the config file; with neither, the database is ./staracc.db and\n"
      "the API listens on 127.0.0.1:8080. SIGTERM or SIGINT stops it cleanly; SIGHUP\n"
      "reloads the config's alert rules, webhooks, tokens, CORS origins and log settings\n"
      "without dropping a link.");
  p.value("config", "FILE", "JSON config file (deploy/staracc.json is a commented sample)",
          &f.config_path);
  p.value("db", "PATH|URI",
          "the store: an SQLite file (default ./staracc.db) or a postgresql:// URI", &f.db);
  p.value("read-db", "URI",
          "the API reads from this streaming replica of --db (its writes go to --db)", &f.read_db);
  p.mission(&f.mission_path);
  p.value("listen", "HOST:PORT", "the HTTP API (default 127.0.0.1:8080)", &f.listen);
  p.value("tcp-listen", "HOST:PORT", "accept stations streaming CADUs over TCP", &f.tcp_listen);
  p.values("tcp-connect", "HOST:PORT", "connect to a station's TCP server (repeatable; reconnects)",
           &f.tcp_connect);
  p.value("udp-listen", "HOST:PORT", "receive datagrams of whole CADUs", &f.udp_listen);
  p.value("drop-dir", "DIR",
          "ingest archive files dropped here, then move them to done/ or failed/", &f.drop_dir);
  p.value("raw-dir", "DIR", "archive every byte the live links receive here first (default DB.raw)",
          &f.raw_dir);
  p.flag("create-dirs", "make the drop directory if it does not exist", &f.create_dirs);
  p.value("log-level", "LEVEL", "debug (each request too), info, warning or error (default info)",
          &f.log_level);
  p.value("log-format", "FORMAT", "text, or json: one object per line (default text)",
          &f.log_format);
  p.value("settle", "SECONDS",
          "an orbit's data unchanged this long before its job runs (default 300)", &f.settle);
  p.value("drop-settle", "SECONDS",
          "a dropped file unchanged this long before it is taken (default 5)", &f.drop_settle);
  p.value("workers", "N", "job threads (default 1); 0 leaves the jobs to staracc worker processes",
          &f.workers);
  return p.parse_command_line(args, "staracc serve");
}

// The config file with the flags over it; an error is a usage error.
Result<ServeConfig> effective_config(const ServeFlags& f) {
  ServeConfig config;
  if (!f.config_path.empty()) {
    auto c = load_config(f.config_path);
    if (!c) return c.failure();
    config = std::move(c).value();
  }
  if (!f.db.empty()) config.db = f.db;
  if (!f.read_db.empty()) config.read_db = f.read_db;
  if (!f.mission_path.empty()) config.mission = f.mission_path;
  if (!f.drop_dir.empty()) config.drop_dir = f.drop_dir;
  config.create_dirs = config.create_dirs || f.create_dirs;
  if (!f.log_level.empty()) config.log_level = f.log_level;
  if (!f.log_format.empty()) config.log_format = f.log_format;
  if (!parse_level(config.log_level))
    return make_error("--log-level " + config.log_level + ": debug, info, warning or error");
  if (!parse_log_format(config.log_format))
    return make_error("--log-format " + config.log_format + ": text or json");
  if (!f.raw_dir.empty()) config.raw_dir = f.raw_dir;
  // Beside an SQLite file; for a PostgreSQL store, in the working directory (the
  // bytes are kept on the daemon's own disk either way).
  if (config.raw_dir.empty())
    config.raw_dir = store::is_postgres_location(config.db) ? "staracc.raw" : config.db + ".raw";
  if (!f.listen.empty()) {
    auto e = parse_endpoint(f.listen, "--listen");
    if (!e) return e.failure();
    config.listen = e.value();
  }
  for (auto [text, flag, slot] : {std::tuple{&f.tcp_listen, "--tcp-listen", &config.tcp_listen},
                                  std::tuple{&f.udp_listen, "--udp-listen", &config.udp_listen}}) {
    if (text->empty()) continue;
    auto e = parse_endpoint(*text, flag);
    if (!e) return e.failure();
    *slot = e.value();
  }
  for (const std::string& t : f.tcp_connect) {
    auto e = parse_endpoint(t, "--tcp-connect");
    if (!e) return e.failure();
    config.tcp_connect.push_back(e.value());
  }
  if (!f.settle.empty()) {
    const auto s = parse_seconds(f.settle, "--settle");
    if (!s) return s.failure();
    config.settle_s = s.value();
  }
  if (!f.drop_settle.empty()) {
    const auto s = parse_seconds(f.drop_settle, "--drop-settle");
    if (!s) return s.failure();
    config.drop_settle_s = s.value();
  }
  if (!f.workers.empty()) {
    const auto n = parse_count(f.workers, "--workers", 0, 64);
    if (!n) return n.failure();
    config.workers = n.value();
  }
  return config;
}

// Creates or migrates the store before anything runs, makes the daemon's mission in
// it (with its dictionary, for readers), and queues again the jobs a crash left
// running.
Result<void> prepare_store(const ServeConfig& config, const mission::MissionDictionary& mission) {
  auto s = store::Store::open(config.db, mission);
  if (!s) return s.failure();
  // A damaged store is found at the door, not by the first write that meets it.
  if (auto r = s.value().check(); !r)
    return r.failure().in(store::redacted_location(config.db) + ": ");
  if (auto r = s.value().jobs().requeue_interrupted(); !r) {
    log(Level::kError, "jobs: cannot queue the interrupted jobs again: " + r.error());
  } else if (r.value() > 0) {
    log(Level::kInfo,
        "jobs: " + std::to_string(r.value()) + " job(s) interrupted by a restart queued again");
  }
  return {};
}

// Until a stop is asked: READY for systemd now that the store is open and the links
// listen, a STATUS line every 10 s, the watchdog pinged at a third of its interval
// while every watched loop has beaten within half of it (systemd.hpp), and a reload
// after each SIGHUP.
void supervise(const Daemon& daemon, const Heartbeats& beats, const StoreWriter& writer,
               const std::function<void()>& reload) {
  using Clock = std::chrono::steady_clock;
  systemd::ready(daemon.status_line());
  const auto watchdog = systemd::watchdog_interval();
  if (watchdog) {
    const double seconds = std::chrono::duration<double>(*watchdog).count();
    log(Level::kInfo, "systemd watchdog: every " + std::to_string(static_cast<int>(seconds)) +
                          " s, while the job workers and the links keep turning");
  }
  auto next_status = Clock::now() + std::chrono::seconds(10);
  auto next_ping = Clock::now();
  std::vector<std::string> stalled;
  while (!g_stop) {
    if (g_reload.exchange(false)) reload();
    const auto now = Clock::now();
    if (watchdog && now >= next_ping) {
      next_ping = now + *watchdog / 3;
      std::vector<std::string> stale = beats.stale(*watchdog / 2);
      // A store writer waiting on a store that fails still turns (it retries); one
      // stuck inside a single call does not.
      if (writer.stuck(*watchdog / 2)) stale.emplace_back("the store writer");
      if (stale.empty()) systemd::watchdog();
      if (stale != stalled) {
        std::string names;
        for (const std::string& n : stale) {
          if (!names.empty()) names += ", ";
          names += n;
        }
        if (!stale.empty()) {
          log(Level::kError, "watchdog: not pinging systemd: " + names + " stopped turning");
        } else {
          log(Level::kInfo, "watchdog: every loop is turning again");
        }
        stalled = std::move(stale);
      }
    }
    if (now >= next_status) {
      next_status = now + std::chrono::seconds(10);
      systemd::status(daemon.status_line());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// What the running daemon uses of a reload: the API server and the webhook threads.
struct Reloadable {
  api::HttpServer& server;
  WebhookThreads& webhooks;
};

// SIGHUP: the config file is read again with the flags over it, as at the start, and
// its settings (settings.hpp) replace the running ones whole; with any problem none
// do, and the log says why. The links, the store and the jobs go on throughout; keys
// that only a restart changes are named.
void reload(const ServeFlags& flags, Daemon& daemon, Reloadable running) {
  systemd::reloading();
  log(Level::kInfo,
      "reload: reading " + (flags.config_path.empty() ? std::string("the flags (no config file)")
                                                      : flags.config_path));
  auto config = effective_config(flags);
  auto settings =
      config ? settings_of(config.value(), daemon.mission()) : Result<Settings>{config.failure()};
  if (!settings) {
    log(Level::kError, "reload: " + settings.error() + "; the running settings stay");
    systemd::ready(daemon.status_line());
    return;
  }
  for (const std::string& key : restart_only_changes(daemon.config(), config.value())) {
    log(Level::kWarning, "reload: " + key + " changed; it takes effect at a restart");
  }
  Settings& s = settings.value();
  log_threshold() = s.log_level;
  log_format() = s.log_format;
  const std::string summary = settings_summary(s);
  running.server.set_api_options(std::move(s.api));
  daemon.set_alerts(s.alerts);
  running.webhooks.run(s.alerts);
  log(Level::kInfo, "reload: done: " + summary);
  systemd::ready(daemon.status_line());
}

// The job threads: `workers` of them, the first also scheduling, or with none
// (--workers 0) one that only schedules and leaves the jobs to staracc worker
// processes; and the heartbeat of their leases, renewed while this lives.
struct JobThreads {
  std::unique_ptr<jobs::LeaseKeeper> leases;
  std::unique_ptr<jobs::WorkerPool> pool;
};

JobThreads start_jobs(Daemon& daemon, Heartbeats& beats) {
  const std::size_t workers = daemon.config().workers;
  JobThreads out;
  if (workers > 0) {
    auto keeper = jobs::LeaseKeeper::start(daemon.config().db, daemon.mission().mission,
                                           store::kDefaultLeaseS);
    if (!keeper) log(Level::kError, "jobs: cannot renew their leases: " + keeper.error());
    if (keeper) out.leases = std::move(keeper).value();
  }
  std::vector<std::size_t> beat_of;  // each thread's heartbeat
  for (std::size_t i = 0; i < std::max<std::size_t>(workers, 1); ++i)
    beat_of.push_back(beats.add(workers > 0 ? "job worker " + std::to_string(i) : "job scheduler"));
  jobs::PoolOptions options;
  options.db = daemon.config().db;
  options.job = {daemon.config().settle_s, 5.0};
  options.threads = workers;
  options.schedule = true;
  options.run = workers > 0;
  jobs::PoolHooks hooks;
  hooks.log = [](bool error, const std::string& line) {
    log(error ? Level::kError : Level::kInfo, "jobs: " + line);
  };
  hooks.outcome = [&daemon](const jobs::JobOutcome& o) { daemon.log_outcome(o); };
  hooks.queued = [](std::size_t n) {
    log(Level::kInfo, "jobs: " + std::to_string(n) + " orbit job(s) queued");
  };
  hooks.beat = [&beats, beat_of](std::size_t thread) { beats.beat(beat_of[thread]); };
  hooks.rules = [&daemon] { return daemon.alerts(); };
  out.pool = std::make_unique<jobs::WorkerPool>(options, daemon.mission(), hooks, g_stop);
  out.pool->start();
  return out;
}

// A stop takes at most this long, whatever the store does (a PostgreSQL server that
// does not answer, a disk that hangs): what was not stored by then is in the raw
// archives, and drop files stay in the drop directory, for the next start.
constexpr int kStopWithin_s = 10;

// Ends the process `within` from now if the orderly stop has not ended it by then.
void end_within(std::chrono::seconds within) {
  std::thread([within] {
    std::this_thread::sleep_for(within);
    log(Level::kError, "stopping took over " + std::to_string(within.count()) +
                           " s (the store does not answer): exiting now; what was not stored "
                           "is in the raw archives for the next start");
    std::_Exit(kExitFailure);
  }).detach();
}

// Runs the daemon until SIGTERM or SIGINT: the store writer, the recovery of the raw
// archives, the links, the API, the job workers, the link watch and the webhooks;
// then stops them in the order that stores what was received.
int run_daemon(Daemon& daemon, const api::ApiOptions& api_options, const ServeFlags& flags) {
  const ServeConfig& config = daemon.config();
  raise_descriptor_limit();
  StoreWriter writer(config.db, daemon.mission());
  if (auto r = writer.start(); !r) {
    std::fprintf(stderr, "staracc serve: %s\n", r.error().c_str());
    return kExitFailure;
  }
  // What a crash received but did not store is stored before anything new arrives.
  systemd::status("starting: storing what the raw archives hold from the last run");
  if (auto r = recover_raw_archives(config, daemon.mission(), writer, daemon.registry()); !r) {
    std::fprintf(stderr, "staracc serve: recovery from the raw archives failed: %s\n",
                 r.error().c_str());
    return kExitFailure;
  }
  daemon.set_writer(&writer);
  Heartbeats beats;
  const std::size_t links_beat = beats.add("the links' I/O thread");
  Links links(config, daemon.mission(), daemon.registry(), writer);
  LinkRegistry& registry = daemon.registry();
  const auto tick = [&beats, links_beat, &registry] {
    beats.beat(links_beat);
    registry.record_history(unix_now());
  };
  if (auto r = links.start(tick); !r) {
    std::fprintf(stderr, "staracc serve: %s\n", r.error().c_str());
    return kExitFailure;
  }
  api::ServerOptions server_options;
  server_options.host = config.listen.host;
  server_options.port = config.listen.port;
  server_options.threads = config.http_threads;
  server_options.tls_certificate = config.tls_certificate;
  server_options.tls_key = config.tls_key;
  auto server = api::HttpServer::start(server_options, daemon, api_options);
  if (!server) {
    std::fprintf(stderr, "staracc serve: %s\n", server.error().c_str());
    links.stop();
    return kExitFailure;
  }
  log(Level::kInfo, std::string("serving ") + (config.tls_certificate.empty() ? "http" : "https") +
                        "://" + config.listen.host + ":" + std::to_string(server.value()->port()) +
                        "/ (database " + store::redacted_location(config.db) + ")" +
                        (config.tcp_listen ? ", tcp " + std::to_string(links.tcp_port()) : "") +
                        (config.udp_listen ? ", udp " + std::to_string(links.udp_port()) : "") +
                        (config.drop_dir.empty() ? "" : ", drop " + config.drop_dir));
  daemon.evaluate_pending();
  JobThreads job_threads = start_jobs(daemon, beats);
  std::vector<std::thread> workers;
  workers.emplace_back([&daemon] {
    watch_links(
        daemon.config().db, daemon.mission().mission, [&daemon] { return daemon.alerts(); },
        daemon.registry(), g_stop);
  });
  WebhookThreads webhooks(config.db, daemon.mission().mission);
  webhooks.run(daemon.alerts()->config());
  supervise(daemon, beats, writer, [&] { reload(flags, daemon, {*server.value(), webhooks}); });

  systemd::stopping();
  log(Level::kInfo, "stopping: no new connections, committing open data");
  end_within(std::chrono::seconds(kStopWithin_s));
  server.value()->stop();
  links.stop();
  writer.stop(kStopWithin_s / 2.0);
  daemon.set_writer(nullptr);
  webhooks.stop();
  for (auto& w : workers) w.join();
  (void)job_threads.pool->join();  // not a batch: its errors were logged as they came
  log(Level::kInfo, "stopped");
  return kExitOk;
}

}  // namespace

int serve_command(std::span<char* const> args) {
  ServeFlags flags;
  if (const auto done = parse_serve_flags(args, flags)) return *done;
  auto config = effective_config(flags);
  if (!config) {
    std::fprintf(stderr, "staracc serve: %s\n", config.error().c_str());
    return kExitUsage;
  }
  log_threshold() = parse_level(config.value().log_level).value_or(Level::kInfo);
  log_format() = parse_log_format(config.value().log_format).value_or(LogFormat::kText);
  // Everything check-config checks, before anything is made: a failure is a bad config
  // (exit 2), and no empty database is left behind by a start that was never going to
  // run.
  auto plan = check_before_start(config.value(), PortCheck::kBind);
  if (!plan) {
    // Worded as check-config words it: the file, then the key.
    const std::string file = flags.config_path.empty() ? "" : flags.config_path + ": ";
    std::fprintf(stderr, "staracc serve: %s%s\n", file.c_str(), plan.error().c_str());
    return kExitUsage;
  }
  systemd::status("starting: opening and migrating the store");
  if (auto r = prepare_store(config.value(), plan.value().mission); !r) {
    std::fprintf(stderr, "staracc serve: %s\n", r.error().c_str());
    return kExitFailure;
  }
  const Settings settings = std::move(plan.value().settings);
  log(Level::kInfo, "settings: " + settings_summary(settings));
  Daemon daemon(config.value(), std::move(plan.value().mission), settings.alerts, kVersion);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A SIGHUP before the daemon runs is seen by its first turn of supervise().
  sa.sa_handler = on_hangup;
  sigaction(SIGHUP, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return run_daemon(daemon, settings.api, flags);
}

}  // namespace staracc::service
