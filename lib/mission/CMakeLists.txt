# The mission dictionary. The PuJiang-1 file is compiled in, so that the binary needs
# no path to the source tree at run time (default_mission()).
set(BUILTIN_MISSION ${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json)
set(BUILTIN_MISSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/builtin_mission.cpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${BUILTIN_MISSION})
file(READ ${BUILTIN_MISSION} BUILTIN_MISSION_JSON)
file(CONFIGURE OUTPUT ${BUILTIN_MISSION_CPP} @ONLY CONTENT
"// Generated from schema/missions/pujiang1.json by lib/mission/CMakeLists.txt; do not edit.
#include \"staracc/mission/dictionary.hpp\"
namespace staracc::mission {
const std::string& builtin_mission_json() {
  static const std::string text = R\"staracc_json(@BUILTIN_MISSION_JSON@)staracc_json\";
  return text;
}
}  // namespace staracc::mission
")

staracc_module(mission
  SOURCES src/dictionary.cpp ${BUILTIN_MISSION_CPP}
  PUBLIC_DEPS staracc::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# What the dictionary implies for the methods: a library of its own, so that the
# decoder, which needs the dictionary, does not link the maths.
staracc_module(mission_methods
  SOURCES src/method_options.cpp
  PUBLIC_DEPS staracc::mission staracc::analysis)
