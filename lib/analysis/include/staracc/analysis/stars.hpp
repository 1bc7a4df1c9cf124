// SPDX-License-Identifier: Apache-2.0
#pragma once
// Star-count statistics and NEA per attitude-star-count bin (METHODS §6, paper §3.2).

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/nea.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::analysis {

struct CountStats {
  double mean = 0;
  int min = 0, max = 0;
};

struct StarBin {
  int low = 0, high = 0;    // attitude stars, inclusive; high = 0 means "and more"
  std::size_t samples = 0;  // epoch differences in the bin
  double mean_stars = 0;
  Outcome outcome;
  Axes nea;  // 3σ, arcsec
};

struct StarStatistics {
  Outcome outcome;
  std::size_t samples = 0;  // aux samples with star counts
  CountStats detected, guide, attitude;
  double detection_ratio_mean = 0;      // mean of detected / guide (guide > 0)
  double share_ratio_at_least_070 = 0;  // the paper's condition for whole-orbit accuracy
  std::vector<StarBin> bins;            // 3–5, 6–8, 9–11, 12–14, 15+
  Outcome fit;
  Axes k;  // nea(N) = k / √N per axis, arcsec·√stars
};

struct StarOptions {
  double match_s = 1.0;              // an aux sample within this of t_k gives its count
  std::size_t min_bin_samples = 10;  // a bin needs this many epoch differences
};

// `aux` in any order; `increments` from nea_increments of the same unit and interval.
StarStatistics star_statistics(std::span<const telemetry::AuxSample> aux,
                               std::span<const AxisSample> increments,
                               const StarOptions& options = {});

}  // namespace staracc::analysis
