// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/catalogue.hpp"

#include <algorithm>

namespace staracc::analysis {
namespace {

// A figure, or its interval, where its method made it.
template <class T>
std::optional<T> made(const Outcome& o, const T& v) {
  return o.ok ? std::optional<T>(v) : std::nullopt;
}

double on_axis(const Axes& a, std::string_view axis) {
  return axis == "x" ? a.x : axis == "y" ? a.y : a.z;
}

const UnitResult* unit_of(const IntervalResult& r, std::string_view name) {
  const auto it = std::find_if(r.units.begin(), r.units.end(),
                               [name](const UnitResult& u) { return u.name == name; });
  return it == r.units.end() ? nullptr : &*it;
}

// Whether each figure was made, and why not.
Outcome no_unit(std::string_view unit) {
  return {false, "no unit " + std::string(unit) + " in the result"};
}
Outcome nea_made(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->nea.outcome : no_unit(unit);
}
Outcome total_made(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->total.outcome : no_unit(unit);
}
Outcome lsfe_made(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->lsfe_outcome : no_unit(unit);
}
Outcome lsfe_corrected_made(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->lsfe_corrected.outcome : no_unit(unit);
}
Outcome relative_made(const IntervalResult& r, std::string_view) { return r.relative.outcome; }
Outcome full_band_made(const IntervalResult& r, std::string_view unit) {
  if (!r.relative.outcome.ok) return r.relative.outcome;
  if (!r.relative.per_unit.outcome.ok) return r.relative.per_unit.outcome;
  if (unit != r.unit_a && unit != r.unit_b)
    return {false, std::string(unit) + " is not a unit of the pair"};
  return r.relative.per_unit.outcome;
}
Outcome angle_raw_made(const IntervalResult& r, std::string_view) {
  return r.angle.outcome.ok ? r.angle.raw : r.angle.outcome;
}
Outcome angle_aligned_made(const IntervalResult& r, std::string_view) {
  return r.angle.outcome.ok ? r.angle.aligned.outcome : r.angle.outcome;
}
Outcome orbit_amplitude_made(const IntervalResult& r, std::string_view) {
  return r.angle.outcome.ok ? r.angle.orbit.outcome : r.angle.outcome;
}

std::optional<double> nea(const IntervalResult& r, std::string_view unit, std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea, axis)) : std::nullopt;
}
std::optional<double> nea_white(const IntervalResult& r, std::string_view unit,
                                std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea_white, axis)) : std::nullopt;
}
std::optional<double> nea_detrended(const IntervalResult& r, std::string_view unit,
                                    std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea_detrended, axis)) : std::nullopt;
}
std::optional<double> total(const IntervalResult& r, std::string_view unit, std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->total.outcome, on_axis(u->total.total, axis)) : std::nullopt;
}
std::optional<double> lsfe(const IntervalResult& r, std::string_view unit, std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->lsfe_outcome, on_axis(u->lsfe, axis)) : std::nullopt;
}
std::size_t axis_index(std::string_view axis) { return axis == "x" ? 0 : axis == "y" ? 1 : 2; }

// Unset on an axis where only its upper bound is a figure (its interval has it).
std::optional<double> lsfe_corrected(const IntervalResult& r, std::string_view unit,
                                     std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  if (u == nullptr || !u->lsfe_corrected.outcome.ok) return std::nullopt;
  if (u->lsfe_corrected.upper_bound_only[axis_index(axis)]) return std::nullopt;
  return on_axis(u->lsfe_corrected.value, axis);
}

// METHODS §7 step 9: a unit of the pair's share of the relative attitude.
std::optional<double> full_band(const IntervalResult& r, std::string_view unit,
                                std::string_view axis) {
  const PerUnitSplit& s = r.relative.per_unit;
  if (!r.relative.outcome.ok || !s.outcome.ok) return std::nullopt;
  const std::size_t at = axis_index(axis);
  if (unit == r.unit_a) {
    return s.negative[at] ? std::nullopt : std::optional<double>(on_axis(s.a, axis));
  }
  if (unit == r.unit_b) {
    return s.negative[3 + at] ? std::nullopt : std::optional<double>(on_axis(s.b, axis));
  }
  return std::nullopt;
}

