// SPDX-License-Identifier: Apache-2.0
#include "staracc/jobs/orbit_jobs.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "staracc/analysis/coverage.hpp"
#include "staracc/core/time.hpp"
#include "staracc/mission/method_options.hpp"
#include "staracc/report/json.hpp"

namespace staracc::jobs {
namespace {

// Why a closed orbit's figures were not judged by the alert rules (its coverage's "alerts").
constexpr const char* kAwaitingRest =
    "held: the orbit is partial and nothing after it has arrived yet, so the rest of it may "
    "still come down; its figures are judged when more data reopens it";

}  // namespace

OrbitJobs::OrbitJobs(store::Store& store, const mission::MissionDictionary& mission,
                     JobOptions options, const alerts::AlertEngine* alerts)
    : store_(store),
      mission_(mission),
      options_(options),
      methods_(mission::method_options(mission)),
      orbit_rules_(orbit_rules(mission, options.partial_above_deg)),
      alerts_(alerts) {}

std::size_t unit_threads_per_worker(std::size_t workers) {
  const std::size_t cores = std::max(1U, std::thread::hardware_concurrency());
  return std::max<std::size_t>(1, cores / std::max<std::size_t>(1, workers));
}

Result<void> load_stored_interval(store::Store& store, const mission::MissionDictionary& mission,
                                  std::optional<double> from, std::optional<double> to,
                                  analysis::IntervalInput& into) {
  STARACC_TRY(store.samples().load_interval(from, to, into));
  into.unit_a = mission.unit_a();
  into.unit_b = mission.unit_b();
  return {};
}

Result<analysis::IntervalResult> analyse_stored(store::Store& store,
                                                const mission::MissionDictionary& mission,
                                                double from, double to, std::size_t unit_threads) {
  analysis::IntervalInput input;
  STARACC_TRY(load_stored_interval(store, mission, from, to, input));
  return analysis::analyze_interval(input, mission::method_options(mission), unit_threads);
}

Result<std::size_t> OrbitJobs::recover() { return store_.jobs().requeue_interrupted(); }

store::OrbitRules orbit_rules(const mission::MissionDictionary& m, double partial_above_deg) {
  store::OrbitRules rules;
  rules.partial_above_deg = partial_above_deg;
  rules.longest_orbit_s = 1.25 * m.constants.orbit_period_s;  // METHODS §5
  rules.nominal_period_s = m.constants.orbit_period_s;
  // METHODS §5: without dual-unit samples, the configured period and node time.
  if (m.packet_of(mission::PacketKind::kDual) == nullptr && m.constants.node_unix)
    rules.clock = store::OrbitClock{m.constants.orbit_period_s, *m.constants.node_unix};
  return rules;
}

Result<std::size_t> OrbitJobs::schedule(double now_unix) {
  if (auto r = store_.orbits().refresh(orbit_rules_, now_unix); !r) return r.failure();
  return store_.jobs().queue_settled(options_.settle_s, now_unix);
}

Result<analysis::IntervalResult> OrbitJobs::analyse(const store::OrbitRecord& orbit) const {
  const double end = orbit.end.value_or(std::numeric_limits<double>::infinity());
  if (auto r = load_stored_interval(store_, mission_, orbit.start, end, samples_); !r)
    return r.failure().in("cannot read the orbit's samples: ");
  return analysis::analyze_interval(samples_, methods_, unit_threads_);
}

nlohmann::json OrbitJobs::coverage_of(const store::OrbitRecord& orbit) const {
  std::vector<analysis::ExpectedUnit> units;
  for (const mission::UnitInfo& u : mission_.units)
    units.push_back({u.name, u.period_s, methods_.for_unit(u.name).series});
  const auto& k = mission_.constants;
  const std::optional<double> dual_period =
      mission_.packet_of(mission::PacketKind::kDual) != nullptr
          ? std::optional<double>(k.dual_sample_period_s)
          : std::nullopt;
  const double end = orbit.end.value_or(orbit.start + k.orbit_period_s);
  analysis::IntervalCoverage c = analysis::interval_coverage(
      samples_, orbit.start, end, units, dual_period, {k.coverage_min_share, k.coverage_max_gap_s});
  if (orbit.partial) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "its start was not received: its first sample is at %.1f deg of argument of "
                  "latitude",
                  orbit.first_arg_lat_deg);
    c.shortfalls.insert(c.shortfalls.begin(), b);
  }
  nlohmann::json j = report::coverage_json(c);
  // The first orbit at or after this one's end, read once: it says where the end came
  // from, and whether the rest of a partial orbit may still come down. A store that
  // cannot say is taken as holding none, and the orbit as judged.
  std::optional<store::OrbitRecord> next;
  bool nothing_after = false;  // known: no orbit starts at or after its end
  if (orbit.end) {
    const auto after = store_.orbits().page(*orbit.end, std::nullopt, std::nullopt, 1, false);
    if (after && after.value().empty()) nothing_after = true;
    if (after && !after.value().empty()) next = after.value().front();
  }
  j["end"] = end_source(orbit, next);
  // A partial orbit closed by the clock at the end of a pass: its figures wait for the
  // rest of it before the alert rules judge them (only the job's outcome is judged).
  if (!c.complete() && nothing_after) j["alerts"] = kAwaitingRest;
  return j;
}

