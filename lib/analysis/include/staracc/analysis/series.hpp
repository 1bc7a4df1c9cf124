// SPDX-License-Identifier: Apache-2.0
#pragma once
// Preparation of one unit's 2 s attitude series for any method (METHODS §1): the
// samples a method may use, split into segments at gaps.

#include <bitset>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "staracc/telemetry/samples.hpp"

namespace staracc::analysis {

struct SeriesOptions {
  double nominal_period_s = 2.0;  // ICD §4.1
  // The mode values that mean tracking, from the mission dictionary's tracking rule
  // (PuJiang-1: 2, ICD §4.1; a tracker with no mode field: all).
  std::bitset<256> tracking_modes = std::bitset<256>().set(2);
  double gap_factor = 1.5;       // a gap longer than 1.5 × period splits the series
  double norm_tolerance = 1e-3;  // |q| must be within 1 ± this
};

// A run of samples with no gap: times strictly increasing, quaternions normalised and
// sign-continuous. No method interpolates or fits across two segments.
struct Segment {
  std::vector<double> t;
  std::vector<attitude::Quaternion> q;

  std::size_t size() const { return t.size(); }
  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

// Why samples were left out of the prepared series; each sample counts once, under
// the first reason that applies, in this order.
struct PreparationCounts {
  std::size_t input = 0;
  std::size_t invalid_flag = 0;    // valid flag not 1
  std::size_t not_tracking = 0;    // mode not one the dictionary calls tracking
  std::size_t bad_quaternion = 0;  // q or time not finite, or |q| outside 1 ± tolerance
  std::size_t duplicate_time = 0;  // same exposure time as a sample kept before it
  std::size_t used = 0;
};

struct PreparedSeries {
  std::vector<Segment> segments;
  PreparationCounts counts;

  std::size_t sample_count() const;
};

// Filters, normalises, sorts by exposure time, drops exact duplicate times, makes
// signs continuous and splits at gaps (METHODS §1).
PreparedSeries prepare_series(std::span<const telemetry::AttitudeSample> samples,
                              const SeriesOptions& options = {});

// True when |q| is finite and within 1 ± tolerance (METHODS §1).
bool is_usable_quaternion(const attitude::Quaternion& q, double tolerance);

// Why a sample is left out of a series whatever the samples around it (the first reason
// of PreparationCounts' order that applies), or none when a method may take it: the one
// rule of prepare_series and of coverage's usable samples.
enum class Exclusion : std::uint8_t { kInvalidFlag, kNotTracking, kBadQuaternion };
std::optional<Exclusion> exclusion_of(const telemetry::AttitudeSample& s,
                                      const SeriesOptions& options);

}  // namespace staracc::analysis