std::optional<double> relative(const IntervalResult& r, std::string_view, std::string_view axis) {
  return made(r.relative.outcome, on_axis(r.relative.three_sigma, axis));
}

// The angle's inner figures exist only where the angle as a whole was made.
std::optional<double> angle_raw(const IntervalResult& r, std::string_view, std::string_view) {
  return made(angle_raw_made(r, ""), r.angle.angle_3sigma_arcsec);
}
std::optional<double> angle_aligned(const IntervalResult& r, std::string_view, std::string_view) {
  return made(angle_aligned_made(r, ""), r.angle.aligned.angle_3sigma_arcsec);
}
std::optional<double> orbit_amplitude(const IntervalResult& r, std::string_view, std::string_view) {
  return made(orbit_amplitude_made(r, ""), r.angle.orbit.amplitude_arcsec);
}

// The samples each figure is made from.
std::size_t nea_samples(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->nea.coverage.samples : 0;
}
std::size_t total_samples(const IntervalResult& r, std::string_view unit) {
  const UnitResult* u = unit_of(r, unit);
  return u ? u->total.coverage.samples : 0;
}
std::size_t relative_samples(const IntervalResult& r, std::string_view) {
  return r.relative.samples;
}
std::size_t angle_samples(const IntervalResult& r, std::string_view) { return r.angle.samples; }
std::size_t aligned_samples(const IntervalResult& r, std::string_view) {
  return r.angle.aligned.samples;
}
// METHODS §4 step 7: the orbit term is fitted to the aligned angle where there is one.
std::size_t orbit_samples(const IntervalResult& r, std::string_view) {
  return r.angle.orbit_from_aligned ? r.angle.aligned.samples : r.angle.samples;
}

// Each figure's 95 % interval, where it was made.
const Bounds& on_axis(const AxesBounds& b, std::string_view axis) {
  return axis == "x" ? b.x : axis == "y" ? b.y : b.z;
}
std::optional<Bounds> nea_bounds(const IntervalResult& r, std::string_view unit,
                                 std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea_bounds, axis)) : std::nullopt;
}
std::optional<Bounds> nea_white_bounds(const IntervalResult& r, std::string_view unit,
                                       std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea_white_bounds, axis)) : std::nullopt;
}
std::optional<Bounds> nea_detrended_bounds(const IntervalResult& r, std::string_view unit,
                                           std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->nea.outcome, on_axis(u->nea.nea_detrended_bounds, axis)) : std::nullopt;
}
std::optional<Bounds> total_bounds(const IntervalResult& r, std::string_view unit,
                                   std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->total.outcome, on_axis(u->total.total_bounds, axis)) : std::nullopt;
}
std::optional<Bounds> lsfe_bounds(const IntervalResult& r, std::string_view unit,
                                  std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->lsfe_outcome, on_axis(u->lsfe_bounds, axis)) : std::nullopt;
}
// Set on every axis, an upper-bound-only one too.
std::optional<Bounds> lsfe_corrected_bounds(const IntervalResult& r, std::string_view unit,
                                            std::string_view axis) {
  const UnitResult* u = unit_of(r, unit);
  return u ? made(u->lsfe_corrected.outcome, on_axis(u->lsfe_corrected.bounds, axis))
           : std::nullopt;
}
std::optional<Bounds> relative_bounds(const IntervalResult& r, std::string_view,
                                      std::string_view axis) {
  return made(r.relative.outcome, on_axis(r.relative.bounds, axis));
}
std::optional<Bounds> angle_raw_bounds(const IntervalResult& r, std::string_view,
                                       std::string_view) {
  return made(angle_raw_made(r, ""), r.angle.angle_3sigma_bounds);
}
std::optional<Bounds> angle_aligned_bounds(const IntervalResult& r, std::string_view,
                                           std::string_view) {
  return made(angle_aligned_made(r, ""), r.angle.aligned.angle_3sigma_bounds);
}
std::optional<Bounds> orbit_amplitude_bounds(const IntervalResult& r, std::string_view,
                                             std::string_view) {
  return made(orbit_amplitude_made(r, ""), r.angle.orbit.bounds);
}
// Not yet: the per-unit split's (issue #30).
std::optional<Bounds> no_bounds(const IntervalResult&, std::string_view, std::string_view) {
  return std::nullopt;
}

