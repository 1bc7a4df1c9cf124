// SPDX-License-Identifier: Apache-2.0
#pragma once
// The orbits of the store (METHODS §5), found in the dual-unit samples or by a clock.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::store {

// An orbit's id: the store's, given when the orbit is first found and never changed
// (docs/store.md, "Orbit identity"). Jobs and alerts name orbits by it.
using OrbitId = std::uint32_t;

struct OrbitRecord {
  OrbitId id = 0;
  std::uint32_t number = 0;  // the on-board counter: two orbits may have one number
  double start = 0;
  // The next orbit's start once it has arrived, or start + OrbitRules::longest_orbit_s
  // if that is sooner; before the next orbit, one nominal period after the start (or
  // its last sample, if later) once that time has passed by the clock. None: open.
  std::optional<double> end;
  double first_arg_lat_deg = 0;
  bool partial = false;        // the start was not received
  bool complete = false;       // closed: it has an end, and its job may run
  std::int64_t data_mark = 0;  // samples stored in the orbit; grows with late data
  double changed_at = 0;       // unix seconds
};

// "orbit 5 (id 17, from 2026-01-01T07:55:00.000Z)": an orbit as a log line names it.
std::string orbit_label(const OrbitRecord& orbit);

// How orbits are found (METHODS §5): from the dual-unit samples' orbit numbers, or,
// for a mission without dual-unit samples, from a configured orbit period and the
// time of an ascending node: orbit n then runs from node + (n - 1) period for one
// period, and holds the samples of any kind whose time falls in it.
struct OrbitClock {
  double period_s = 5700;
  double node_unix = 0;  // the start of orbit 1
};

// Where the on-board counter did not count on (docs/store.md): recorded once, for the
// first orbit after it.
enum class CounterEventKind : std::uint8_t {
  kBack,    // the number went back: an on-board reset
  kRepeat,  // the number is another orbit's, at another time (a reset, an older archive)
  kJump,    // it went forward by more than the time since the orbit before
};
std::string_view counter_event_name(CounterEventKind kind);  // "back", "repeat", "jump"
std::optional<CounterEventKind> parse_counter_event_kind(std::string_view name);

struct CounterEvent {
  OrbitId orbit_id = 0;
  CounterEventKind kind = CounterEventKind::kBack;
  std::optional<std::uint32_t> previous_number;  // the orbit before it in time
  std::uint32_t number = 0;
  double at = 0;  // on-board time of the orbit's start
  std::string found_at;
};

struct OrbitRules {
  double partial_above_deg = 5;     // a first sample above this argument of latitude: partial
  double nominal_period_s = 5700;   // what the counter's steps are checked against
  std::optional<OrbitClock> clock;  // none: the dual-unit samples say
  // METHODS §5: an orbit of the dual-unit samples ends where the next one received
  // starts, but at most this long after its own start (1.25 nominal periods): the
  // samples after it belong to no orbit. A reception gap is not a 16-hour orbit.
  double longest_orbit_s = 1.25 * 5700;
};

class OrbitRepository {
 public:
  virtual ~OrbitRepository() = default;

  // Finds the orbits the samples committed since the last call touch (METHODS §5), by
  // `rules`, and records each with the number of samples it holds; an orbit whose
  // start lies at an argument of latitude above `rules.partial_above_deg` is partial.
  // An open orbit whose nominal end has passed by `now_unix` is closed without waiting
  // for the next one (docs/store.md, "Closing the newest orbit"). Returns how many
  // orbits are new or changed. `now_unix` 0 is the wall clock.
  virtual Result<std::size_t> refresh(const OrbitRules& rules, double now_unix) = 0;
  // Every orbit, in on-board time order.
  virtual Result<std::vector<OrbitRecord>> all() const = 0;
  virtual Result<std::optional<OrbitRecord>> find(OrbitId id) const = 0;
  // The orbits of an on-board number, in time order: one, or several after a reset.
  virtual Result<std::vector<OrbitRecord>> numbered(std::uint32_t number) const = 0;
  // Orbits starting in [from, to), at most `limit`, in time order: from the earliest,
  // starting after `after_start`; or, `newest_first`, from the latest, before it.
  virtual Result<std::vector<OrbitRecord>> page(std::optional<double> from,
                                                std::optional<double> to,
                                                std::optional<double> after_start,
                                                std::size_t limit, bool newest_first) const = 0;
  // Where the counter did not count on, in time order.
  virtual Result<std::vector<CounterEvent>> counter_events() const = 0;
};

}  // namespace staracc::store
