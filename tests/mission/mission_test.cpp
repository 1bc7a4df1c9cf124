// SPDX-License-Identifier: Apache-2.0
#include "staracc/mission/dictionary.hpp"
#include "staracc/mission/method_options.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace staracc::mission {
namespace {

nlohmann::json pujiang1_json() { return nlohmann::json::parse(builtin_mission_json()); }

std::string error_after(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = pujiang1_json();
  edit(j);
  const auto r = parse_mission(j.dump(), "m.json");
  return r.ok() ? "(no error)" : r.error();
}

TEST(Mission, ThePujiang1DictionaryDescribesTheIcd) {
  const auto r = default_mission();
  ASSERT_TRUE(r.ok()) << r.error();
  const MissionDictionary& m = r.value();
  EXPECT_EQ(m.input, Input::kCadu);
  EXPECT_EQ(m.frames.frame_length, 1024u);
  EXPECT_EQ(m.frames.spacecraft_id, 421);
  EXPECT_FALSE(m.frames.randomized);
  EXPECT_EQ(m.unit_a(), "APS");
  EXPECT_EQ(m.unit_b(), "CCD");
  ASSERT_NE(m.find(0x101), nullptr);
  // ICD §3–4: 6 bytes of primary header, 6 of CUC, then the user data.
  EXPECT_EQ(m.find(0x101)->length, 12u + 24u);
  EXPECT_EQ(m.find(0x120)->length, 12u + 62u);
  EXPECT_EQ(m.find(0x132)->unit, 1u);
  EXPECT_EQ(m.find(0x050), nullptr);
  const Field& q0 = m.find(0x101)->fields[2];
  EXPECT_EQ(q0.role, Role::kQScalar);
  EXPECT_EQ(q0.at.byte, 18u);
  EXPECT_EQ(q0.poly, (std::vector<double>{0, 1.0 / (1 << 30)}));  // exactly 2^-30
  EXPECT_EQ(m.find(0x101)->valid.kind, StatusRule::Kind::kEquals);
  EXPECT_EQ(m.find(0x101)->tracking.values, std::vector<std::uint64_t>{2});
  EXPECT_EQ(m.units[0].period_s, 2.0);
  EXPECT_DOUBLE_EQ(m.constants.nominal_inter_boresight_deg, 25.91);
  EXPECT_EQ(m.constants.nea_spec_arcsec[2], 35);
}

TEST(Mission, TheBuiltInDictionaryIsTheSchemaFile) {
  std::ifstream in(STARACC_MISSION_FILE);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(builtin_mission_json(), text.str());
}

TEST(Mission, StaraccMissionNamesAnotherFileAndAGivenPathWins) {
  const std::string path = ::testing::TempDir() + "other_mission.json";
  nlohmann::json j = pujiang1_json();
  j["mission"] = "Other-1";
  std::ofstream(path) << j.dump();
  ::setenv("STARACC_MISSION", path.c_str(), 1);
  const auto from_env = default_mission();
  const auto given = load_mission_or_default(STARACC_MISSION_FILE);
  ::setenv("STARACC_MISSION", (path + ".absent").c_str(), 1);
  const auto absent = load_mission_or_default("");
  ::unsetenv("STARACC_MISSION");
  ASSERT_TRUE(from_env.ok()) << from_env.error();
  EXPECT_EQ(from_env.value().mission, "Other-1");
  ASSERT_TRUE(given.ok()) << given.error();
  EXPECT_EQ(given.value().mission, "PuJiang-1");
  ASSERT_FALSE(absent.ok());
  EXPECT_NE(absent.error().find("other_mission.json.absent: cannot open"), std::string::npos)
      << absent.error();
}

TEST(Mission, AnInstalledDictionaryIsFoundByName) {
  // STARACC_SCHEMA_DIR is <source>/schema/missions: as a data directory, <source>/schema.
  const std::string data = std::filesystem::path(STARACC_SCHEMA_DIR).parent_path().string();
  ::setenv("STARACC_DATA_DIR", data.c_str(), 1);
  const auto by_name = load_mission_or_default("cygnss-nst");
  const auto unknown = load_mission_or_default("no-such-mission");
  const auto by_path = load_mission_or_default(STARACC_MISSION_FILE);
  const std::vector<std::string> installed = installed_missions();
  ::setenv("STARACC_DATA_DIR", (data + "/absent").c_str(), 1);
  const auto nowhere = load_mission_or_default("cygnss-nst");
  ::unsetenv("STARACC_DATA_DIR");
  ASSERT_TRUE(by_name.ok()) << by_name.error();
  EXPECT_NE(by_name.value().mission.find("CYGNSS"), std::string::npos) << by_name.value().mission;
  ASSERT_TRUE(by_path.ok()) << by_path.error();
  EXPECT_EQ(by_path.value().mission, "PuJiang-1");
  EXPECT_EQ(installed, (std::vector<std::string>{"cygnss-nst", "noaa20-attitude", "pujiang1"}));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("no mission dictionary named 'no-such-mission'"),
            std::string::npos)
      << unknown.error();
  EXPECT_NE(unknown.error().find("installed: cygnss-nst, noaa20-attitude, pujiang1"),
            std::string::npos)
      << unknown.error();
  ASSERT_FALSE(nowhere.ok());
  EXPECT_NE(nowhere.error().find("(none installed)"), std::string::npos) << nowhere.error();
}

