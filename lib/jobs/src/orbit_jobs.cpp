#include "staracc/jobs/orbit_jobs.hpp"

#include <chrono>
#include <limits>
#include <nlohmann/json.hpp>

#include "staracc/core/time.hpp"
#include "staracc/mission/method_options.hpp"
#include "staracc/report/json.hpp"

namespace staracc::jobs {

OrbitJobs::OrbitJobs(store::Store& store, const mission::MissionDictionary& mission, JobOptions options,
                     const alerts::AlertEngine* alerts)
    : store_(store), mission_(mission), options_(options), methods_(mission::method_options(mission)), alerts_(alerts) {}

Result<std::size_t> OrbitJobs::recover() { return store_.requeue_interrupted(); }

Result<std::size_t> OrbitJobs::schedule(double now_unix) {
  if (auto r = store_.refresh_orbits(options_.partial_above_deg, now_unix); !r) return Error{r.error()};
  return store_.queue_settled_jobs(options_.settle_s, now_unix);
}

std::optional<JobOutcome> OrbitJobs::run_next() {
  const auto job = store_.claim_job();
  if (!job) return std::nullopt;
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  JobOutcome out;
  out.orbit = job->orbit;
  const auto orbit = store_.orbit(job->orbit);
  // The result and the job's outcome against the alert rules, after the job is stored.
  auto evaluate = [&](const Result<alerts::Transitions>& r) {
    if (!r) {
      out.alert_error = r.error();
      return;
    }
    out.alerts.insert(out.alerts.end(), r.value().begin(), r.value().end());
  };
  const double orbit_end = orbit ? orbit->end.value_or(orbit->start) : 0;
  auto fail = [&](const std::string& why) {
    out.reason = why;
    out.duration_s = elapsed();
    (void)store_.fail_job(job->orbit, why, out.duration_s);
    if (alerts_) evaluate(alerts_->on_job(store_, job->orbit, orbit_end, why, unix_now()));
    return out;
  };
  if (!orbit) return fail("the orbit is no longer in the store");
  // The mark is read before the data, so that samples arriving during the run make
  // the job due again rather than being lost.
  const std::int64_t mark = orbit->data_mark;
  const double end = orbit->end.value_or(std::numeric_limits<double>::infinity());
  auto input = store_.load_interval(orbit->start, end);
  if (!input) return fail("cannot read the orbit's samples: " + input.error());
  input.value().unit_a = mission_.unit_a();
  input.value().unit_b = mission_.unit_b();
  const analysis::IntervalResult result = analysis::analyze_interval(input.value(), methods_);
  nlohmann::json j = report::interval_json(result);
  j["orbit"] = {{"number", orbit->number},
                {"start", format_iso8601(orbit->start)},
                {"end", orbit->end ? nlohmann::json(format_iso8601(*orbit->end)) : nlohmann::json(nullptr)},
                {"partial", orbit->partial},
                {"complete", orbit->complete},
                {"first_arg_lat_deg", orbit->first_arg_lat_deg}};
  out.duration_s = elapsed();
  const std::string result_text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto r = store_.finish_job(job->orbit, mark, result_text, out.duration_s); !r) {
    return fail("cannot store the result: " + r.error());
  }
  out.ok = true;
  if (alerts_) {
    evaluate(alerts_->on_orbit(store_, job->orbit, orbit_end, result_text, unix_now()));
    evaluate(alerts_->on_job(store_, job->orbit, orbit_end, "", unix_now()));
  }
  return out;
}

std::vector<JobOutcome> OrbitJobs::evaluate_pending() {
  std::vector<JobOutcome> out;
  if (!alerts_) return out;
  const auto pending = store_.unevaluated_jobs();
  if (!pending) {
    out.push_back({0, false, "", 0, {}, "cannot list the jobs to evaluate: " + pending.error()});
    return out;
  }
  for (const store::JobRecord& job : pending.value()) {
    JobOutcome o;
    o.orbit = job.orbit;
    o.ok = job.state == "done";
    o.reason = job.reason;
    const auto orbit = store_.orbit(job.orbit);
    const double orbit_end = orbit ? orbit->end.value_or(orbit->start) : 0;
    auto add = [&](const Result<alerts::Transitions>& r) {
      if (!r) {
        o.alert_error = r.error();
        return false;
      }
      o.alerts.insert(o.alerts.end(), r.value().begin(), r.value().end());
      return true;
    };
    if (o.ok && !add(alerts_->on_orbit(store_, job.orbit, orbit_end, job.result_json, unix_now()))) {
      out.push_back(std::move(o));
      continue;
    }
    add(alerts_->on_job(store_, job.orbit, orbit_end, o.ok ? "" : job.reason, unix_now()));
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace staracc::jobs
