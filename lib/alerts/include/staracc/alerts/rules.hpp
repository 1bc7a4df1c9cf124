// SPDX-License-Identifier: Apache-2.0
#pragma once
// The alert rules (docs/alerts.md): what is watched, its limits, severity, persistence
// and clear condition. Defaults come from the mission dictionary (ICD §5) where it has
// them; the daemon's config file overrides any of them by rule name.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/alert_records.hpp"

namespace staracc::alerts {

using store::Severity;

// Whether a value is out of limits above its limit (noise, gaps) or below it (shares).
enum class Direction { kAbove, kBelow };

struct Threshold {
  double limit = 0;                // out of limits past this
  double clear = 0;                // back within limits at or inside this (hysteresis)
  std::optional<double> critical;  // escalates to critical past this
};

// What a rule holds against its limits (docs/alerts.md, "Deciding on the interval").
enum class Decision {
  kValue,     // the value itself: out past the limit, clear inside `clear`
  kInterval,  // a figure's 95 % interval: out where all of it is past the limit, clear
              // where all of it is inside; the value where a figure has no interval
};

struct Rule {
  std::string name;         // "nea", "link_crc_rate", ...
  std::string description;  // what it watches
  std::string value_unit;   // "arcsec", "share", "degC", "s", "frames", "failures"
  Direction direction = Direction::kAbove;
  // kInterval by default for the figures that carry an interval (the catalogue's
  // interval_pointer); the config's "decide": "value" goes back to the point figure.
  Decision decide = Decision::kValue;
  Severity severity = Severity::kWarning;  // when it opens
  int persistence = 1;                     // consecutive evaluations out of limits before it opens
  int clear_after = 1;  // consecutive evaluations within `clear` before it clears
  bool enabled = true;
  // By axis ("x", "y", "z") for the accuracy rules, else one under "".
  std::map<std::string, Threshold> thresholds;

  const Threshold* threshold(const std::string& axis) const;
};

struct DeliveryOptions {
  double timeout_s = 10;                 // one POST, connect to response
  double retry_base_s = 5;               // the first retry after this, doubling
  double retry_max_s = 300;              // and at most this apart
  double give_up_after_s = 7 * 86400.0;  // a notification still undelivered then is expired
  // Where operators open the console ("https://staracc.example:8443"): the links in a
  // notification start with it; empty, they are paths ("/alerts/12").
  std::string console_url;
  bool operator==(const DeliveryOptions&) const = default;
};

struct AlertConfig {
  std::vector<Rule> rules;
  std::vector<std::string> webhooks;  // http://host:port/path, each gets every notification
  // An orbit that ended longer ago than this is backfill: its alerts are stored and
  // marked, and not pushed unless push_backfill.
  double backfill_age_s = 86400;
  bool push_backfill = false;
  // Link rules: counters are evaluated per ingest of at least this many CADUs (a
  // quiet link ends an ingest early), and the link silence check runs this often.
  std::uint64_t link_window_cadus = 1000;
  double link_check_s = 10;
  DeliveryOptions delivery;

  const Rule* rule(const std::string& name) const;
};

// Every rule with its default: accuracy limits from the dictionary's specifications,
// the mounting temperature range and nominal angle from its constants.
AlertConfig default_alert_config(const mission::MissionDictionary& mission);

// Applies the "alerts" object of a config file to `config`; an error names the key,
// as "alerts.rules.nea.limit.x: must be a number".
Result<void> apply_alert_config(const std::string& json_text, AlertConfig& config);

}  // namespace staracc::alerts