TEST(MethodOptions, ComeFromTheDictionary) {
  nlohmann::json j = pujiang1_json();
  j["constants"]["nominal_sample_period_s"] = 1.0;
  j["constants"]["dual_sample_period_s"] = 8.0;
  j["constants"]["nominal_inter_boresight_deg"] = 40.5;
  j["constants"]["sky_rate_deg_s"] = 0.25;
  const auto m = parse_mission(j.dump(), "m.json");
  ASSERT_TRUE(m.ok()) << m.error();
  const analysis::MethodOptions o = method_options(m.value());
  EXPECT_EQ(o.series.nominal_period_s, 1.0);
  EXPECT_EQ(o.nea.grid_period_s, 1.0);
  EXPECT_EQ(o.angle.slerp_max_gap_s, 12.0);
  EXPECT_EQ(o.angle.nominal_angle_deg, 40.5);
  EXPECT_EQ(o.angle.default_sky_rate_deg_s, 0.25);
  EXPECT_FALSE(o.angle.form_from_series);  // PuJiang-1 has its dual-unit packet
}

// METHODS §4's first paragraph and §5's clock, as docs/link.md tells a user to write them.
TEST(MethodOptions, APairWithoutDualPacketsFormsItsSamplesOnTheDictionarysClock) {
  nlohmann::json j = pujiang1_json();
  auto& packets = j["packets"];
  packets.erase(std::remove_if(packets.begin(), packets.end(),
                               [](const nlohmann::json& p) { return p["kind"] == "dual"; }),
                packets.end());
  j["constants"]["node_time"] = "2026-01-01T00:30:00Z";
  j["constants"]["orbit_period_s"] = 6000;
  const auto m = parse_mission(j.dump(), "m.json");
  ASSERT_TRUE(m.ok()) << m.error();
  ASSERT_TRUE(m.value().constants.node_unix.has_value());
  EXPECT_EQ(*m.value().constants.node_unix, 1767227400.0);
  const analysis::MethodOptions o = method_options(m.value());
  EXPECT_TRUE(o.angle.form_from_series);
  EXPECT_EQ(o.angle.node_unix, 1767227400.0);
  EXPECT_EQ(o.angle.orbit_period_s, 6000.0);
}

TEST(Mission, ErrorsNameTheFileAndThePathOfTheField) {
  EXPECT_EQ(error_after([](auto& j) { j["link"].erase("spacecraft_id"); }),
            "m.json: link.spacecraft_id: is missing");
  EXPECT_EQ(error_after([](auto& j) { j["link"]["frame_length"] = 5; }),
            "m.json: link.frame_length: 5 is outside 16..2048");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][1]["fields"][3]["byte"] = 34; }),
            "m.json: packets[1].fields[3].byte: the field ends at byte 38, past the packet's "
            "length 36");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][0]["fields"][1]["type"] = "f64"; }),
            "m.json: packets[0].fields[1].type: 'f64' is not uint, int, float, cuc, cds or "
            "calendar");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][2]["unit"] = "XYZ"; }),
            "m.json: packets[2].unit: 'XYZ' is not one of the units");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][3]["apid"] = "0x101"; }),
            "m.json: packets[3].apid: APID appears twice");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][0]["fields"].erase(5); }),
            "m.json: packets[0].fields: an attitude packet needs a field with role 'q_z'");
  EXPECT_EQ(parse_mission("{not json", "m.json").error(), "m.json: not valid JSON");
  EXPECT_EQ(load_mission("/nonexistent.json").error(),
            "/nonexistent.json: cannot open the mission dictionary");
}

}  // namespace
}  // namespace staracc::mission

