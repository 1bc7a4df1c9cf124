// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/counters_json.hpp"

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "staracc/core/time.hpp"

namespace staracc::link {

// The dictionary's types, read on every line below.
using mission::MissionDictionary;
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
  f("rs_codeblocks", c.rs_codeblocks);
  f("rs_corrected_symbols", c.rs_corrected_symbols);
  f("rs_uncorrectable", c.rs_uncorrectable);
  f("wrong_spacecraft", c.wrong_spacecraft);
  f("bad_frame_header", c.bad_frame_header);
  f("idle_frames", c.idle_frames);
  f("frames", c.frames);
  f("packets", c.packets);
  f("idle_packets", c.idle_packets);
  f("unknown_apid", c.unknown_apid);
  f("bad_length", c.bad_length);
  f("reassembly_errors", c.reassembly_errors);
  f("sequence_gaps", c.sequence_gaps);
  f("packets_missing", c.packets_missing);
  f("bad_packet_headers", c.bad_packet_headers);
  f("truncated_packets", c.truncated_packets);
  f("before_launch", c.before_launch);
  f("in_future", c.in_future);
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

namespace {

// What each link counter counts, for its HELP line; the names are counters_json's.
constexpr std::pair<std::string_view, std::string_view> kCounterHelp[] = {
    {"bytes", "Bytes received."},
    {"cadus", "CADUs: sync markers followed by a whole frame."},
    {"sync_losses", "Places where a sync marker was expected and none was found."},
    {"garbage_bytes", "Bytes skipped while searching for a sync marker."},
    {"truncated_cadus", "CADUs cut short by the next marker or the end of the data."},
    {"crc_errors", "Frames whose frame error control field did not match."},
    {"rs_codeblocks", "Reed-Solomon codeblocks decoded."},
    {"rs_corrected_symbols", "Symbols the Reed-Solomon decoder corrected."},
    {"rs_uncorrectable", "Reed-Solomon codeblocks beyond correction (their frames dropped)."},
    {"wrong_spacecraft", "Frames of another spacecraft."},
    {"bad_frame_header", "Frames of the wrong version or with a secondary header."},
    {"idle_frames", "Idle frames."},
    {"frames", "Good frames of this spacecraft."},
    {"packets", "Packets of the mission's APIDs decoded."},
    {"idle_packets", "Idle packets."},
    {"unknown_apid", "Packets of APIDs the mission dictionary does not describe."},
    {"bad_length", "Packets whose data length is not their layout's."},
    {"reassembly_errors",
     "Packets that did not end where the next frame's first header pointer says."},
    {"sequence_gaps", "Jumps in a known APID's packet sequence count."},
    {"packets_missing", "Packets missing in those jumps."},
    {"bad_packet_headers", "Level-0 input: bytes that are no packet header."},
    {"truncated_packets", "Level-0 input: packets cut short by the end of the data."},
    {"before_launch", "Samples not stored: dated before the mission's launch."},
    {"in_future", "Samples not stored: dated later than the clock allows (future_margin_s)."},
    {"attitude_samples", "Attitude samples decoded."},
    {"aux_samples", "Auxiliary samples (star counts, temperatures) decoded."},
    {"orbit_angle_samples", "Orbit-frame angle samples decoded."},
    {"dual_samples", "Samples of both units taken together by the on-board computer decoded."},
};

}  // namespace

std::string_view counter_help(std::string_view name) {
  for (const auto& [n, help] : kCounterHelp) {
    if (n == name) return help;
  }
  return {};
}

nlohmann::json counters_json(const LinkCounters& c) {
  nlohmann::json j = nlohmann::json::object();
  each_scalar(c, [&](const char* name, const std::uint64_t& v) { j[name] = v; });
  nlohmann::json vcs = nlohmann::json::object();
  for (std::size_t v = 0; v < c.vc.size(); ++v) {
    const VcCounters& x = c.vc[v];
    if (x.frames == 0 && x.gaps == 0) continue;
    vcs[std::to_string(v)] = {{"frames", x.frames},
                              {"gaps", x.gaps},
                              {"frames_lost", x.frames_lost},
                              {"packets_broken", x.packets_broken}};
  }
  j["vc"] = std::move(vcs);
  nlohmann::json apids = nlohmann::json::object();
  for (std::size_t a = 0; a < c.packets_by_apid.size(); ++a) {
    if (c.packets_by_apid[a] != 0) apids[apid_text(a)] = c.packets_by_apid[a];
  }
  j["packets_by_apid"] = std::move(apids);
  nlohmann::json gaps = nlohmann::json::object();
  for (std::size_t a = 0; a < c.sequence_gaps_by_apid.size(); ++a) {
    if (c.sequence_gaps_by_apid[a] != 0) gaps[apid_text(a)] = c.sequence_gaps_by_apid[a];
  }
  j["sequence_gaps_by_apid"] = std::move(gaps);
  return j;
}

std::vector<std::pair<std::string_view, std::uint64_t>> scalar_counters(const LinkCounters& c) {
  std::vector<std::pair<std::string_view, std::uint64_t>> out;
  each_scalar(c, [&](const char* name, const std::uint64_t& v) { out.emplace_back(name, v); });
  return out;
}

LinkCounters counters_from_json(const nlohmann::json& j) {
  LinkCounters c;
  if (!j.is_object()) return c;
  auto get = [](const nlohmann::json& o, const char* key) -> std::uint64_t {
    const auto it = o.find(key);
    return it != o.end() && it->is_number_unsigned() ? it->get<std::uint64_t>() : 0;
  };
  each_scalar(c, [&](const char* name, std::uint64_t& v) { v = get(j, name); });
  if (const auto vcs = j.find("vc"); vcs != j.end() && vcs->is_object()) {
    for (const auto& [k, x] : vcs->items()) {
      const unsigned long v = std::strtoul(k.c_str(), nullptr, 10);
      if (v >= c.vc.size() || !x.is_object()) continue;
      c.vc[v] = {get(x, "frames"), get(x, "gaps"), get(x, "frames_lost"), get(x, "packets_broken")};
    }
  }
  auto by_apid = [&](const char* key, std::array<std::uint64_t, 2048>& out) {
    const auto apids = j.find(key);
    if (apids == j.end() || !apids->is_object()) return;
    for (const auto& [k, x] : apids->items()) {
      const unsigned long a = std::strtoul(k.c_str(), nullptr, 16);
      if (a < out.size() && x.is_number_unsigned()) out[a] = x.get<std::uint64_t>();
    }
  };
  by_apid("packets_by_apid", c.packets_by_apid);
  by_apid("sequence_gaps_by_apid", c.sequence_gaps_by_apid);
  return c;
}

std::optional<std::string> implausible_samples(const LinkCounters& c,
                                               const MissionDictionary& mission) {
  if (c.before_launch + c.in_future == 0) return std::nullopt;
  const auto& k = mission.constants;
  std::string why;
  if (c.before_launch > 0)
    why = std::to_string(c.before_launch) + " dated before the mission's launch (" +
          format_iso8601(k.launch_unix.value_or(0)) + ")";
  if (c.in_future > 0)
    why += (why.empty() ? "" : ", ") + std::to_string(c.in_future) + " dated more than " +
           std::to_string(static_cast<long long>(k.future_margin_s)) +
           " s after this computer's clock";
  return why;
}

std::optional<std::string> why_no_samples(const LinkCounters& c, const MissionDictionary& mission) {
  if (c.attitude_samples + c.aux_samples + c.orbit_angle_samples + c.dual_samples > 0)
    return std::nullopt;
  const std::string n = std::to_string(c.bytes) + " bytes";
  if (const auto why = implausible_samples(c, mission)) {
    return "no plausible sample in " + n + ": " + *why +
           ". Check the time fields' epoch in the mission dictionary, the on-board clock, and "
           "this computer's clock";
  }
  if (mission.input == mission::Input::kPackets) {
    if (c.packets == 0)
      return "no packet of the mission's APIDs in " + n + " of level-0 packets (" +
             std::to_string(c.unknown_apid) + " of unknown APIDs, " +
             std::to_string(c.bad_packet_headers) + " bytes that are no packet header, " +
             std::to_string(c.bad_length) +
             " of the wrong length): is this a level-0 file of this mission, or CADUs "
             "(ingest --input cadu)?";
    return std::to_string(c.packets) +
           " known packets but no sample: check the packets' kinds "
           "in the mission dictionary";
  }
  if (c.cadus == 0 && c.rs_uncorrectable > 0) {
    return "not a CADU stream this dictionary reads: " + std::to_string(c.rs_uncorrectable) +
           " codeblocks failed Reed-Solomon decoding in " + n +
           " (check the frame length, interleave depth and randomisation in the dictionary)";
  }
  if (c.cadus == 0) {
    return "not a CADU stream: no sync marker followed by a valid frame in " + n +
           (c.crc_errors > 0 ? " (" + std::to_string(c.crc_errors) +
                                   " frames failed their CRC: check the frame type, " +
                                   "length, Reed-Solomon and randomisation in the mission "
                                   "dictionary)"
                             : " (is this the right mission dictionary, or a level-0 packet "
                               "file: ingest --input packets?)");
  }
  if (c.frames == 0 && c.wrong_spacecraft > 0) {
    return "every frame of the " + std::to_string(c.cadus) +
           " CADUs is of another spacecraft than the " + "mission dictionary's spacecraft_id " +
           std::to_string(mission.frames.spacecraft_id.value_or(0)) +
           ": is this the right mission dictionary?";
  }
  if (c.frames == 0)
    return std::to_string(c.cadus) +
           " CADUs but no frame of the mission with data (only idle or bad headers)";
  return std::to_string(c.frames) + " frames and " + std::to_string(c.packets) +
         " known packets (" + std::to_string(c.unknown_apid) + " of unknown APIDs, " +
         std::to_string(c.bad_length) +
         " of the wrong length) but no sample: check the packets' APIDs and lengths in the mission "
         "dictionary";
}

}  // namespace staracc::link