std::string OrbitJobs::end_source(const store::OrbitRecord& orbit,
                                  const std::optional<store::OrbitRecord>& next) const {
  // METHODS §5: an orbit ends where the next one starts, or 1.25 periods after its own
  // start, whichever is sooner; without dual-unit samples, one period of the clock.
  // Before the next orbit has arrived, one nominal period (store/orbits.hpp).
  if (orbit_rules_.clock) return "one orbit period of the dictionary's clock";
  if (!orbit.end) return "none yet: the orbit is open";
  if (*orbit.end >= orbit.start + orbit_rules_.longest_orbit_s)
    return "1.25 nominal periods after its start";
  if (next && next->start == *orbit.end) return "the next orbit's start";
  return "one nominal period after its start: the next orbit has not arrived";
}

Result<std::optional<JobOutcome>> OrbitJobs::run_next() {
  const auto claimed = store_.jobs().claim(lease_s_);
  if (!claimed) return claimed.failure();
  if (!claimed.value()) return std::optional<JobOutcome>{};
  const store::JobRecord& job = *claimed.value();
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  JobOutcome out;
  out.orbit_id = job.orbit_id;
  out.orbit_label = "orbit id " + std::to_string(job.orbit_id);
  const auto found = store_.orbits().find(job.orbit_id);
  const std::optional<store::OrbitRecord> orbit = found ? found.value() : std::nullopt;
  if (orbit) out.orbit_label = store::orbit_label(*orbit);
  const double orbit_end = orbit ? orbit->end.value_or(orbit->start) : 0;
  // The job's outcome (`write`) and its alert steps in one transaction
  // (AlertEngine::on_outcome). Should the steps fail, or their transaction not begin
  // (the store busy), the outcome is stored alone, not evaluated, and
  // evaluate_pending() takes the steps at the next start: no result is lost to an
  // alert. A claim that lost its lease stores nothing, alerts neither.
  auto store_outcome = [&](const analysis::IntervalResult* result, const std::string& failure,
                           const std::function<Result<void>()>& write) -> Result<void> {
    if (!alerts_) return write();
    std::optional<bool> wrote;  // none: the transaction failed before the outcome
    auto steps = alerts_->on_outcome(store_.alerts(), job.orbit_id, orbit_end, result, failure,
                                     unix_now(), [&] {
                                       auto r = write();
                                       wrote = r.ok();
                                       return r;
                                     });
    if (steps) {
      out.alerts = std::move(steps).value();
      return {};
    }
    if (wrote == false) return steps.failure();  // the outcome itself was refused
    out.alerts_result = steps.failure();
    return write();
  };
  auto fail = [&](const std::string& why) {
    out.result = make_error(why);
    out.duration_s = elapsed();
    // A failure that cannot be recorded leaves the job running: the next start queues it again.
    (void)store_outcome(nullptr, why, [&] { return store_.jobs().fail(job, why, out.duration_s); });
    return std::optional<JobOutcome>{out};
  };
  if (!found) return fail("cannot read the orbit: " + found.error());
  if (!orbit) return fail("the orbit is no longer in the store");
  // The mark is read before the data, so that samples arriving during the run make
  // the job due again rather than being lost.
  const std::int64_t mark = orbit->data_mark;
  const auto analysed = analyse(*orbit);
  if (!analysed) return fail(analysed.error());
  const analysis::IntervalResult& result = analysed.value();
  nlohmann::json j = report::interval_json(result);
  j["orbit"] = {
      {"id", orbit->id},
      {"number", orbit->number},
      {"start", format_iso8601(orbit->start)},
      {"end", orbit->end ? nlohmann::json(format_iso8601(*orbit->end)) : nlohmann::json(nullptr)},
      {"partial", orbit->partial},
      {"closed", orbit->complete},
      {"first_arg_lat_deg", orbit->first_arg_lat_deg}};
  j["coverage"] = coverage_of(*orbit);
  const bool judged = !j["coverage"].contains("alerts");
  out.duration_s = elapsed();
  const std::string result_text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto r = store_outcome(
          judged ? &result : nullptr, "",
          [&] { return store_.jobs().finish(job, mark, result_text, out.duration_s); });
      !r) {
    return fail("cannot store the result: " + r.error());
  }
  return std::optional<JobOutcome>{std::move(out)};
}

