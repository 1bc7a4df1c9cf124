// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/interval.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <numbers>
#include <span>
#include <thread>

namespace staracc::analysis {
namespace {

// The samples of v in [from, to). Per-orbit jobs pass exactly the orbit's samples, so
// the common case is a view of v itself; only a narrower interval makes a copy.
template <class T>
struct Selection {
  std::vector<T> copy;
  std::span<const T> view;
};

template <class T, class TimeOf>
Selection<T> in_interval(const std::vector<T>& v, double from, double to, TimeOf time_of) {
  Selection<T> s;
  auto inside = [&](const T& x) {
    const double t = time_of(x);
    return t >= from && t < to;
  };
  if (std::all_of(v.begin(), v.end(), inside)) {
    s.view = v;
    return s;
  }
  std::copy_if(v.begin(), v.end(), std::back_inserter(s.copy), inside);
  s.view = s.copy;  // a moved vector keeps its buffer, so the view stays valid
  return s;
}

// The extent of all the data, [first, last] made half-open by the next double.
std::pair<double, double> data_extent(const IntervalInput& in) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  auto take = [&](double t) {
    if (!std::isfinite(t)) return;
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  };
  for (const UnitInput& u : in.units) {
    for (const telemetry::AttitudeSample& s : u.attitude) take(s.time);
    for (const telemetry::AuxSample& s : u.aux) take(s.time);
  }
  for (const telemetry::DualSample& d : in.dual) take(d.time);
  if (lo > hi) return {0.0, 0.0};
  return {lo, std::nextafter(hi, std::numeric_limits<double>::infinity())};
}

// Every method of one unit over its prepared series (METHODS §2, §3, §6, health).
UnitResult analyze_unit(const std::string& name, std::span<const telemetry::AttitudeSample> samples,
                        std::span<const telemetry::AuxSample> aux, const PreparedSeries& prepared,
                        const MethodOptions& own, const IntervalResult& interval) {
  UnitResult ur;
  ur.name = name;
  ur.samples = samples.size();
  ur.preparation = prepared.counts;
  ur.segments = prepared.segments.size();

  Coverage nea_coverage;
  std::vector<std::size_t> segment_starts;
  const std::vector<AxisSample> increments =
      nea_increments(prepared, own.nea, &nea_coverage, &segment_starts);
  ur.nea = nea_from_increments(increments, nea_coverage);
  put_nea_bounds(ur.nea, increments);
  ur.nea.detrend_window = own.nea.detrend_window;
  if (ur.nea.outcome.ok) {
    ur.nea.nea_detrended = detrended_three_sigma(increments, segment_starts, own.nea.detrend_window,
                                                 &ur.nea.nea_detrended_bounds);
  }
  ur.total = total_error(prepared, own.total);
  if (ur.nea.outcome.ok && ur.total.outcome.ok) {
    ur.lsfe = low_spatial_frequency_error(ur.total.total, ur.nea.nea_white);
    ur.lsfe_bounds = low_spatial_frequency_error_bounds(ur.total.total, ur.total.total_bounds,
                                                        ur.nea.nea_white, ur.nea.nea_white_bounds);
    ur.lsfe_outcome.ok = true;
    ur.lsfe_corrected = corrected_lsfe(ur.total, ur.nea.nea_detrended, ur.nea.nea_detrended_bounds);
  } else {
    ur.lsfe_outcome.reason = !ur.total.outcome.ok ? ur.total.outcome.reason : ur.nea.outcome.reason;
    ur.lsfe_corrected.outcome = ur.lsfe_outcome;
  }
  if (auto w = boresight_sky_rate(prepared)) ur.sky_rate_deg_s = *w * 180.0 / std::numbers::pi;
  ur.stars = star_statistics(aux, increments, own.stars);
  ur.health = unit_health(samples, aux, interval.from, interval.to);
  if (ur.samples > 0) {
    ur.health.valid_share =
        static_cast<double>(ur.preparation.used) / static_cast<double>(ur.samples);
  }
  return ur;
}

// METHODS §7: each unit prepared again with a gap factor of 5 (step 1: the spline
// bridges shorter gaps), on unit A's grid.
RelativeResult relative_of_pair(std::span<const telemetry::AttitudeSample> a,
                                std::span<const telemetry::AttitudeSample> b,
                                const UnitResult& result_a, const UnitResult& result_b,
                                const MethodOptions& own_a, const MethodOptions& own_b) {
  SeriesOptions wide_a = own_a.series, wide_b = own_b.series;
  wide_a.gap_factor = wide_b.gap_factor = 5.0;
  RelativeOptions o = own_a.relative;
  o.grid_period_s = own_a.nea.grid_period_s;
  o.welch.sampling_hz = 1.0 / o.grid_period_s;
  auto detrended = [](const UnitResult& u) -> std::optional<Axes> {
    if (!u.nea.outcome.ok) return std::nullopt;
    return u.nea.nea_detrended;
  };
  return relative_attitude(prepare_series(a, wide_a), prepare_series(b, wide_b),
                           detrended(result_a), detrended(result_b), o);
}

// Calls each(i) for i in [0, n), on `threads` threads (this one included): thread k
// takes k, k + threads, ... An exception of any is thrown here once all have ended.
template <class Each>
void for_each_index(std::size_t n, std::size_t threads, Each each) {
  threads = std::min(threads, n);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) each(i);
    return;
  }
  std::vector<std::exception_ptr> errors(threads);
  auto run = [&](std::size_t k) {
    try {
      for (std::size_t i = k; i < n; i += threads) each(i);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> others;
  others.reserve(threads - 1);
  for (std::size_t k = 1; k < threads; ++k) others.emplace_back(run, k);
  run(0);
  for (std::thread& t : others) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace

MethodOptions MethodOptions::for_unit(const std::string& name) const {
  MethodOptions o = *this;
  const auto t = units.find(name);
  if (t == units.end()) return o;
  o.series.nominal_period_s = t->second.period_s;
  o.series.tracking_modes = t->second.tracking_modes;
  o.nea.grid_period_s = t->second.period_s;
  o.total.window = t->second.window;
  o.nea.detrend_window = t->second.window;  // METHODS §2 step 8: W as in §3
  return o;
}

IntervalResult analyze_interval(const IntervalInput& input, const MethodOptions& options,
                                std::size_t unit_threads) {
  IntervalResult result;
  result.options = options;
  result.unit_a = input.unit_a;
  result.unit_b = input.unit_b;
  const auto [lo, hi] = data_extent(input);
  result.from = input.from.value_or(lo);
  result.to = input.to.value_or(hi);

  const std::size_t n = input.units.size();
  std::vector<PreparedSeries> prepared(n);
  std::vector<Selection<telemetry::AuxSample>> aux(n);
  std::vector<Selection<telemetry::AttitudeSample>> attitude(n);
  std::vector<UnitResult> units(n);
  // Unit u's methods: they read only the unit's own input and `result`'s interval.
  auto analyse = [&](std::size_t u) {
    const UnitInput& unit = input.units[u];
    attitude[u] = in_interval(unit.attitude, result.from, result.to,
                              [](const telemetry::AttitudeSample& s) { return s.time; });
    aux[u] = in_interval(unit.aux, result.from, result.to,
                         [](const telemetry::AuxSample& s) { return s.time; });
    const MethodOptions own = options.for_unit(unit.name);
    prepared[u] = prepare_series(attitude[u].view, own.series);
    units[u] = analyze_unit(unit.name, attitude[u].view, aux[u].view, prepared[u], own, result);
  };
  for_each_index(n, std::max<std::size_t>(1, unit_threads), analyse);
  result.units = std::move(units);

  auto index_of = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t u = 0; u < input.units.size(); ++u) {
      if (input.units[u].name == name) return u;
    }
    return std::nullopt;
  };
  const auto dual = in_interval(input.dual, result.from, result.to,
                                [](const telemetry::DualSample& d) { return d.time; });
  AngleInputs ai;
  ai.dual = dual.view;
  if (auto a = index_of(input.unit_a)) {
    ai.series_a = &prepared[*a];
    ai.aux_a = aux[*a].view;
  }
  if (auto b = index_of(input.unit_b)) {
    ai.series_b = &prepared[*b];
    ai.aux_b = aux[*b].view;
  }
  if (input.unit_a.empty() || input.unit_b.empty()) {
    // METHODS §4 needs the pair: a mission of one unit, or with no dual-unit packet.
    result.angle.outcome.reason = "no pair: the mission has no units of roles A and B";
    result.angle.raw = result.angle.outcome;
    result.angle.aligned.outcome = result.angle.outcome;
    result.angle.orbit.outcome = result.angle.orbit_raw.outcome = result.angle.outcome;
    result.relative.outcome = result.relative.band = result.relative.per_unit.outcome =
        result.angle.outcome;
    return result;
  }
  result.angle = inter_boresight_angle(ai, options.angle);
  const auto a = index_of(input.unit_a), b = index_of(input.unit_b);
  if (!a || !b) {
    result.relative.outcome.reason =
        "no pair: the interval has no samples of " + (a ? input.unit_b : input.unit_a);
    result.relative.band = result.relative.per_unit.outcome = result.relative.outcome;
    return result;
  }
  result.relative =
      relative_of_pair(attitude[*a].view, attitude[*b].view, result.units[*a], result.units[*b],
                       options.for_unit(input.unit_a), options.for_unit(input.unit_b));
  return result;
}

}  // namespace staracc::analysis
