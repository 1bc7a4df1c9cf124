// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/engine.hpp"

namespace staracc::alerts {

AlertEngine::AlertEngine(AlertConfig config, const mission::MissionDictionary& mission)
    : config_(std::move(config)),
      pair_(mission.unit_a() + "-" + mission.unit_b()),
      nominal_angle_deg_(mission.constants.nominal_inter_boresight_deg) {}

Result<void> AlertEngine::observe_in(store::AlertEvaluation& tx,
                                     const std::vector<Observation>& observations,
                                     std::optional<std::uint32_t> orbit, bool backfill,
                                     double now_unix, Transitions& out) const {
  const bool push = !backfill || config_.push_backfill;
  tx.set_orbit(orbit);
  for (const Observation& o : observations) {
    const Rule* rule = config_.rule(o.rule);
    if (!rule || !rule->enabled) continue;
    const Threshold* t = rule->threshold(o.axis);
    if (!t) continue;
    const store::AlertKey key{o.rule, o.subject, backfill};
    const auto before = tx.read(key);
    if (!before) return before.failure();
    const store::AlertRecord* open = before.value().open ? &*before.value().open : nullptr;
    const bool shelved = open && open->shelved_until && *open->shelved_until > now_unix;
    store::AlertWrite step =
        decide_step(*rule, *t, before.value().track, open, o.value, orbit, shelved, o.subject,
                    before.value().orbit_start, o.interval);
    step.notify = step.notify && push;
    if (!o.note.empty() && step.change != store::AlertWrite::Change::kNone)
      step.message += " (" + o.note + ")";
    auto written = tx.write(key, before.value(), step);
    if (!written) return written.failure();
    if (written.value()) out.push_back(std::move(*written.value()));
  }
  return {};
}

Result<Transitions> AlertEngine::observe(store::AlertRepository& alerts,
                                         const std::vector<Observation>& observations,
                                         std::optional<std::uint32_t> orbit, bool backfill,
                                         double now_unix,
                                         std::optional<std::uint32_t> evaluated_job) const {
  auto evaluation = alerts.begin_evaluation(orbit, config_.webhooks, now_unix);
  if (!evaluation) return evaluation.failure();
  store::AlertEvaluation& tx = *evaluation.value();
  Transitions out;
  if (auto r = observe_in(tx, observations, orbit, backfill, now_unix, out); !r) return r.failure();
  if (evaluated_job) {
    if (auto r = tx.mark_job_evaluated(*evaluated_job); !r) return r.failure();
  }
  // One transaction for the evaluation: an orbit's alerts are stored whole, at one
  // commit instead of one per rule and subject.
  if (auto r = tx.commit(); !r) return r.failure();
  return out;
}

Result<Transitions> AlertEngine::on_orbit(store::AlertRepository& alerts, std::uint32_t orbit,
                                          double orbit_end, const analysis::IntervalResult& result,
                                          double now_unix) const {
  return observe(alerts, orbit_observations(result, pair_, nominal_angle_deg_), orbit,
                 now_unix - orbit_end > config_.backfill_age_s, now_unix);
}

Observation AlertEngine::job_observation(std::uint32_t orbit, const std::string& failure) const {
  // Jobs run in any order of orbits (late data re-runs an old one), so this rule counts
  // outcomes as they come rather than orbits in order; the orbit goes in the message.
  return {"job_failed",
          "jobs",
          "",
          failure.empty() ? 0.0 : 1.0,
          "orbit id " + std::to_string(orbit) + (failure.empty() ? " done" : ": " + failure),
          std::nullopt};
}

Result<Transitions> AlertEngine::on_job(store::AlertRepository& alerts, std::uint32_t orbit,
                                        double orbit_end, const std::string& failure,
                                        double now_unix) const {
  return observe(alerts, {job_observation(orbit, failure)}, std::nullopt,
                 now_unix - orbit_end > config_.backfill_age_s, now_unix, orbit);
}

Result<Transitions> AlertEngine::on_outcome(
    store::AlertRepository& alerts, std::uint32_t orbit, double orbit_end,
    const analysis::IntervalResult* result, const std::string& failure, double now_unix,
    const std::function<Result<void>()>& store_outcome) const {
  auto evaluation = alerts.begin_evaluation(orbit, config_.webhooks, now_unix);
  if (!evaluation) return evaluation.failure();
  store::AlertEvaluation& tx = *evaluation.value();
  if (auto r = store_outcome(); !r) return r.failure();
  const bool backfill = now_unix - orbit_end > config_.backfill_age_s;
  Transitions out;
  if (result) {
    if (auto r = observe_in(tx, orbit_observations(*result, pair_, nominal_angle_deg_), orbit,
                            backfill, now_unix, out);
        !r)
      return r.failure();
  }
  if (auto r =
          observe_in(tx, {job_observation(orbit, failure)}, std::nullopt, backfill, now_unix, out);
      !r)
    return r.failure();
  if (auto r = tx.mark_job_evaluated(orbit); !r) return r.failure();
  if (auto r = tx.commit(); !r) return r.failure();
  return out;
}

Result<Transitions> AlertEngine::on_link_ingest(store::AlertRepository& alerts,
                                                const std::string& link,
                                                const telemetry::LinkCounters& c,
                                                double now_unix) const {
  std::vector<Observation> obs;
  if (c.cadus > 0)
    obs.push_back(
        {"link_crc_rate", link, "", double(c.crc_errors) / double(c.cadus), "", std::nullopt});
  std::uint64_t lost = 0;
  for (const telemetry::VcCounters& vc : c.vc) lost += vc.frames_lost;
  obs.push_back({"link_lost_frames", link, "", double(lost), "", std::nullopt});
  return observe(alerts, obs, std::nullopt, false, now_unix);
}

Result<Transitions> AlertEngine::on_link_silence(store::AlertRepository& alerts,
                                                 const std::string& link, double silent_s,
                                                 double now_unix) const {
  return observe(alerts, {{"link_silent", link, "", silent_s, "", std::nullopt}}, std::nullopt,
                 false, now_unix);
}

Result<Transitions> AlertEngine::on_link_archive(store::AlertRepository& alerts,
                                                 const std::string& link, double failing_s,
                                                 double now_unix) const {
  return observe(alerts, {{"raw_archive_failing", link, "", failing_s, "", std::nullopt}},
                 std::nullopt, false, now_unix);
}

std::vector<std::pair<std::string, telemetry::LinkCounters>> LinkIngests::update(
    const std::vector<std::pair<std::string, telemetry::LinkCounters>>& totals) {
  std::vector<std::pair<std::string, telemetry::LinkCounters>> ended;
  for (const auto& [name, total] : totals) {
    Link& l = links_[name];
    if (total.cadus < l.seen.cadus) l.seen = {};  // the counters started again
    telemetry::LinkCounters delta = total;
    delta -= l.seen;
    l.seen = total;
    l.pending += delta;
    if (l.pending.cadus >= window_ || (delta.cadus == 0 && l.pending.cadus > 0)) {
      ended.emplace_back(name, l.pending);
      l.pending = {};
    }
  }
  return ended;
}

std::string transition_line(const store::AlertTransition& t) {
  std::string line = "alert " + std::to_string(t.alert.id) + " " +
                     std::string(store::event_kind_name(t.event.kind)) + " " +
                     std::string(store::severity_name(t.alert.severity)) +
                     (t.alert.backfill ? " (backfill)" : "") + ": " + t.alert.message;
  if (t.event.orbit) {
    line += " (orbit " +
            (t.event.orbit_number ? std::to_string(*t.event.orbit_number) + ", id " : "id ") +
            std::to_string(*t.event.orbit) + ")";
  }
  return line;
}

}  // namespace staracc::alerts