Result<std::vector<JobOutcome>> OrbitJobs::evaluate_pending() {
  std::vector<JobOutcome> out;
  if (!alerts_) return out;
  const auto pending = store_.jobs().unevaluated();
  if (!pending) return pending.failure().in("cannot list the jobs to evaluate: ");
  for (const store::JobRecord& job : pending.value()) {
    JobOutcome o;
    o.orbit_id = job.orbit_id;
    o.orbit_label = "orbit id " + std::to_string(job.orbit_id);
    const bool done = job.state == store::JobState::kDone;
    if (!done) o.result = make_error(job.reason);
    const auto orbit = store_.orbits().find(job.orbit_id);
    if (!orbit) return orbit.failure().in("cannot read " + o.orbit_label + ": ");
    if (orbit.value()) o.orbit_label = store::orbit_label(*orbit.value());
    const double orbit_end = orbit.value() ? orbit.value()->end.value_or(orbit.value()->start) : 0;
    auto add = [&](const Result<alerts::Transitions>& r) {
      if (!r) {
        o.alerts_result = r.failure();
        return false;
      }
      o.alerts.insert(o.alerts.end(), r.value().begin(), r.value().end());
      return true;
    };
    // The rules read the typed result: the orbit is analysed again from the store, which
    // gives the stored figures (a change of data since would have queued the job again).
    if (done && orbit.value()) {
      const auto result = analyse(*orbit.value());
      if (!result) {
        o.alerts_result = result.failure().in("cannot analyse " + o.orbit_label + " again: ");
        out.push_back(std::move(o));
        continue;
      }
      if (!coverage_of(*orbit.value()).contains("alerts") &&
          !add(alerts_->on_orbit(store_.alerts(), job.orbit_id, orbit_end, result.value(),
                                 unix_now()))) {
        out.push_back(std::move(o));
        continue;
      }
    }
    add(alerts_->on_job(store_.alerts(), job.orbit_id, orbit_end, done ? "" : job.reason,
                        unix_now()));
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace staracc::jobs
