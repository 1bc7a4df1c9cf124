// SPDX-License-Identifier: Apache-2.0
#include <cstdio>

#include "staracc/csv/samples_csv.hpp"

namespace staracc::csv {
namespace {

// %.17g: the shortest form that always reads back as the same double.
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string quat(const attitude::Quaternion& q) {
  return num(q.q0) + "," + num(q.q1) + "," + num(q.q2) + "," + num(q.q3);
}

}  // namespace

void write_samples(std::ostream& out, const std::vector<analysis::UnitInput>& units) {
  // A row holds one attitude sample and the auxiliary sample of the same read, so the
  // optional columns are written only when every unit has one of each per read (as
  // the simulator and the decoder give).
  bool with_aux = true;
  for (const analysis::UnitInput& u : units)
    with_aux = with_aux && u.aux.size() == u.attitude.size();
  out << "unit,time,q0,q1,q2,q3,valid,mode";
  out << (with_aux ? ",detected,guide,attitude_stars,mount_temp_c\n" : "\n");
  for (const analysis::UnitInput& u : units) {
    for (std::size_t i = 0; i < u.attitude.size(); ++i) {
      const telemetry::AttitudeSample& s = u.attitude[i];
      out << u.name << ',' << num(s.time) << ',' << quat(s.q) << ',' << (s.valid ? 1 : 0) << ','
          << static_cast<int>(s.mode);
      if (with_aux) {
        const telemetry::AuxSample& a = u.aux[i];
        const telemetry::StarCounts c = a.stars.value_or(telemetry::StarCounts{});
        out << ',' << c.detected << ',' << c.guide << ',' << c.attitude << ','
            << num(a.mount_temp_c.value_or(0.0));
      }
      out << '\n';
    }
  }
}

void write_dual(std::ostream& out, const std::vector<telemetry::DualSample>& dual) {
  out << "time,orbit,arg_lat_deg,time_a,qa0,qa1,qa2,qa3,valid_a,time_b,qb0,qb1,qb2,qb3,valid_b\n";
  for (const telemetry::DualSample& d : dual) {
    out << num(d.time) << ',' << d.orbit << ',' << num(d.arg_lat_deg) << ',' << num(d.time_a) << ','
        << quat(d.q_a) << ',' << (d.valid_a ? 1 : 0) << ',' << num(d.time_b) << ',' << quat(d.q_b)
        << ',' << (d.valid_b ? 1 : 0) << '\n';
  }
}

}  // namespace staracc::csv
