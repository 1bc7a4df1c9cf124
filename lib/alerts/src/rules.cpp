// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/rules.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "staracc/analysis/catalogue.hpp"

namespace staracc::alerts {
namespace {

constexpr const char* kAxes[] = {"x", "y", "z"};

// A limit with the clear value a tenth inside it and critical at twice it: a value
// must fall clearly back before the alert ends, so one hovering at the limit does not
// flap, and a unit at twice its specification is more than a warning.
Threshold above(double limit, double clear_ratio = 0.9,
                std::optional<double> critical_ratio = 2.0) {
  Threshold t{limit, limit * clear_ratio, std::nullopt};
  if (critical_ratio) t.critical = limit * *critical_ratio;
  return t;
}

Rule per_axis(std::string name, std::string description, const std::array<double, 3>& limits) {
  Rule r;
  r.name = std::move(name);
  r.description = std::move(description);
  r.value_unit = "arcsec";
  r.persistence = 2;
  r.clear_after = 2;
  for (std::size_t i = 0; i < 3; ++i) r.thresholds[kAxes[i]] = above(limits[i]);
  return r;
}

Rule single(std::string name, std::string description, std::string unit, Direction d, Threshold t,
            int persistence = 1, int clear_after = 1) {
  Rule r;
  r.name = std::move(name);
  r.description = std::move(description);
  r.value_unit = std::move(unit);
  r.direction = d;
  r.persistence = persistence;
  r.clear_after = clear_after;
  r.thresholds[""] = t;
  return r;
}

// The default limit of a figure's rule on each axis, from the dictionary. The ICD
// specifies NEA and LSFE; the total of two independent errors is their root sum of
// squares. The ICD has no figure for the inter-boresight angle; the dictionary's is
// derived in docs/alerts.md (both units' cross-boresight total error at specification
// and the orbit-period thermal term neither unit's own methods can see).
std::array<double, 3> figure_limits(analysis::FigureLimit limit,
                                    const mission::MissionConstants& c) {
  using analysis::FigureLimit;
  switch (limit) {
    case FigureLimit::kNea:
      return c.nea_spec_arcsec;
    case FigureLimit::kLsfe:
      return c.lsfe_spec_arcsec;
    case FigureLimit::kTotal: {
      std::array<double, 3> total{};
      for (std::size_t i = 0; i < 3; ++i)
        total[i] = std::hypot(c.nea_spec_arcsec[i], c.lsfe_spec_arcsec[i]);
      return total;
    }
    case FigureLimit::kAngle:
      return {c.angle_3sigma_limit_arcsec, c.angle_3sigma_limit_arcsec,
              c.angle_3sigma_limit_arcsec};
    case FigureLimit::kNone:
      break;
  }
  return {};
}

// The rules of the catalogue's figures (analysis/catalogue.hpp): those of each unit's
// figures that are on by default, then those off until an operator turns them on
// (docs/alerts.md: beyond the paper), then the pair's.
void add_figure_rules(const mission::MissionConstants& c, std::vector<Rule>& rules) {
  using analysis::FigureScope;
  const auto of_pass = [](const analysis::Figure& f, int pass) {
    if (f.scope == FigureScope::kPair) return pass == 2;
    return pass == (f.rule_enabled ? 0 : 1);
  };
  for (int pass = 0; pass < 3; ++pass) {
    for (const analysis::Figure& f : analysis::figures()) {
      if (f.rule.empty() || !of_pass(f, pass)) continue;
      const std::array<double, 3> limits = figure_limits(f.limit, c);
      Rule r = f.per_axis ? per_axis(std::string(f.rule), std::string(f.description), limits)
                          : single(std::string(f.rule), std::string(f.description),
                                   std::string(f.unit), Direction::kAbove, above(limits[0]), 2, 2);
      r.enabled = f.rule_enabled;
      if (!f.interval_pointer.empty()) r.decide = Decision::kInterval;
      rules.push_back(std::move(r));
    }
  }
}

}  // namespace

const Threshold* Rule::threshold(const std::string& axis) const {
  const auto it = thresholds.find(axis);
  return it == thresholds.end() ? nullptr : &it->second;
}

const Rule* AlertConfig::rule(const std::string& name) const {
  for (const Rule& r : rules) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

AlertConfig default_alert_config(const mission::MissionDictionary& mission) {
  const auto& c = mission.constants;
  AlertConfig config;
  auto& rules = config.rules;
  add_figure_rules(c, rules);
  char nominal[32];
  std::snprintf(nominal, sizeof nominal, "%g", c.nominal_inter_boresight_deg);
  rules.push_back(single("angle_drift",
                         std::string("mean inter-boresight angle away from the nominal ") +
                             nominal + "° (a mounting shift)",
                         "arcsec", Direction::kAbove, {60, 45, 180}, 2, 2));
  rules.push_back(single("low_detection",
                         "share of the orbit with a detection ratio below 0.70 (METHODS §6)",
                         "share", Direction::kAbove, {0.10, 0.05, std::nullopt}, 1, 2));
  rules.push_back(single("valid_share", "share of the orbit's attitude samples valid and tracking",
                         "share", Direction::kBelow, {0.90, 0.95, std::nullopt}, 1, 2));
  rules.push_back(single(
      "mount_temp_high", "mounting temperature above its operating range (ICD §5)", "degC",
      Direction::kAbove, {c.mount_temp_range_c[1], c.mount_temp_range_c[1] - 0.5, std::nullopt}));
  rules.push_back(single(
      "mount_temp_low", "mounting temperature below its operating range (ICD §5)", "degC",
      Direction::kBelow, {c.mount_temp_range_c[0], c.mount_temp_range_c[0] + 0.5, std::nullopt}));
  rules.push_back(single("data_gap", "longest gap in a unit's attitude samples in the orbit", "s",
                         Direction::kAbove, {60, 60, std::nullopt}));
  rules.push_back(single("link_crc_rate",
                         "share of a link's CADUs failing the frame CRC, per ingest", "share",
                         Direction::kAbove, {0.01, 0.005, 0.10}));
  rules.push_back(single("link_lost_frames", "frames lost (counter gaps) on a link, per ingest",
                         "frames", Direction::kAbove, {100, 10, 1000}));
  rules.push_back(single("link_silent", "a connected live link receiving nothing", "s",
                         Direction::kAbove, {300, 60, std::nullopt}));
  // Critical after a second: the link has stopped reading its station (docs/store.md).
  rules.push_back(single("raw_archive_failing",
                         "seconds a live link's raw archive has not been writable (the link "
                         "has stopped reading)",
                         "s", Direction::kAbove, {0, 0, 1}));
  rules.push_back(single("job_failed", "an orbit's accuracy job failed", "failures",
                         Direction::kAbove, {0.5, 0, std::nullopt}));
  return config;
}

namespace {

using nlohmann::json;

Error config_error(const std::string& key, const std::string& why) {
  return Error{"alerts." + key + ": " + why};
}

Result<void> read_seconds(const json& v, const std::string& key, double& out, bool positive) {
  if (!v.is_number() || v.get<double>() < 0 || (positive && v.get<double>() == 0)) {
    return config_error(key, positive ? "must be a number of seconds above 0"
                                      : "must be a number of seconds, 0 or more");
  }
  out = v.get<double>();
  return {};
}

Result<void> apply_webhooks(const json& v, std::vector<std::string>& webhooks) {
  if (!v.is_array()) return config_error("webhooks", "must be a list of http:// URLs");
  webhooks.clear();
  for (const json& u : v) {
    if (!u.is_string() || u.get<std::string>().rfind("http://", 0) != 0) {
      return config_error("webhooks",
                          "each must be an http://host:port/path URL string (put TLS in a relay)");
    }
    webhooks.push_back(u.get<std::string>());
  }
  return {};
}

Result<void> apply_delivery(const json& v, DeliveryOptions& d) {
  if (!v.is_object()) return config_error("delivery", "must be an object");
  for (const auto& [k, x] : v.items()) {
    if (k == "console_url") {
      const bool url = x.is_string() && (x.get<std::string>().rfind("http://", 0) == 0 ||
                                         x.get<std::string>().rfind("https://", 0) == 0);
      if (!url) return config_error("delivery.console_url", "must be an http:// or https:// URL");
      d.console_url = x.get<std::string>();
      while (d.console_url.ends_with("/")) d.console_url.pop_back();
      continue;
    }
    double* slot = k == "timeout_s"         ? &d.timeout_s
                   : k == "retry_base_s"    ? &d.retry_base_s
                   : k == "retry_max_s"     ? &d.retry_max_s
                   : k == "give_up_after_s" ? &d.give_up_after_s
                                            : nullptr;
    if (!slot) return config_error("delivery." + k, "unknown setting");
    if (auto r = read_seconds(x, "delivery." + k, *slot, true); !r) return r;
  }
  return {};
}

// A number for every threshold of the rule, or {"x", "y", "z"} for the accuracy rules;
// `apply` sets it. `at` is "rules.NAME".
template <class Apply>
Result<void> apply_thresholds(const json& x, const std::string& field, const std::string& at,
                              Rule& rule, Apply apply) {
  for (auto& [axis, t] : rule.thresholds) {
    const json* value = &x;
    if (x.is_object()) {
      if (!x.contains(axis.empty() ? "value" : axis)) {
        return config_error(at + "." + field,
                            axis.empty() ? "must be a number" : "must give x, y and z");
      }
      value = &x.at(axis);
    }
    if (!(value->is_number() || (field == "critical" && value->is_null()))) {
      return config_error(at + "." + field + (x.is_object() ? "." + axis : ""), "must be a number");
    }
    apply(t, *value);
  }
  return {};
}

// Which of a rule's derived values its settings gave.
struct GivenSettings {
  bool clear = false, critical = false;
};

Result<void> apply_rule_setting(const std::string& field, const json& x, const std::string& at,
                                Rule& rule, GivenSettings& given) {
  if (field == "limit") {
    return apply_thresholds(x, field, at, rule,
                            [](Threshold& t, const json& n) { t.limit = n.get<double>(); });
  }
  if (field == "clear") {
    given.clear = true;
    return apply_thresholds(x, field, at, rule,
                            [](Threshold& t, const json& n) { t.clear = n.get<double>(); });
  }
  if (field == "critical") {
    given.critical = true;
    return apply_thresholds(x, field, at, rule, [](Threshold& t, const json& n) {
      t.critical = n.is_null() ? std::nullopt : std::optional<double>(n.get<double>());
    });
  }
  if (field == "severity") {
    const auto severity =
        x.is_string() ? store::parse_severity(x.get<std::string>()) : std::nullopt;
    if (!severity) return config_error(at + ".severity", "must be warning or critical");
    rule.severity = *severity;
    return {};
  }
  if (field == "persistence" || field == "clear_after") {
    if (!x.is_number_unsigned() || x.get<std::uint64_t>() < 1 || x.get<std::uint64_t>() > 1000) {
      return config_error(at + "." + field, "must be a whole number of evaluations from 1 to 1000");
    }
    (field == "persistence" ? rule.persistence : rule.clear_after) =
        static_cast<int>(x.get<std::uint64_t>());
    return {};
  }
  if (field == "decide") {
    const std::string how = x.is_string() ? x.get<std::string>() : "";
    if (how != "interval" && how != "value")
      return config_error(at + ".decide", "must be \"interval\" or \"value\"");
    rule.decide = how == "interval" ? Decision::kInterval : Decision::kValue;
    return {};
  }
  if (field == "enabled") {
    if (!x.is_boolean()) return config_error(at + ".enabled", "must be true or false");
    rule.enabled = x.get<bool>();
    return {};
  }
  return config_error(at + "." + field, "unknown setting");
}

// A new limit keeps the default's proportions for what was not given; then the clear
// value must lie inside the limit and the critical limit beyond it.
Result<void> derive_thresholds(const Rule& defaults, const GivenSettings& given,
                               const std::string& at, Rule& rule) {
  for (auto& [axis, t] : rule.thresholds) {
    const Threshold& d = defaults.thresholds.at(axis);
    const double scale = d.limit != 0 ? t.limit / d.limit : 1.0;
    if (!given.clear) t.clear = d.limit != 0 ? d.clear * scale : t.limit - (d.limit - d.clear);
    if (!given.critical && d.critical) t.critical = *d.critical * scale;
    const bool is_above = rule.direction == Direction::kAbove;
    const std::string where = at + (axis.empty() ? "" : " " + axis);
    if (is_above ? t.clear > t.limit : t.clear < t.limit) {
      return config_error(where, std::string("clear must be ") +
                                     (is_above ? "at or below" : "at or above") + " the limit");
    }
    if (t.critical && (is_above ? *t.critical <= t.limit : *t.critical >= t.limit)) {
      return config_error(
          where, std::string("critical must be ") + (is_above ? "above" : "below") + " the limit");
    }
  }
  return {};
}

Result<void> apply_rules(const json& v, std::vector<Rule>& rules) {
  if (!v.is_object()) return config_error("rules", "must be an object of rule name to settings");
  for (const auto& [name, settings] : v.items()) {
    Rule* rule = nullptr;
    for (Rule& r : rules) {
      if (r.name == name) rule = &r;
    }
    const std::string at = "rules." + name;
    if (!rule) return config_error(at, "no such rule (see docs/alerts.md)");
    if (!settings.is_object()) return config_error(at, "must be an object");
    const Rule defaults = *rule;
    GivenSettings given;
    for (const auto& [field, x] : settings.items()) {
      if (auto r = apply_rule_setting(field, x, at, *rule, given); !r) return r;
    }
    if (auto r = derive_thresholds(defaults, given, at, *rule); !r) return r;
  }
  return {};
}

}  // namespace

Result<void> apply_alert_config(const std::string& json_text, AlertConfig& config) {
  const json j = json::parse(json_text, nullptr, false, /*ignore_comments=*/true);
  if (j.is_discarded() || !j.is_object()) return make_error("alerts: must be an object");
  for (const auto& [key, v] : j.items()) {
    Result<void> r;
    if (key == "webhooks") {
      r = apply_webhooks(v, config.webhooks);
    } else if (key == "backfill_age_s") {
      r = read_seconds(v, key, config.backfill_age_s, false);
    } else if (key == "link_check_s") {
      r = read_seconds(v, key, config.link_check_s, true);
    } else if (key == "push_backfill") {
      if (!v.is_boolean()) return config_error(key, "must be true or false");
      config.push_backfill = v.get<bool>();
    } else if (key == "link_window_cadus") {
      if (!v.is_number_unsigned() || v.get<std::uint64_t>() == 0)
        return config_error(key, "must be a whole number above 0");
      config.link_window_cadus = v.get<std::uint64_t>();
    } else if (key == "delivery") {
      r = apply_delivery(v, config.delivery);
    } else if (key == "rules") {
      r = apply_rules(v, config.rules);
    } else {
      return config_error(key, "unknown setting");
    }
    if (!r) return r;
  }
  return {};
}

}  // namespace staracc::alerts
