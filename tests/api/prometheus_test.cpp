// SPDX-License-Identifier: Apache-2.0
// The exposition writer (api/prometheus.hpp): escaping and numbers as Prometheus reads
// them. The whole /metrics is checked by promtool in tests/integration.

#include "staracc/api/prometheus.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace staracc::api {
namespace {

TEST(Exposition, EscapesLabelValuesAndHelpAndWritesNumbersExactly) {
  Exposition out;
  out.family("staracc_x", "gauge", "Help with a \\ and a\nnewline.")
      .sample("staracc_x", {{"link", "tcp \"a\"\\b\nc"}, {"vc", "0"}}, 3)
      .sample("staracc_x", 0.1)
      .sample("staracc_x", std::numeric_limits<double>::quiet_NaN())
      .sample("staracc_x", -std::numeric_limits<double>::infinity())
      .sample("staracc_x", 1.0e17);
  EXPECT_EQ(out.text(),
            "# HELP staracc_x Help with a \\\\ and a\\nnewline.\n"
            "# TYPE staracc_x gauge\n"
            "staracc_x{link=\"tcp \\\"a\\\"\\\\b\\nc\",vc=\"0\"} 3\n"
            "staracc_x 0.1\n"
            "staracc_x NaN\n"
            "staracc_x -Inf\n"
            "staracc_x 1e+17\n");
}

}  // namespace
}  // namespace staracc::api
