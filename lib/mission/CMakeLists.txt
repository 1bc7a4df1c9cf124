# SPDX-License-Identifier: Apache-2.0
# The mission dictionary. The PuJiang-1 file is compiled in, so that the binary needs
# no path to the source tree at run time (default_mission()).
set(BUILTIN_MISSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/builtin_mission.cpp)
staracc_embed_text(${BUILTIN_MISSION_CPP} ${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json
                   staracc/mission/dictionary.hpp staracc::mission builtin_mission_json)

staracc_module(mission
  SOURCES src/dictionary.cpp src/parse_field.cpp src/parse_packets.cpp ${BUILTIN_MISSION_CPP}
  PUBLIC_DEPS staracc::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# What the dictionary implies for the methods: a library of its own, so that the
# decoder, which needs the dictionary, does not link the maths.
staracc_module(mission_methods
  SOURCES src/method_options.cpp
  PUBLIC_DEPS staracc::mission staracc::analysis)
