// SPDX-License-Identifier: Apache-2.0
#pragma once
// The inter-boresight (optical axis included) angle of the two units, from the OBC
// dual-unit samples, or formed from unit A's 2 s series where a mission has none
// (METHODS §4, paper §2.4).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/uncertainty.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::analysis {

struct AngleOptions {
  double nominal_angle_deg = 25.91;      // ICD §5
  double default_sky_rate_deg_s = 0.06;  // ICD §5, used when no 2 s series exists
  std::size_t aligned_min_segment = 4;   // unit B segment length for the aligned spline
  double norm_tolerance = 1e-3;
  double temperature_match_s = 2.0;  // an aux sample within this of the OBC time
  double slerp_max_gap_s = 24.0;     // 1.5 dual-sample periods: wider is a gap, no SLERP
  // METHODS §4, first paragraph: a two-unit mission without dual-unit packets forms one
  // sample per prepared sample of unit A, and only the aligned figures apply.
  bool form_from_series = false;
  // The argument of latitude of a formed sample, counted from an ascending node over
  // the orbit period (METHODS §5's clock). The orbit term's amplitude depends on the
  // period only, not on the node.
  double orbit_period_s = 5700;
  double node_unix = 0;
};

// The paper's correction: the rms misalignment subtracted from the 3σ (METHODS §4.5).
struct PaperCorrection {
  double combined = 0;  // angle_3sigma_arcsec − e_rms_arcsec, arcsec
  double per_unit = 0;  // combined / √2
};

// The misalignment removed instead of subtracted (METHODS §4.6).
struct AlignedAngle {
  Outcome outcome;
  std::string method;  // "spline" (unit B's 2 s series) or "slerp" (dual samples)
  std::size_t samples = 0;
  std::size_t left_out = 0;        // t_A in no segment of unit B
  double angle_3sigma_arcsec = 0;  // arcsec
  Bounds angle_3sigma_bounds;      // its 95 % interval
  double per_unit = 0;             // angle_3sigma_arcsec / √2
  double mean_deg = 0;
  double bias_arcsec = 0;  // mean − nominal
};

struct TemperatureCorrelation {
  Outcome outcome;
  double r = 0;  // Pearson correlation of α with the unit's mounting temperature
  std::size_t samples = 0;
};

// The orbit-period term α = a + b cos u + c sin u over the argument of latitude u
// (METHODS §4 step 7).
struct OrbitTerm {
  Outcome outcome;
  double amplitude_arcsec = 0;  // √(b² + c²)
  // Whether (b, c) differ from 0: the Wald test on them, χ² of 2 degrees of freedom,
  // with their covariance from the fit's residuals inflated by N over the residuals'
  // mean_effective_samples (docs/methods.md "Uncertainty"). Detected below 0.05.
  double p_value = 1;
  bool detected = false;
  Bounds bounds;  // the amplitude's 95 % interval, A ± 1.96 σ_A, at least 0
};

// The angle of each sample over the interval, for plotting (paper Fig. 4): the raw α
// of the pair as sampled and the aligned α of step 6, both as α − nominal in
// arcseconds, NaN where a sample has none (a formed sample has no raw α; one whose
// t_A lies in no segment of unit B has no aligned α).
struct AnglePoints {
  std::vector<double> time;  // the OBC time; t_A for a formed sample
  std::vector<double> arg_lat_deg;
  std::vector<double> raw_arcsec, aligned_arcsec;
};

// Where the pair's samples come from.
enum class PairSource : std::uint8_t {
  kDualPackets,  // the OBC's dual-unit samples
  kUnitASeries,  // formed from unit A's prepared 2 s series (METHODS §4, first paragraph)
};

struct AngleResult {
  Outcome outcome;  // the angle as a whole
  PairSource source = PairSource::kDualPackets;
  std::size_t input = 0;
  std::size_t samples = 0;  // both valid flags 1 and both quaternions usable
  std::size_t invalid = 0;  // a valid flag 0
  std::size_t bad_quaternion = 0;
  // The raw figures, from the pair as sampled: mean_deg to paper. Formed samples have
  // none (unit B is interpolated to t_A, so there is no misalignment to measure).
  Outcome raw;
  double mean_deg = 0;
  double bias_arcsec = 0;                     // mean − nominal
  double angle_3sigma_arcsec = 0;             // arcsec
  Bounds angle_3sigma_bounds;                 // its 95 % interval
  double omega_deg_s = 0;                     // boresight sky rate ω
  std::string omega_source;                   // "measured" or "mission constant"
  double dt_rms_s = 0, dt_max_s = 0;          // exposure misalignment Δt = t_B − t_A
  double e_rms_arcsec = 0, e_max_arcsec = 0;  // ω·rms(Δt), ω·max|Δt|, arcsec
  PaperCorrection paper;
  AlignedAngle aligned;
  // Step 7: of the aligned α wherever it exists, else of the raw α (orbit_from_aligned
  // says which); the raw fit beside it. The temperature correlation is of the same α as
  // `orbit`.
  OrbitTerm orbit, orbit_raw;
  bool orbit_from_aligned = false;
  TemperatureCorrelation temperature_a, temperature_b;
  AnglePoints points;
};

// The attitude error of an exposure misalignment dt at sky rate ω: ω·dt in arcseconds
// (METHODS §4 step 4).
double misalignment_arcsec(double omega_deg_s, double dt_s);

// The paper's correction of a 3σ by the rms misalignment e_rms_arcsec (METHODS §4 step 5).
PaperCorrection paper_correction(double angle_3sigma_arcsec, double e_rms_arcsec);

// The boresight sky rate of one prepared series, rad/s: the angles between consecutive
// boresights within segments over the segments' durations (METHODS §4 step 4).
std::optional<double> boresight_sky_rate(const PreparedSeries& series);

struct AngleInputs {
  std::span<const telemetry::DualSample> dual;  // unused when options.form_from_series
  const PreparedSeries* series_a = nullptr;     // unit A's 2 s series, if any
  const PreparedSeries* series_b = nullptr;     // unit B's, used for the aligned angle
  std::span<const telemetry::AuxSample> aux_a;  // mounting temperatures
  std::span<const telemetry::AuxSample> aux_b;
};

AngleResult inter_boresight_angle(const AngleInputs& inputs, const AngleOptions& options = {});

}  // namespace staracc::analysis
