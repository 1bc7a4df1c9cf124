// SPDX-License-Identifier: Apache-2.0
#include "staracc/report/json.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/core/time.hpp"

namespace staracc::report {
namespace {

using nlohmann::json;
using namespace staracc::analysis;

// Figures of a method: the value when the method succeeded, else null and a reason.
json figure(const Outcome& o, double value) { return o.ok ? json(value) : json(nullptr); }

json axes(const Outcome& o, const Axes& a) {
  return {{"x", figure(o, a.x)}, {"y", figure(o, a.y)}, {"z", figure(o, a.z)}};
}

// An inner figure exists only when its outer method succeeded; the first failure
// is the reason.
Outcome both(const Outcome& outer, const Outcome& inner) {
  if (!outer.ok) return outer;
  return inner;
}

void add_reason(json& j, const Outcome& o) {
  if (!o.ok) j["reason"] = o.reason;
}

json coverage(const Coverage& c) {
  return {{"segments", c.segments},
          {"segments_skipped", c.segments_skipped},
          {"samples_skipped", c.samples_skipped}};
}

json counts(const CountStats& c) { return {{"mean", c.mean}, {"min", c.min}, {"max", c.max}}; }

json stars_json(const StarStatistics& s) {
  json j = {{"samples", s.samples}};
  if (!s.outcome.ok) {
    j["reason"] = s.outcome.reason;
    return j;
  }
  j["detected"] = counts(s.detected);
  j["guide"] = counts(s.guide);
  j["attitude"] = counts(s.attitude);
  j["detection_ratio_mean"] = s.detection_ratio_mean;
  j["share_ratio_at_least_0_70"] = s.share_ratio_at_least_070;
  json bins = json::array();
  for (const StarBin& b : s.bins) {
    json bj = {{"stars", b.high == 0 ? std::to_string(b.low) + "+"
                                     : std::to_string(b.low) + "-" + std::to_string(b.high)},
               {"samples", b.samples},
               {"mean_stars", figure(b.outcome, b.mean_stars)},
               {"nea", axes(b.outcome, b.nea)}};
    add_reason(bj, b.outcome);
    bins.push_back(std::move(bj));
  }
  j["nea_by_attitude_stars"] = std::move(bins);
  json fit = {{"model", "nea = k / sqrt(attitude stars)"}, {"k", axes(s.fit, s.k)}};
  add_reason(fit, s.fit);
  j["fit"] = std::move(fit);
  return j;
}

json unit_json(const UnitResult& u) {
  json j;
  j["samples"] = u.samples;
  j["used"] = u.preparation.used;
  j["segments"] = u.segments;
  j["excluded"] = {{"invalid_flag", u.preparation.invalid_flag},
                   {"not_tracking", u.preparation.not_tracking},
                   {"bad_quaternion", u.preparation.bad_quaternion},
                   {"duplicate_time", u.preparation.duplicate_time}};

  // The figures themselves are put in from the catalogue (put_figures); here, what
  // each method counted and why it made none.
  json nea = json::object();
  nea["samples"] = u.nea.coverage.samples;
  nea.update(coverage(u.nea.coverage));
  add_reason(nea, u.nea.outcome);
  j["nea"] = std::move(nea);
  j["nea_detrended"] = {{"window", u.nea.detrend_window}};

  json total = json::object();
  total["samples"] = u.total.coverage.samples;
  total["window"] = u.total.window;
  total["degree"] = u.total.degree;
  total.update(coverage(u.total.coverage));
  add_reason(total, u.total.outcome);
  j["total"] = std::move(total);

  json lsfe = json::object();
  add_reason(lsfe, u.lsfe_outcome);
  j["lsfe"] = std::move(lsfe);

  const CorrectedLsfe& c = u.lsfe_corrected;
  json corrected = json::object();
  add_reason(corrected, c.outcome);
  if (c.outcome.ok) {
    corrected["white_gain"] = c.white_gain;
    corrected["upper_bound_only"] = {
        {"x", c.upper_bound_only[0]}, {"y", c.upper_bound_only[1]}, {"z", c.upper_bound_only[2]}};
  }
  j["lsfe_corrected"] = std::move(corrected);

  j["sky_rate_deg_s"] = u.sky_rate_deg_s ? json(*u.sky_rate_deg_s) : json(nullptr);
  j["stars"] = stars_json(u.stars);
  const UnitHealth& h = u.health;
  j["health"] = {{"valid_share", h.valid_share ? json(*h.valid_share) : json(nullptr)},
                 {"mount_temp_c", h.mount_temp_min_c ? json{{"min", *h.mount_temp_min_c},
                                                            {"max", *h.mount_temp_max_c},
                                                            {"samples", h.temperature_samples}}
                                                     : json(nullptr)},
                 {"longest_gap_s", h.longest_gap_s},
                 {"longest_gap_from", format_iso8601(h.longest_gap_from)}};
  return j;
}

json temperature_json(const TemperatureCorrelation& t) {
  json j = {{"r", figure(t.outcome, t.r)}, {"samples", t.samples}};
  add_reason(j, t.outcome);
  return j;
}

json angle_json(const AngleResult& a, const IntervalResult& r) {
  const Outcome& o = a.outcome;
  const Outcome raw = both(o, a.raw);
  json j = {
      {"samples_from",
       a.source == PairSource::kDualPackets ? "dual-unit packets" : "unit A's 2 s series"},
      {"samples", a.samples},
      {"input", a.input},
      {"excluded", {{"invalid_flag", a.invalid}, {"bad_quaternion", a.bad_quaternion}}},
      {"mean_deg", figure(raw, a.mean_deg)},
      {"bias_arcsec", figure(raw, a.bias_arcsec)},
      {"omega_deg_s", figure(o, a.omega_deg_s)},
      {"omega_source", o.ok ? json(a.omega_source) : json(nullptr)},
      {"dt_rms_s", figure(raw, a.dt_rms_s)},
      {"dt_max_s", figure(raw, a.dt_max_s)},
      {"e_rms", figure(raw, a.e_rms_arcsec)},
      {"e_max", figure(raw, a.e_max_arcsec)},
      {"paper",
       {{"combined", figure(raw, a.paper.combined)}, {"per_unit", figure(raw, a.paper.per_unit)}}}};
  add_reason(j, o);
  if (o.ok && !raw.ok) j["raw_reason"] = raw.reason;

  const AlignedAngle& al = a.aligned;
  const Outcome aligned_ok = both(o, al.outcome);
  json aligned = {{"samples", al.samples},
                  {"left_out", al.left_out},
                  {"method", o.ok ? json(al.method) : json(nullptr)},
                  {"per_unit", figure(aligned_ok, al.per_unit)},
                  {"mean_deg", figure(aligned_ok, al.mean_deg)},
                  {"bias_arcsec", figure(aligned_ok, al.bias_arcsec)}};
  add_reason(aligned, aligned_ok);
  j["aligned"] = std::move(aligned);

  // METHODS §4 step 7: the fit of the aligned α where it exists, the raw fit beside it.
  const Outcome fit_ok = both(o, a.orbit.outcome);
  if (!fit_ok.ok) j["orbit_amplitude_reason"] = fit_ok.reason;
  j["orbit_amplitude_of"] = o.ok ? json(a.orbit_from_aligned ? "aligned" : "raw") : json(nullptr);
  // Whether the term is there at all (docs/methods.md "Uncertainty").
  j["orbit_amplitude_p"] = figure(fit_ok, a.orbit.p_value);
  j["orbit_amplitude_detected"] = fit_ok.ok ? json(a.orbit.detected) : json(nullptr);
  const Outcome raw_fit_ok = both(o, a.orbit_raw.outcome);
  j["orbit_amplitude_raw_arcsec"] = figure(raw_fit_ok, a.orbit_raw.amplitude_arcsec);
  if (!raw_fit_ok.ok) j["orbit_amplitude_raw_reason"] = raw_fit_ok.reason;

  TemperatureCorrelation ca = a.temperature_a, cb = a.temperature_b;
  ca.outcome = both(o, ca.outcome);
  cb.outcome = both(o, cb.outcome);
  j["temperature_correlation"] = json::object();
  if (!r.unit_a.empty() && !r.unit_b.empty()) {
    j["temperature_correlation"] = {{r.unit_a, temperature_json(ca)},
                                    {r.unit_b, temperature_json(cb)}};
  }
  return j;
}

// METHODS §7: null with a reason beside it where there is no pair or too little data.
void add_relative(json& j, const IntervalResult& r) {
  const RelativeResult& rel = r.relative;
  if (!rel.outcome.ok) {
    j["relative"] = nullptr;
    j["relative_reason"] = rel.outcome.reason;
    return;
  }
  json o = {{"frame", r.unit_a},
            {"samples", rel.samples},
            {"runs", rel.runs},
            {"mounting_deg", rel.mounting_deg},
            {"white_3sigma", axes(rel.band, rel.white_3sigma)},
            {"low_3sigma", axes(rel.band, rel.low_3sigma)}};
  if (rel.band.ok) {
    o["psd"] = {{"frequency_hz", rel.psd.frequency_hz},
                {"x", rel.psd.x},
                {"y", rel.psd.y},
                {"z", rel.psd.z},
                {"segments", rel.psd.segments}};
  } else {
    o["psd"] = nullptr;
    o["band_reason"] = rel.band.reason;
  }
  const PerUnitSplit& s = rel.per_unit;
  if (s.outcome.ok) {
    o["per_unit"] = {
        {"ratio", s.ratio},
        {"assumption", "cross-boresight error powers in the ratio of the units' white noise"}};
    // The axes where the model gives a negative variance: null there, and named.
    json unfit = json::array();
    for (std::size_t i = 0; i < 6; ++i) {
      if (s.negative[i])
        unfit.push_back((i < 3 ? r.unit_a : r.unit_b) + " " + std::string(1, "xyz"[i % 3]));
    }
    if (!unfit.empty()) {
      o["per_unit_unfit"] = unfit;
      o["per_unit_unfit_reason"] =
          "the split's model gives a negative variance there: the units' errors are not "
          "independent per axis (correlated x and y), so that axis has no figure";
    }
  } else {
    o["per_unit"] = nullptr;
    o["per_unit_reason"] = s.outcome.reason;
  }
  j["relative"] = std::move(o);
}

// Sets `pointer` in `j` to the figure, null where it was not made; nothing where an
// enclosing object is null (a method that made nothing, such as no relative attitude,
// holds no figures).
void put(json& j, const std::string& pointer, std::optional<double> value) {
  const json::json_pointer at(pointer);
  for (json::json_pointer up = at.parent_pointer(); !up.empty(); up = up.parent_pointer()) {
    if (j.contains(up) && j.at(up).is_null()) return;
  }
  j[at] = value ? json(*value) : json(nullptr);
}

// Sets `pointer` to a figure's 95 % interval, null where it has none, as put does.
void put(json& j, const std::string& pointer, const std::optional<Bounds>& bounds) {
  const json::json_pointer at(pointer);
  for (json::json_pointer up = at.parent_pointer(); !up.empty(); up = up.parent_pointer()) {
    if (j.contains(up) && j.at(up).is_null()) return;
  }
  j[at] = bounds ? json{{"lower", bounds->lower},
                        {"upper", bounds->upper},
                        {"effective_samples", bounds->effective_samples}}
                 : json(nullptr);
}

// Every figure of the catalogue at its place, with its interval where it has one: for
// each listed unit, for the pair's two units, or once for the pair; on each axis or as
// one value.
void put_figures(json& j, const IntervalResult& r, const std::vector<std::string>& units) {
  auto listed = [&units](const std::string& name) {
    return units.empty() || std::find(units.begin(), units.end(), name) != units.end();
  };
  for (const Figure& f : figures()) {
    std::vector<std::string> of;
    if (f.scope == FigureScope::kUnit) {
      for (const UnitResult& u : r.units) {
        if (listed(u.name)) of.push_back(u.name);
      }
    } else if (f.scope == FigureScope::kUnitOfPair) {
      for (const std::string& name : {r.unit_a, r.unit_b}) {
        if (!name.empty()) of.push_back(name);
      }
    } else {
      of.emplace_back();
    }
    for (const std::string& unit : of) {
      for (const std::string_view axis : figure_axes(f)) {
        put(j, figure_pointer(f, unit, axis), f.value(r, unit, axis));
        if (!f.interval_pointer.empty())
          put(j, interval_pointer(f, unit, axis), f.bounds(r, unit, axis));
      }
    }
  }
}

json parameters_json(const MethodOptions& m) {
  return {{"series",
           {{"nominal_period_s", m.series.nominal_period_s},
            {"gap_factor", m.series.gap_factor},
            {"norm_tolerance", m.series.norm_tolerance}}},
          {"nea",
           {{"method", "epoch differences"},
            {"grid_period_s", m.nea.grid_period_s},
            {"min_segment_samples", m.nea.min_samples},
            {"resample", m.nea.resample ? "natural cubic spline" : "none"}}},
          {"total",
           {{"method", "sliding polynomial window"},
            {"window", m.total.window},
            {"degree", m.total.degree},
            {"fit", "least squares in a Legendre basis of normalised time"}}},
          {"angle",
           {{"nominal_deg", m.angle.nominal_angle_deg},
            {"default_sky_rate_deg_s", m.angle.default_sky_rate_deg_s},
            {"aligned_min_segment", m.angle.aligned_min_segment}}},
          {"relative",
           {{"method", "relative attitude of the pair (METHODS 7)"},
            {"gap_factor", 5.0},
            {"min_segment_samples", m.relative.min_segment},
            {"psd", "Welch, periodic Hann, 256 points overlapping by 128, density"},
            {"white_from_hz", m.relative.white_from_hz}}},
          {"sigma", "3 x sample standard deviation (N - 1)"},
          {"units", "arcsec unless the key says otherwise"}};
}

}  // namespace

json interval_json(const IntervalResult& result, const std::vector<std::string>& units) {
  json j;
  j["interval"] = {{"from", format_iso8601(result.from)}, {"to", format_iso8601(result.to)}};
  json unit_map = json::object();
  for (const UnitResult& u : result.units) {
    if (!units.empty() && std::find(units.begin(), units.end(), u.name) == units.end()) continue;
    unit_map[u.name] = unit_json(u);
  }
  j["units"] = std::move(unit_map);
  j["angle"] = angle_json(result.angle, result);
  add_relative(j, result);
  put_figures(j, result, units);
  j["parameters"] = parameters_json(result.options);
  return j;
}

json interval_json(const IntervalResult& result) { return interval_json(result, {}); }

json coverage_json(const analysis::IntervalCoverage& c) {
  auto series = [](const analysis::SeriesCoverage& s) {
    return json{{"expected", s.expected},
                {"received", s.received},
                {"usable", s.usable},
                {"share", s.share},
                {"longest_gap_s", s.longest_gap_s},
                {"longest_gap_from", format_iso8601(s.longest_gap_from)}};
  };
  json units = json::object();
  for (const analysis::SeriesCoverage& u : c.units) units[u.name] = series(u);
  json shortfalls = json::array();
  for (const std::string& s : c.shortfalls) shortfalls.push_back(s);
  return {{"complete", c.complete()},
          {"units", std::move(units)},
          {"dual", c.dual ? series(*c.dual) : json(nullptr)},
          {"shortfalls", std::move(shortfalls)}};
}

const json* find_path(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
  }
  return at;
}

