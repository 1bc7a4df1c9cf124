#include "staracc/alerts/engine.hpp"

namespace staracc::alerts {

AlertEngine::AlertEngine(AlertConfig config, const mission::MissionDictionary& mission)
    : config_(std::move(config)),
      pair_(mission.unit_a() + "-" + mission.unit_b()),
      nominal_angle_deg_(mission.constants.nominal_inter_boresight_deg) {}

Result<Transitions> AlertEngine::observe(store::AlertRepository& alerts,
                                         const std::vector<Observation>& observations,
                                         std::optional<std::uint32_t> orbit, bool backfill,
                                         double now_unix,
                                         std::optional<std::uint32_t> evaluated_job) const {
  const bool push = !backfill || config_.push_backfill;
  std::vector<store::AlertRequest> requests;
  for (const Observation& o : observations) {
    const Rule* rule = config_.rule(o.rule);
    if (!rule || !rule->enabled) continue;
    const Threshold* t = rule->threshold(o.axis);
    if (!t) continue;
    auto decide = [rule, t, o, orbit, push, now_unix](const store::AlertTrack& track,
                                                      const store::AlertRecord* open) {
      const bool shelved = open && open->shelved_until && *open->shelved_until > now_unix;
      store::AlertStep step =
          decide_step(*rule, *t, track, open, o.value, orbit, shelved, o.subject);
      step.notify = step.notify && push;
      if (!o.note.empty() && step.change != store::AlertStep::Change::kNone)
        step.message += " (" + o.note + ")";
      return step;
    };
    requests.push_back({{o.rule, o.subject, backfill}, decide});
  }
  // One transaction for the evaluation: an orbit's alerts are stored whole, at one
  // commit instead of one per rule and subject.
  return alerts.step(requests, orbit, config_.webhooks, now_unix, evaluated_job);
}

Result<Transitions> AlertEngine::on_orbit(store::AlertRepository& alerts, std::uint32_t orbit,
                                          double orbit_end, const analysis::IntervalResult& result,
                                          double now_unix) const {
  return observe(alerts, orbit_observations(result, pair_, nominal_angle_deg_), orbit,
                 now_unix - orbit_end > config_.backfill_age_s, now_unix);
}

Result<Transitions> AlertEngine::on_job(store::AlertRepository& alerts, std::uint32_t orbit,
                                        double orbit_end, const std::string& failure,
                                        double now_unix) const {
  // Jobs run in any order of orbits (late data re-runs an old one), so this rule counts
  // outcomes as they come rather than orbits in order; the orbit goes in the message.
  const Observation o{
      "job_failed", "jobs", "", failure.empty() ? 0.0 : 1.0,
      "orbit " + std::to_string(orbit) + (failure.empty() ? " done" : ": " + failure)};
  return observe(alerts, {o}, std::nullopt, now_unix - orbit_end > config_.backfill_age_s, now_unix,
                 orbit);
}

Result<Transitions> AlertEngine::on_link_ingest(store::AlertRepository& alerts,
                                                const std::string& link,
                                                const link::LinkCounters& c,
                                                double now_unix) const {
  std::vector<Observation> obs;
  if (c.cadus > 0)
    obs.push_back({"link_crc_rate", link, "", double(c.crc_errors) / double(c.cadus), ""});
  std::uint64_t lost = 0;
  for (const link::VcCounters& vc : c.vc) lost += vc.frames_lost;
  obs.push_back({"link_lost_frames", link, "", double(lost), ""});
  return observe(alerts, obs, std::nullopt, false, now_unix);
}

Result<Transitions> AlertEngine::on_link_silence(store::AlertRepository& alerts,
                                                 const std::string& link, double silent_s,
                                                 double now_unix) const {
  return observe(alerts, {{"link_silent", link, "", silent_s, ""}}, std::nullopt, false, now_unix);
}

std::vector<std::pair<std::string, link::LinkCounters>> LinkIngests::update(
    const std::vector<std::pair<std::string, link::LinkCounters>>& totals) {
  std::vector<std::pair<std::string, link::LinkCounters>> ended;
  for (const auto& [name, total] : totals) {
    Link& l = links_[name];
    if (total.cadus < l.seen.cadus) l.seen = {};  // the counters started again
    link::LinkCounters delta = total;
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
  std::string line = "alert " + std::to_string(t.alert.id) + " " + t.event.kind + " " +
                     t.alert.severity + (t.alert.backfill ? " (backfill)" : "") + ": " +
                     t.alert.message;
  if (t.event.orbit) line += " (orbit " + std::to_string(*t.event.orbit) + ")";
  return line;
}

}  // namespace staracc::alerts
