#include "staracc/link/counters_json.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace staracc::link {
namespace {

// The scalar counters by name.
template <class C, class F>
void each_scalar(C& c, F f) {
  f("bytes", c.bytes);
  f("cadus", c.cadus);
  f("sync_losses", c.sync_losses);
  f("garbage_bytes", c.garbage_bytes);
  f("truncated_cadus", c.truncated_cadus);
  f("crc_errors", c.crc_errors);
  f("wrong_spacecraft", c.wrong_spacecraft);
  f("bad_frame_header", c.bad_frame_header);
  f("idle_frames", c.idle_frames);
  f("frames", c.frames);
  f("packets", c.packets);
  f("idle_packets", c.idle_packets);
  f("unknown_apid", c.unknown_apid);
  f("bad_length", c.bad_length);
  f("reassembly_errors", c.reassembly_errors);
  f("attitude_samples", c.attitude_samples);
  f("aux_samples", c.aux_samples);
  f("orbit_angle_samples", c.orbit_angle_samples);
  f("dual_samples", c.dual_samples);
}

std::string apid_text(std::size_t apid) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%03zX", apid);
  return b;
}

}  // namespace

nlohmann::json counters_json(const LinkCounters& c) {
  nlohmann::json j = nlohmann::json::object();
  each_scalar(c, [&](const char* name, const std::uint64_t& v) { j[name] = v; });
  nlohmann::json vcs = nlohmann::json::object();
  for (std::size_t v = 0; v < c.vc.size(); ++v) {
    const VcCounters& x = c.vc[v];
    if (x.frames == 0 && x.gaps == 0) continue;
    vcs[std::to_string(v)] = {{"frames", x.frames}, {"gaps", x.gaps}, {"frames_lost", x.frames_lost},
                              {"packets_broken", x.packets_broken}};
  }
  j["vc"] = std::move(vcs);
  nlohmann::json apids = nlohmann::json::object();
  for (std::size_t a = 0; a < c.packets_by_apid.size(); ++a) {
    if (c.packets_by_apid[a] != 0) apids[apid_text(a)] = c.packets_by_apid[a];
  }
  j["packets_by_apid"] = std::move(apids);
  return j;
}

std::optional<std::string> why_no_samples(const LinkCounters& c, const MissionDictionary& mission) {
  if (c.attitude_samples + c.aux_samples + c.orbit_angle_samples + c.dual_samples > 0) return std::nullopt;
  const std::string n = std::to_string(c.bytes) + " bytes";
  if (c.cadus == 0) {
    return "not a CADU stream: no sync marker followed by a valid frame in " + n +
           (c.crc_errors > 0 ? " (" + std::to_string(c.crc_errors) + " frames failed their CRC: check the frame " +
                                   "length and randomisation in the mission dictionary)"
                             : " (is this the right mission dictionary?)");
  }
  if (c.frames == 0 && c.wrong_spacecraft > 0) {
    return "every frame of the " + std::to_string(c.cadus) + " CADUs is of another spacecraft than the " +
           "mission dictionary's spacecraft_id " + std::to_string(mission.spacecraft_id) +
           ": is this the right mission dictionary?";
  }
  if (c.frames == 0) return std::to_string(c.cadus) + " CADUs but no frame of the mission with data (only idle or bad headers)";
  return std::to_string(c.frames) + " frames and " + std::to_string(c.packets) + " known packets (" +
         std::to_string(c.unknown_apid) + " of unknown APIDs, " + std::to_string(c.bad_length) +
         " of the wrong length) but no sample: check the packets' APIDs and lengths in the mission dictionary";
}

}  // namespace staracc::link