constexpr const char* kPerUnit = "staracc_orbit_figure_arcsec";
constexpr const char* kAngle = "staracc_orbit_angle_arcsec";

// The order is the orbit list's, the CSV's, /metrics' and the observations'. The alert
// rules list each unit's figures with a rule on by default first, then those off by
// default, then the pair's (alerts::default_alert_config).
const Figure kFigures[] = {
    {"nea", "NEA 3σ", "NEA 3σ by epoch differences, the paper's figure (METHODS §2)",
     FigureScope::kUnit, true, "arcsec", "/units/{unit}/nea/{axis}", kPerUnit, "nea", "nea", "nea",
     FigureLimit::kNea, true, nea, nea_made, nea_samples, "/units/{unit}/nea/interval/{axis}",
     nea_bounds},
    {"nea_white", "NEA white 3σ", "NEA 3σ of one sample, nea/√2 (METHODS §2)", FigureScope::kUnit,
     true, "arcsec", "/units/{unit}/nea_white/{axis}", kPerUnit, "nea_white", "nea_white",
     "nea_white", FigureLimit::kNea, true, nea_white, nea_made, nea_samples,
     "/units/{unit}/nea_white/interval/{axis}", nea_white_bounds},
    {"nea_detrended", "NEA detrended 3σ",
     "NEA 3σ less the platform's varying rate (METHODS §2 step 8)", FigureScope::kUnit, true,
     "arcsec", "/units/{unit}/nea_detrended/{axis}", kPerUnit, "nea_detrended", "nea_detrended",
     "nea_detrended", FigureLimit::kNea, false, nea_detrended, nea_made, nea_samples,
     "/units/{unit}/nea_detrended/interval/{axis}", nea_detrended_bounds},
    {"total", "total 3σ", "total error 3σ by the sliding window (METHODS §3)", FigureScope::kUnit,
     true, "arcsec", "/units/{unit}/total/{axis}", kPerUnit, "total", "total", "total",
     FigureLimit::kTotal, true, total, total_made, total_samples,
     "/units/{unit}/total/interval/{axis}", total_bounds},
    {"lsfe", "LSFE 3σ", "low spatial frequency error 3σ (METHODS §3)", FigureScope::kUnit, true,
     "arcsec", "/units/{unit}/lsfe/{axis}", kPerUnit, "lsfe", "lsfe", "lsfe", FigureLimit::kLsfe,
     false, lsfe, lsfe_made, total_samples, "/units/{unit}/lsfe/interval/{axis}", lsfe_bounds},
    {"lsfe_corrected", "LSFE corrected 3σ",
     "LSFE 3σ less the window's share of the detrended white noise; an upper bound where "
     "not shown above 0 (docs/methods.md)",
     FigureScope::kUnit, true, "arcsec", "/units/{unit}/lsfe_corrected/{axis}", kPerUnit,
     "lsfe_corrected", "lsfe_corrected", "lsfe_corrected", FigureLimit::kLsfe, true, lsfe_corrected,
     lsfe_corrected_made, total_samples, "/units/{unit}/lsfe_corrected/interval/{axis}",
     lsfe_corrected_bounds},
    {"full_band", "full band 3σ",
     "a unit's full-band error 3σ from the pair's relative attitude (METHODS §7)",
     FigureScope::kUnitOfPair, true, "arcsec", "/relative/per_unit/{unit}/{axis}", kPerUnit,
     "full_band", "", "full_band", FigureLimit::kTotal, false, full_band, full_band_made,
     relative_samples, "", no_bounds},
    {"relative", "relative attitude 3σ",
     "3σ of the pair's relative attitude in unit A's axes, full band (METHODS §7)",
     FigureScope::kPair, true, "arcsec", "/relative/three_sigma/{axis}", "", "", "", "",
     FigureLimit::kNone, false, relative, relative_made, relative_samples,
     "/relative/three_sigma/interval/{axis}", relative_bounds},
    {"angle_raw", "angle 3σ, raw",
     "inter-boresight angle 3σ as sampled, exposure misalignment in it (METHODS §4)",
     FigureScope::kPair, false, "arcsec", "/angle/angle_3sigma", kAngle, "angle_3sigma", "", "",
     FigureLimit::kNone, false, angle_raw, angle_raw_made, angle_samples,
     "/angle/angle_3sigma_interval", angle_raw_bounds},
    {"angle_aligned", "angle 3σ, aligned",
     "inter-boresight angle 3σ, exposure misalignment removed (METHODS §4)", FigureScope::kPair,
     false, "arcsec", "/angle/aligned/angle_3sigma", kAngle, "aligned_3sigma",
     "angle_aligned_3sigma", "angle_3sigma", FigureLimit::kAngle, true, angle_aligned,
     angle_aligned_made, aligned_samples, "/angle/aligned/angle_3sigma_interval",
     angle_aligned_bounds},
    {"orbit_amplitude", "orbit term",
     "amplitude of the inter-boresight angle's orbit-period term (METHODS §4 step 7)",
     FigureScope::kPair, false, "arcsec", "/angle/orbit_amplitude_arcsec", kAngle,
     "orbit_amplitude", "", "", FigureLimit::kNone, false, orbit_amplitude, orbit_amplitude_made,
     orbit_samples, "/angle/orbit_amplitude_interval", orbit_amplitude_bounds},
};

