// SPDX-License-Identifier: Apache-2.0
#pragma once
// Samples as CSV, for ground real-sky tests and for analysts (the paper's methods
// serve both). Two files:
//
//   samples: unit,time,q0,q1,q2,q3,valid,mode[,detected,guide,attitude_stars,mount_temp_c,
//            detector_temp_c,gray_dn]
//   dual:    time,orbit,arg_lat_deg,time_a,qa0,qa1,qa2,qa3,valid_a,time_b,qb0,qb1,qb2,qb3,valid_b
//
// The header names the columns, in any order; the optional ones may be left out
// (all of them, or any), and an optional cell may be empty (no value; the star
// counts are all three or none). Times are unix seconds or ISO 8601 UTC. Blank lines and lines
// starting with '#' are skipped. Anything else that does not parse is an error naming
// the file, line and column, never a silent skip.

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "staracc/analysis/interval.hpp"
#include "staracc/core/result.hpp"

namespace staracc::csv {

// The units in the order they first appear, each with its attitude samples and, when
// the optional columns are present, its auxiliary samples.
Result<std::vector<analysis::UnitInput>> read_samples(std::istream& in, const std::string& name);
Result<std::vector<analysis::UnitInput>> read_samples_file(const std::string& path);

Result<std::vector<telemetry::DualSample>> read_dual(std::istream& in, const std::string& name);
Result<std::vector<telemetry::DualSample>> read_dual_file(const std::string& path);

// Writes with every optional column; values print with 17 significant digits so that
// reading them back gives the same doubles.
void write_samples(std::ostream& out, const std::vector<analysis::UnitInput>& units);
void write_dual(std::ostream& out, const std::vector<telemetry::DualSample>& dual);

}  // namespace staracc::csv