namespace staracc::mission {
namespace {

// Each of these was once accepted, with every figure then null, dates in the year
// -292,275,055, undefined behaviour in a conversion, or a misspelt key ignored.
TEST(StrictMission, AbsurdNumbersAndUnknownKeysAreRefusedWithTheirPath) {
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string want;
  };
  const std::vector<Case> cases = {
      {[](auto& j) { j["constants"]["nominal_sample_period_s"] = -2; },
       "m.json: constants.nominal_sample_period_s: -2 is outside (0, 3600]"},
      {[](auto& j) { j["constants"]["nominal_sample_period_s"] = 0; },
       "constants.nominal_sample_period_s: 0 is outside"},
      {[](auto& j) { j["constants"]["orbit_period_s"] = 90000; },
       "constants.orbit_period_s: 90000 is outside (0, 86400]"},
      {[](auto& j) { j["constants"]["dual_sample_period_s"] = 0; },
       "constants.dual_sample_period_s"},
      {[](auto& j) { j["packets"][0]["fields"][1]["epoch"] = "1e300"; },
       "packets[0].fields[1].epoch: '1e300' is not a date from 1958-01-01 to 2100-01-01"},
      {[](auto& j) { j["packets"][0]["fields"][1]["epoch"] = "1900-01-01T00:00:00Z"; },
       "packets[0].fields[1].epoch"},
      {[](auto& j) { j["packets"][0]["fields"][2]["conversion"]["scale"] = 1e-300; },
       "packets[0].fields[2].conversion.scale: 1e-300 must be from 1e-15 to 1e15"},
      {[](auto& j) { j["packets"][0]["fields"][2]["conversion"]["scale"] = 1e300; },
       "packets[0].fields[2].conversion.scale"},
      {[](auto& j) { j["constants"]["nea_spec_arcsec"]["x"] = -5; },
       "constants.nea_spec_arcsec.x: -5 is outside"},
      {[](auto& j) {
         j["constants"]["mount_temp_range_c"] = {5, -15};
       },
       "constants.mount_temp_range_c: must be [low, high]"},
      {[](auto& j) { j["units"][0]["integration_ms"] = 0; },
       "units[0].integration_ms: 0 is outside"},
      {[](auto& j) { j["units"][1]["role"] = "A"; },
       "units[1].role: unit 'APS' already has role A"},
      {[](auto& j) { j["units"][0]["name"] = "A\nB"; },
       "units[0].name: must not hold control characters"},
      {[](auto& j) { j["units"][0]["name"] = ""; }, "units[0].name: must be 1 to 64 characters"},
      {[](auto& j) { j["link"]["spacecraftid"] = 421; }, "m.json: link.spacecraftid: unknown key"},
      {[](auto& j) { j["constants"]["nominal_sample_period"] = 2; },
       "constants.nominal_sample_period: unknown key"},
      {[](auto& j) { j["units"][0]["integration"] = 1; }, "units[0].integration: unknown key"},
      {[](auto& j) { j["packets"][2]["fields"][1]["roll"] = "time"; },
       "packets[2].fields[1].roll: unknown key"},
      {[](auto& j) { j["missions"] = "x"; }, "m.json: missions: unknown key"},
  };
  for (const Case& c : cases) {
    const std::string e = error_after(c.edit);
    EXPECT_NE(e.find(c.want), std::string::npos) << "want '" << c.want << "', got: " << e;
  }
}

// What a dictionary of another mission gets wrong: each refused at load, naming the
// file and the JSON path.
TEST(StrictMission, LayoutsRulesAndRolesThatCannotBeAreRefusedWithTheirPath) {
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string want;
  };
  using J = nlohmann::json;
  const std::vector<Case> cases = {
      {[](auto& j) { j["packets"][0]["fields"][2]["role"] = "roll_deg"; },
       "packets[0].fields[2].role: an attitude packet has no role 'roll_deg'"},
      {[](auto& j) { j["packets"][0]["fields"][2]["bits"] = 65; },
       "packets[0].fields[2].bits: 65 is outside 1..64"},
      {[](auto& j) { j["packets"][0]["fields"][7]["bits"] = 9; },
       "packets[0].fields[7].byte: the field ends at byte 37, past the packet's length 36"},
      {[](auto& j) {
         j["packets"][0]["fields"][2]["bit"] = 3;
         j["packets"][0]["fields"][2]["byte_order"] = "little";
       },
       "packets[0].fields[2].byte_order: a little-endian field must start on a byte"},
      {[](auto& j) {
         j["packets"][0]["fields"][2]["type"] = "float";
         j["packets"][0]["fields"][2]["bits"] = 16;
       },
       "packets[0].fields[2].bits: a float is 32 or 64 bits"},
      {[](auto& j) { j["packets"][0]["fields"][2]["type"] = "cuc"; },
       "packets[0].fields[2].bits: unknown key"},
      {[](auto& j) { j["packets"][0]["fields"][1]["type"] = "uint"; }, "packets[0].fields[1]"},
      {[](auto& j) { j["packets"][0]["valid"]["field"] = "flag"; },
       "packets[0].valid.field: 'flag' is not a field of the packet"},
      {[](auto& j) { j["packets"][0]["valid"]["equals"] = "ok"; },
       "packets[0].valid.equals: 'ok' is not one of the states of 'valid'"},
      {[](auto& j) { j["packets"][0]["valid"]["in"] = J::array({1}); },
       "packets[0].valid: needs \"equals\" (with or without \"mask\") or \"in\""},
      {[](auto& j) {
         j["packets"][0]["tracking"] = {{"field", "valid"}, {"equals", 1}};
       },
       "packets[0].tracking.field: must be the field of role 'mode', 'mode'"},
      {[](auto& j) { j["packets"][0].erase("valid"); }, "packets[0].valid: is missing"},
      {[](auto& j) { j["packets"][4]["fields"][0]["offset"] = 0; },
       "packets[4].fields[0].offset: is now \"byte\", counted from the packet's first byte"},
      {[](auto& j) { j["packets"][4]["user_data_length"] = 62; },
       "packets[4].user_data_length: is now \"length\""},
      {[](auto& j) { j["time"] = J::object(); },
       "m.json: time: the time code is now a field's type"},
      {[](auto& j) { j["units"][1].erase("role"); },
       "packets[4].kind: a dual packet needs a unit of role A and one of role B"},
      {[](auto& j) { j["packets"][1]["unit"] = "APS"; },
       "units[1]: unit 'CCD' has no attitude packet"},
      {[](auto& j) { j["link"]["input"] = "frames"; },
       "link.input: 'frames' is not \"cadu\" or \"packets\""},
      {[](auto& j) { j["units"][0]["period_s"] = 30; },
       "units[0].period_s: the window of 160 s holds fewer than 10 samples of 30 s"},
      {[](auto& j) { j["packets"][0]["fields"][3]["name"] = "q0"; },
       "packets[0].fields[3].name: 'q0' appears twice in the packet"},
      {[](auto& j) { j["packets"][0]["fields"][0]["epoch"] = "yesterday"; },
       "packets[0].fields[0].epoch: 'yesterday' is not a date"},
      {[](auto& j) {
         j["packets"][0]["fields"][2]["conversion"] = {{"poly", J::array()}};
       },
       "packets[0].fields[2].conversion.poly: must be 1 to 8 coefficients"},
  };
  for (const Case& c : cases) {
    const std::string e = error_after(c.edit);
    EXPECT_NE(e.find(c.want), std::string::npos) << "want '" << c.want << "', got: " << e;
  }
}

