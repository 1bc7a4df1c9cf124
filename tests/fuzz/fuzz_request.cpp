// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the whole of handle_request over a real store of a simulated
// orbit. The input is "METHOD\nTARGET\nAUTHORIZATION\nBODY". Every request is an
// answer with a status and a JSON (or CSV, text) body; a 500 is a finding too, since
// nothing a client sends should fail inside the service.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "staracc/api/handler.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"

namespace {

class Service : public staracc::api::ServiceView {
 public:
  Service() {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("staracc-fuzz-" + std::to_string(getpid()));
    fs::create_directories(dir);
    mission_ = staracc::mission::default_mission().value();
    store_.emplace(staracc::store::Store::open((dir / "f.db").string()).value());
    const auto d = staracc::sim::simulate(staracc::sim::pujiang1_scenario(1.1, 3));
    auto w = store_->samples().begin_ingest(mission_, "f.cadu", "file", std::nullopt);
    staracc::link::Decoder dec(mission_, *w.value());
    staracc::sim::write_archive(d, mission_, {},
                                [&](std::span<const std::uint8_t> b) { dec.push(b); });
    dec.finish();
    (void)w.value()->finish(dec.counters());
    const staracc::alerts::AlertEngine engine(staracc::alerts::default_alert_config(mission_),
                                              mission_);
    staracc::jobs::OrbitJobs jobs(*store_, mission_, {0, 5}, &engine);
    (void)jobs.schedule(2e9);
    while (jobs.run_next().value()) {
    }
  }
  staracc::Result<staracc::store::Store*> connection(bool) override { return &*store_; }
  const staracc::mission::MissionDictionary& mission() const override { return mission_; }
  std::vector<staracc::api::LinkStatus> links() const override {
    return {{"tcp-server 127.0.0.1:7000",
             staracc::api::LinkKind::kTcpServer,
             staracc::api::LinkState::kListening,
             {},
             "",
             0,
             ""}};
  }
  std::string metrics_text() const override { return ""; }
  void log_error(const std::string&) override { std::abort(); }  // a 500: a finding

 private:
  staracc::mission::MissionDictionary mission_;
  std::optional<staracc::store::Store> store_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Service service;
  const std::string text(reinterpret_cast<const char*>(data), size);
  staracc::api::Request r;
  std::size_t at = 0;
  auto line = [&] {
    const std::size_t nl = text.find('\n', at);
    std::string out = text.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    at = nl == std::string::npos ? text.size() : nl + 1;
    return out;
  };
  r.method = line();
  r.target = line();
  r.authorization = line();
  r.body = text.substr(at);
  staracc::api::ApiOptions options;
  options.access.tokens = {{"fuzz", staracc::api::Role::kAdmin, "fuzz-token-0123456789"}};
  const auto res = staracc::api::handle_request(r, service, options);
  if (res.status < 200 || res.status > 599 || res.status == 500) std::abort();
  return 0;
}
