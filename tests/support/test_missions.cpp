// SPDX-License-Identifier: Apache-2.0
#include "test_missions.hpp"

#include <stdexcept>

namespace staracc::testing {

mission::MissionDictionary pujiang1_renamed(const std::string& name) {
  std::string text = mission::builtin_mission_json();
  const std::string key = "\"mission\": \"PuJiang-1\"";
  const auto at = text.find(key);
  if (at == std::string::npos)
    throw std::runtime_error("the built-in dictionary names no PuJiang-1");
  text.replace(at, key.size(), "\"mission\": \"" + name + "\"");
  auto renamed = mission::parse_mission(text, name + ".json");
  if (!renamed) throw std::runtime_error(renamed.error());
  return std::move(renamed).value();
}

}  // namespace staracc::testing
