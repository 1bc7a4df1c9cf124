// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/stars.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace staracc::analysis {
namespace {

struct BinEdges {
  int low, high;  // high = 0: open above
};
constexpr std::array<BinEdges, 5> kBins{{{3, 5}, {6, 8}, {9, 11}, {12, 14}, {15, 0}}};

int bin_of(int stars) {
  for (std::size_t b = 0; b < kBins.size(); ++b) {
    if (stars >= kBins[b].low && (kBins[b].high == 0 || stars <= kBins[b].high)) {
      return static_cast<int>(b);
    }
  }
  return -1;  // fewer than 3: no attitude solution worth binning
}

CountStats count_stats(const std::vector<int>& v) {
  CountStats s;
  double sum = 0;
  s.min = std::numeric_limits<int>::max();
  s.max = std::numeric_limits<int>::min();
  for (int x : v) {
    sum += x;
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
  }
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

using TimedCounts = std::vector<std::pair<double, telemetry::StarCounts>>;

// The aux samples' star counts in time order.
TimedCounts counts_in_time_order(std::span<const telemetry::AuxSample> aux) {
  TimedCounts counts;
  for (const telemetry::AuxSample& a : aux) {
    if (a.stars) counts.emplace_back(a.time, *a.stars);
  }
  const auto by_time = [](const auto& l, const auto& r) { return l.first < r.first; };
  if (!std::is_sorted(counts.begin(), counts.end(), by_time)) {
    std::stable_sort(counts.begin(), counts.end(), by_time);
  }
  return counts;
}

// The statistics of the counts themselves: detected, guide and attitude stars, and
// the detection ratio (detected / guide).
void summarise_counts(const TimedCounts& counts, StarStatistics& st) {
  std::vector<int> detected, guide, att;
  double ratio_sum = 0;
  std::size_t ratio_n = 0, ratio_good = 0;
  for (const auto& [t, c] : counts) {
    detected.push_back(c.detected);
    guide.push_back(c.guide);
    att.push_back(c.attitude);
    if (c.guide > 0) {
      const double ratio = static_cast<double>(c.detected) / c.guide;
      ratio_sum += ratio;
      ++ratio_n;
      if (ratio >= 0.70) ++ratio_good;
    }
  }
  st.detected = count_stats(detected);
  st.guide = count_stats(guide);
  st.attitude = count_stats(att);
  if (ratio_n > 0) {
    st.detection_ratio_mean = ratio_sum / static_cast<double>(ratio_n);
    st.share_ratio_at_least_070 = static_cast<double>(ratio_good) / static_cast<double>(ratio_n);
  }
}

// The epoch differences of each bin, and the sum of their attitude-star counts.
struct BinnedIncrements {
  std::array<std::vector<AxisSample>, kBins.size()> increments;
  std::array<double, kBins.size()> star_sum{};
};

// Each epoch difference takes the attitude-star count of the aux sample nearest t_k.
// Increments come in time order within a segment, so the search walks forward from
// the last match and only restarts when time goes back (a new segment or unit).
BinnedIncrements bin_increments(const TimedCounts& counts, std::span<const AxisSample> increments,
                                double match_s) {
  BinnedIncrements out;
  std::size_t j = 0;
  double last_time = -std::numeric_limits<double>::infinity();
  for (const AxisSample& inc : increments) {
    if (inc.time < last_time) j = 0;
    last_time = inc.time;
    while (j + 1 < counts.size() && counts[j + 1].first <= inc.time) ++j;
    // counts[j] is the last at or before t_k (or the first of all); counts[j + 1] after.
    std::size_t best = j;
    if (j + 1 < counts.size() &&
        std::abs(counts[j + 1].first - inc.time) < std::abs(counts[j].first - inc.time)) {
      best = j + 1;
    }
    if (std::abs(counts[best].first - inc.time) > match_s) continue;
    const int stars = counts[best].second.attitude;
    const int b = bin_of(stars);
    if (b < 0) continue;
    out.increments[static_cast<std::size_t>(b)].push_back(inc);
    out.star_sum[static_cast<std::size_t>(b)] += stars;
  }
  return out;
}

// Each bin's NEA, and nea(N) = k/√N fitted by weighted least squares over the bins by
// their sample counts: k = Σ w·y/√N / Σ w/N.
void fit_bins(const BinnedIncrements& binned, const StarOptions& options, StarStatistics& st) {
  Axes num;
  double den = 0;
  std::size_t bins_fitted = 0;
  for (std::size_t b = 0; b < kBins.size(); ++b) {
    StarBin& bin = st.bins[b];
    bin.samples = binned.increments[b].size();
    if (bin.samples < options.min_bin_samples) {
      bin.outcome.reason = "insufficient data: " + std::to_string(bin.samples) +
                           " epoch differences (needs " + std::to_string(options.min_bin_samples) +
                           ")";
      continue;
    }
    bin.mean_stars = binned.star_sum[b] / static_cast<double>(bin.samples);
    // The increments were made DC-free per segment before binning (METHODS §2 step 5).
    const NeaResult nea = nea_from_increments(binned.increments[b], Coverage{});
    bin.nea = nea.nea;
    bin.outcome.ok = true;
    const double w = static_cast<double>(bin.samples);
    const double inv_sqrt_n = 1.0 / std::sqrt(bin.mean_stars);
    num.x += w * bin.nea.x * inv_sqrt_n;
    num.y += w * bin.nea.y * inv_sqrt_n;
    num.z += w * bin.nea.z * inv_sqrt_n;
    den += w / bin.mean_stars;
    ++bins_fitted;
  }
  if (bins_fitted == 0) {
    st.fit.reason = "insufficient data: no star-count bin has enough epoch differences";
  } else {
    st.k = {num.x / den, num.y / den, num.z / den};
    st.fit.ok = true;
  }
}

}  // namespace

// METHODS §6.
StarStatistics star_statistics(std::span<const telemetry::AuxSample> aux,
                               std::span<const AxisSample> increments, const StarOptions& options) {
  StarStatistics st;
  const TimedCounts counts = counts_in_time_order(aux);
  st.samples = counts.size();
  for (const auto& range : kBins) {
    StarBin bin;
    bin.low = range.low;
    bin.high = range.high;
    st.bins.push_back(bin);
  }
  if (counts.empty()) {
    st.outcome.reason = "insufficient data: no star counts in the interval";
    st.fit.reason = st.outcome.reason;
    for (StarBin& bin : st.bins) bin.outcome.reason = st.outcome.reason;
    return st;
  }
  summarise_counts(counts, st);
  st.outcome.ok = true;
  fit_bins(bin_increments(counts, increments, options.match_s), options, st);
  return st;
}

}  // namespace staracc::analysis
