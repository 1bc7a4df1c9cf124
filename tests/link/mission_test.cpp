#include "staracc/link/mission.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace staracc::link {
namespace {

nlohmann::json pujiang1_json() {
  std::ifstream in(default_mission_path());
  return nlohmann::json::parse(in);
}

std::string error_after(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = pujiang1_json();
  edit(j);
  const auto r = parse_mission(j.dump(), "m.json");
  return r.ok() ? "(no error)" : r.error();
}

TEST(Mission, ThePujiang1DictionaryDescribesTheIcd) {
  const auto r = load_mission(default_mission_path());
  ASSERT_TRUE(r.ok()) << r.error();
  const MissionDictionary& m = r.value();
  EXPECT_EQ(m.frame_length, 1024u);
  EXPECT_EQ(m.spacecraft_id, 421);
  EXPECT_FALSE(m.randomized);
  EXPECT_EQ(m.unit_a(), "APS");
  EXPECT_EQ(m.unit_b(), "CCD");
  ASSERT_NE(m.find(0x101), nullptr);
  EXPECT_EQ(m.find(0x101)->user_data_length, 24u);
  EXPECT_EQ(m.find(0x120)->user_data_length, 62u);
  EXPECT_EQ(m.find(0x132)->unit, 1u);
  EXPECT_EQ(m.find(0x050), nullptr);
  EXPECT_EQ(m.find(0x101)->fields[1].scale, 1.0 / (1 << 30));  // exactly 2^-30
  EXPECT_DOUBLE_EQ(m.constants.nominal_inter_boresight_deg, 25.91);
  EXPECT_EQ(m.constants.nea_spec_arcsec[2], 35);
}

TEST(Mission, ErrorsNameTheFileAndThePathOfTheField) {
  EXPECT_EQ(error_after([](auto& j) { j["link"].erase("spacecraft_id"); }),
            "m.json: link.spacecraft_id: is missing");
  EXPECT_EQ(error_after([](auto& j) { j["link"]["frame_length"] = 5; }),
            "m.json: link.frame_length: 5 is outside 16..2048");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][1]["fields"][2]["offset"] = 22; }),
            "m.json: packets[1].fields[2].offset: the field ends at byte 26, past the user data length 24");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][0]["fields"][0]["type"] = "f64"; }),
            "m.json: packets[0].fields[0].type: 'f64' is not u8, u16, u32, i16, i32 or cuc42");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][2]["unit"] = "XYZ"; }),
            "m.json: packets[2].unit: 'XYZ' is not one of the units");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][3]["apid"] = "0x101"; }),
            "m.json: packets[3].apid: APID appears twice");
  EXPECT_EQ(error_after([](auto& j) { j["packets"][0]["fields"].erase(6); }),
            "m.json: packets[0].fields: an attitude packet needs a field with role 'mode'");
  EXPECT_EQ(parse_mission("{not json", "m.json").error(), "m.json: not valid JSON");
  EXPECT_EQ(load_mission("/nonexistent.json").error(), "/nonexistent.json: cannot open the mission dictionary");
}

}  // namespace
}  // namespace staracc::link
