find_package(Boost 1.74 REQUIRED)  # header-only: Boost.CRC
staracc_module(link
  SOURCES src/mission.cpp src/ccsds.cpp src/decoder.cpp src/encoder.cpp src/counters_json.cpp
  PUBLIC_DEPS staracc::telemetry nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::headers)
target_compile_definitions(staracc_link PRIVATE
  STARACC_DEFAULT_MISSION="${PROJECT_SOURCE_DIR}/schema/missions/pujiang1.json")