std::optional<double> number_at(const json& j, std::initializer_list<const char*> path) {
  const json* at = find_path(j, path);
  if (at == nullptr || !at->is_number()) return std::nullopt;
  const double v = at->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::optional<double> figure_at(const json& result, const Figure& figure, const std::string& unit,
                                const std::string& axis) {
  const json::json_pointer at(figure_pointer(figure, unit, axis));
  if (!result.contains(at)) return std::nullopt;
  const json& v = result.at(at);
  if (!v.is_number()) return std::nullopt;
  const double d = v.get<double>();
  return std::isfinite(d) ? std::optional<double>(d) : std::nullopt;
}

std::optional<Bounds> interval_at(const json& result, const Figure& figure, const std::string& unit,
                                  const std::string& axis) {
  if (figure.interval_pointer.empty()) return std::nullopt;
  const json::json_pointer at(interval_pointer(figure, unit, axis));
  if (!result.contains(at) || !result.at(at).is_object()) return std::nullopt;
  const json& v = result.at(at);
  const auto finite = [&v](const char* key) -> std::optional<double> {
    const auto it = v.find(key);
    if (it == v.end() || !it->is_number()) return std::nullopt;
    const double d = it->get<double>();
    return std::isfinite(d) ? std::optional<double>(d) : std::nullopt;
  };
  const auto lower = finite("lower"), upper = finite("upper"), n = finite("effective_samples");
  if (!lower || !upper || !n) return std::nullopt;
  return Bounds{*lower, *upper, *n};
}

}  // namespace staracc::report
