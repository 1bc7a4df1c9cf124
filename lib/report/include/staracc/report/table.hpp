// SPDX-License-Identifier: Apache-2.0
#pragma once
// The result of an interval analysis as a readable per-axis table for a terminal.

#include <string>
#include <vector>

#include "staracc/analysis/interval.hpp"

namespace staracc::report {

// Only the named units (all when `units` is empty), then the inter-boresight angle.
std::string interval_table(const analysis::IntervalResult& result,
                           const std::vector<std::string>& units = {});

}  // namespace staracc::report