void escape_into(std::string& out, std::string_view key) {
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
}

}  // namespace

std::span<const Figure> figures() { return kFigures; }

const Figure* find_figure(std::string_view name) {
  for (const Figure& f : kFigures) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::span<const std::string_view> figure_axes(const Figure& figure) {
  static constexpr std::string_view kAxes[] = {"x", "y", "z"};
  static constexpr std::string_view kNone[] = {""};
  return figure.per_axis ? std::span<const std::string_view>(kAxes)
                         : std::span<const std::string_view>(kNone);
}

std::string_view scope_name(FigureScope scope) {
  switch (scope) {
    case FigureScope::kUnit:
      return "unit";
    case FigureScope::kPair:
      return "pair";
    case FigureScope::kUnitOfPair:
      return "unit_of_pair";
  }
  return "unit";
}

std::string figure_pointer(const Figure& figure, std::string_view unit, std::string_view axis) {
  std::string out;
  const std::string_view p = figure.json_pointer;
  for (std::size_t i = 0; i < p.size();) {
    if (p.substr(i, 6) == "{unit}") {
      escape_into(out, unit);
      i += 6;
    } else if (p.substr(i, 6) == "{axis}") {
      out += axis;
      i += 6;
    } else {
      out += p[i++];
    }
  }
  return out;
}

std::string interval_pointer(const Figure& figure, std::string_view unit, std::string_view axis) {
  if (figure.interval_pointer.empty()) return "";
  Figure f = figure;
  f.json_pointer = figure.interval_pointer;
  return figure_pointer(f, unit, axis);
}

std::string figure_section(const Figure& figure) {
  const std::string_view p = figure.json_pointer;
  return std::string(p.substr(1, p.find('/', 1) - 1));
}

}  // namespace staracc::analysis
