find_package(Boost 1.74 REQUIRED)  # header-only: Boost.CRC
staracc_module(link
  SOURCES src/ccsds.cpp src/fields.cpp src/decoder.cpp src/encoder.cpp src/counters_json.cpp
  PUBLIC_DEPS staracc::telemetry staracc::mission nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::headers)