TEST(Mission, TheShippedDictionariesOfOtherMissionsLoad) {
  for (const char* name : {"cygnss-nst.json", "noaa20-attitude.json"}) {
    const auto m = load_mission(std::string(STARACC_SCHEMA_DIR) + "/" + name);
    ASSERT_TRUE(m.ok()) << m.error();
    EXPECT_EQ(m.value().input, Input::kPackets) << name;
    EXPECT_EQ(m.value().units.size(), 1u) << name;
    EXPECT_TRUE(m.value().unit_a().empty()) << name;
  }
  // The NST: tracking is mode 3, valid is a status of 0, 1 s, W = 160.
  const auto nst = load_mission(std::string(STARACC_SCHEMA_DIR) + "/cygnss-nst.json").value();
  const analysis::MethodOptions o = method_options(nst);
  EXPECT_TRUE(o.units.at("NST").tracking_modes.test(3));
  EXPECT_EQ(o.units.at("NST").tracking_modes.count(), 1u);
  EXPECT_EQ(o.units.at("NST").window, 160u);
  const auto noaa = load_mission(std::string(STARACC_SCHEMA_DIR) + "/noaa20-attitude.json").value();
  EXPECT_EQ(method_options(noaa).units.at("ATTITUDE").tracking_modes.count(), 256u);  // always
}

TEST(StrictMission, NotUtf8IsRefusedNotThrown) {
  const auto r = parse_mission(R"({"mission": "\xff"})", "m.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("m.json"), std::string::npos) << r.error();
}

}  // namespace
}  // namespace staracc::mission
