// SPDX-License-Identifier: Apache-2.0
#include "staracc/report/table.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/core/time.hpp"

namespace staracc::report {
namespace {

using namespace staracc::analysis;

// printf into a std::string: the table is fixed-width text, which printf does best.
void line(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void line(std::string& out, const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  out += buffer;
  out += '\n';
}

// The label padded to `width` characters as a terminal shows them: UTF-8 continuation
// bytes take no column, so "3σ" is two.
std::string padded(std::string_view label, std::size_t width) {
  std::string out(label);
  const std::size_t shown =
      static_cast<std::size_t>(std::count_if(label.begin(), label.end(), [](char c) {
        return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
      }));
  if (shown < width) out.append(width - shown, ' ');
  return out;
}

void axes_row(std::string& out, const char* label, const Outcome& o, const Axes& a,
              std::size_t samples) {
  const std::string l = padded(label, 20);
  if (o.ok) {
    line(out, "  %s %13.2f %13.2f %13.2f %9zu", l.c_str(), a.x, a.y, a.z, samples);
  } else {
    line(out, "  %s %41s %9zu  %s", l.c_str(), "-", samples, o.reason.c_str());
  }
}

std::string fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

void heading(std::string& out) {
  line(out, "  %s %13s %13s %13s %9s", padded("3 sigma, arcsec", 20).c_str(), "x", "y", "z (roll)",
       "samples");
}

// The row under a figure's: its 95 % interval on each axis, "lower-upper", and the
// fewest effective samples of its axes (docs/methods.md "Uncertainty").
void interval_row(std::string& out, const Figure& f, const IntervalResult& r,
                  std::string_view unit) {
  std::string cells;
  double fewest = -1;
  for (const std::string_view axis : figure_axes(f)) {
    const std::optional<Bounds> b = f.bounds(r, unit, axis);
    if (!b) return;
    char cell[48];
    std::snprintf(cell, sizeof cell, " %13s", (fixed(b->lower) + "-" + fixed(b->upper)).c_str());
    cells += cell;
    if (fewest < 0 || b->effective_samples < fewest) fewest = b->effective_samples;
  }
  if (!f.per_axis) cells += std::string(28, ' ');
  line(out, "  %s%s %9.0f  effective", padded("  95 % interval", 20).c_str(), cells.c_str(),
       fewest);
}

// One row of the catalogue's figure for `unit` (METHODS: the figure's own section): its
// axes, or one value under x for a figure without axes.
void figure_row(std::string& out, const Figure& f, const IntervalResult& r, std::string_view unit,
                const std::string& label) {
  const Outcome made = f.made(r, unit);
  const std::size_t samples = f.samples(r, unit);
  if (!f.per_axis) {
    const std::string l = padded(label, 20);
    if (made.ok) {
      line(out, "  %s %13.2f %27s %9zu", l.c_str(), f.value(r, unit, "").value_or(0.0), "",
           samples);
      interval_row(out, f, r, unit);
    } else {
      line(out, "  %s %13s %27s %9zu  %s", l.c_str(), "-", "", samples, made.reason.c_str());
    }
    return;
  }
  if (!made.ok) {
    axes_row(out, label.c_str(), made, Axes{}, samples);
    return;
  }
  // Each axis its value, "≤ upper" where its upper bound is all the figure is
  // (lsfe_corrected), or "-" where the method made none on it (never a 0).
  std::string cells;
  bool every_axis = true, a_bound = false;
  for (const std::string_view axis : figure_axes(f)) {
    const std::optional<double> v = f.value(r, unit, axis);
    const std::optional<Bounds> b = v ? std::nullopt : f.bounds(r, unit, axis);
    char cell[32];
    if (v) {
      std::snprintf(cell, sizeof cell, " %13.2f", *v);
    } else if (b) {
      // "≤" is three bytes and one column: two more bytes of width.
      std::snprintf(cell, sizeof cell, " %15s", ("≤ " + fixed(b->upper)).c_str());
      a_bound = true;
    } else {
      std::snprintf(cell, sizeof cell, " %13s", "-");
      every_axis = false;
    }
    cells += cell;
  }
  line(out, "  %s%s %9zu%s%s", padded(label, 20).c_str(), cells.c_str(), samples,
       every_axis ? "" : "  (-: no figure on that axis; the result says why)",
       a_bound ? "  (≤: not shown above 0, only its upper bound)" : "");
  interval_row(out, f, r, unit);
}

void unit_block(std::string& out, const IntervalResult& r, const UnitResult& u) {
  line(out, "Unit %s: %zu samples, %zu used in %zu segment%s", u.name.c_str(), u.samples,
       u.preparation.used, u.segments, u.segments == 1 ? "" : "s");
  const PreparationCounts& p = u.preparation;
  if (p.used != p.input) {
    line(out, "  left out: %zu invalid, %zu not tracking, %zu bad quaternion, %zu duplicate time",
         p.invalid_flag, p.not_tracking, p.bad_quaternion, p.duplicate_time);
  }
  heading(out);
  for (const Figure& f : figures()) {
    if (f.scope == FigureScope::kUnit) figure_row(out, f, r, u.name, std::string(f.title));
  }
  line(out, "  total and LSFE by a window of %zu samples, degree %zu (METHODS §3)", u.total.window,
       u.total.degree);
  if (u.sky_rate_deg_s) line(out, "  boresight sky rate %.4f deg/s", *u.sky_rate_deg_s);
  const StarStatistics& s = u.stars;
  if (s.outcome.ok) {
    line(out,
         "  attitude stars mean %.1f (%d to %d); detection ratio %.2f, at least 0.70 in %.0f %%",
         s.attitude.mean, s.attitude.min, s.attitude.max, s.detection_ratio_mean,
         100.0 * s.share_ratio_at_least_070);
    for (const StarBin& b : s.bins) {
      if (!b.outcome.ok) continue;
      const std::string name = b.high == 0 ? std::to_string(b.low) + "+"
                                           : std::to_string(b.low) + "-" + std::to_string(b.high);
      line(out, "  NEA at %-5s stars %13.2f %13.2f %13.2f %9zu", name.c_str(), b.nea.x, b.nea.y,
           b.nea.z, b.samples);
    }
    if (s.fit.ok) {
      line(out, "  NEA = k/sqrt(N), k %13.2f %13.2f %13.2f", s.k.x, s.k.y, s.k.z);
    }
  } else {
    line(out, "  stars: %s", s.outcome.reason.c_str());
  }
}

void angle_block(std::string& out, const IntervalResult& r) {
  const AngleResult& a = r.angle;
  if (r.unit_a.empty() || r.unit_b.empty()) {
    line(out, "Inter-boresight angle: %s", a.outcome.reason.c_str());
    return;
  }
  const bool formed = a.source == PairSource::kUnitASeries;
  line(out, "Inter-boresight angle %s-%s: %zu of %zu %s", r.unit_a.c_str(), r.unit_b.c_str(),
       a.samples, a.input,
       formed ? "samples formed from unit A's 2 s series (no dual-unit packets)" : "dual samples");
  if (!a.outcome.ok) {
    line(out, "  %s", a.outcome.reason.c_str());
    return;
  }
  if (a.raw.ok) {
    line(out, "  raw       mean %.5f deg, bias %+.2f\"", a.mean_deg, a.bias_arcsec);
    line(out, "  exposure misalignment: sky rate %.4f deg/s (%s), dt rms %.3f s, max %.3f s",
         a.omega_deg_s, a.omega_source.c_str(), a.dt_rms_s, a.dt_max_s);
    line(out, "            e_rms_arcsec %.2f\", e_max_arcsec %.2f\"", a.e_rms_arcsec,
         a.e_max_arcsec);
    line(out,
         "  paper     combined %.2f\", per unit %.2f\"  (3 sigma minus an rms: comparison only)",
         a.paper.combined, a.paper.per_unit);
  } else {
    line(out, "  raw       %s", a.raw.reason.c_str());
    line(out, "  sky rate %.4f deg/s (%s)", a.omega_deg_s, a.omega_source.c_str());
  }
  if (a.aligned.outcome.ok) {
    line(out, "  aligned   mean %.5f deg, bias %+.2f\", per unit %.2f\"  (%s)", a.aligned.mean_deg,
         a.aligned.bias_arcsec, a.aligned.per_unit, a.aligned.method.c_str());
  } else {
    line(out, "  aligned   %s", a.aligned.outcome.reason.c_str());
  }
  if (a.orbit.outcome.ok) {
    line(out, "  the orbit term is of the %s angle: %s (p = %.3g, Wald test of its two terms)",
         a.orbit_from_aligned ? "aligned" : "raw", a.orbit.detected ? "detected" : "not detected",
         a.orbit.p_value);
  }
  if (a.orbit_from_aligned && a.orbit_raw.outcome.ok) {
    line(out, "  orbit-period amplitude of the raw angle %.2f\"", a.orbit_raw.amplitude_arcsec);
  }
  auto corr = [&](const std::string& name, const TemperatureCorrelation& t) {
    if (t.outcome.ok) {
      line(out, "  correlation with %s mounting temperature %+.2f (%zu samples)", name.c_str(), t.r,
           t.samples);
    } else {
      line(out, "  correlation with %s mounting temperature: %s", name.c_str(),
           t.outcome.reason.c_str());
    }
  };
  corr(r.unit_a, a.temperature_a);
  corr(r.unit_b, a.temperature_b);
}

// The pair's figures from the catalogue: the relative attitude, each unit's share of it,
// the inter-boresight angle (METHODS §4, §7).
void pair_block(std::string& out, const IntervalResult& r) {
  if (r.unit_a.empty() || r.unit_b.empty()) return;
  line(out, "Pair %s-%s", r.unit_a.c_str(), r.unit_b.c_str());
  heading(out);
  for (const Figure& f : figures()) {
    if (f.scope == FigureScope::kPair) {
      figure_row(out, f, r, "", std::string(f.title));
    } else if (f.scope == FigureScope::kUnitOfPair) {
      for (const std::string& unit : {r.unit_a, r.unit_b}) {
        figure_row(out, f, r, unit, std::string(f.title) + ", " + unit);
      }
    }
  }
  out += '\n';
}

// METHODS §7: the pair's relative attitude, its band split and each unit's share.
void relative_block(std::string& out, const IntervalResult& r) {
  const RelativeResult& rel = r.relative;
  if (!rel.outcome.ok) {
    line(out, "Relative attitude: %s", rel.outcome.reason.c_str());
    return;
  }
  line(out, "Relative attitude %s-%s in %s axes: %zu points in %zu runs, mounting %.5f deg",
       r.unit_a.c_str(), r.unit_b.c_str(), r.unit_a.c_str(), rel.samples, rel.runs,
       rel.mounting_deg);
  line(out, "  %s %13s %13s %13s %9s", padded("band, 3 sigma", 20).c_str(), "x", "y", "z (roll)",
       "segments");
  axes_row(out, "white", rel.band, rel.white_3sigma, rel.psd.segments);
  axes_row(out, "below 0.125 Hz", rel.band, rel.low_3sigma, rel.psd.segments);
  if (rel.per_unit.outcome.ok) {
    line(out,
         "  full band per unit split assuming cross-boresight error powers in the ratio %.3f "
         "of the units' white noise",
         rel.per_unit.ratio);
  }
}

}  // namespace

std::string interval_table(const IntervalResult& result, const std::vector<std::string>& units) {
  std::string out;
  line(out,
       "StarAcc accuracy analysis, %s to %s (arcsec, 3 sigma; x, y across the boresight, z about "
       "it)",
       format_iso8601(result.from).c_str(), format_iso8601(result.to).c_str());
  for (const UnitResult& u : result.units) {
    if (!units.empty() && std::find(units.begin(), units.end(), u.name) == units.end()) continue;
    out += '\n';
    unit_block(out, result, u);
  }
  out += '\n';
  pair_block(out, result);
  angle_block(out, result);
  relative_block(out, result);
  return out;
}

}  // namespace staracc::report
