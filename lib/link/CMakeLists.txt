# SPDX-License-Identifier: Apache-2.0
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.CRC
# Reed-Solomon (255,223) of CCSDS 131.0-B: Phil Karn's libfec (Debian's libfec-dev), a
# codec long used on ground and in flight, rather than one of our own.
find_library(FEC_LIBRARY NAMES fec REQUIRED)
find_path(FEC_INCLUDE_DIR fec.h REQUIRED)
if(NOT TARGET fec::fec)
  add_library(fec::fec UNKNOWN IMPORTED)
  set_target_properties(fec::fec PROPERTIES IMPORTED_LOCATION ${FEC_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${FEC_INCLUDE_DIR})
endif()
staracc_module(link
  SOURCES src/ccsds.cpp src/fields.cpp src/reed_solomon.cpp src/decoder.cpp src/encoder.cpp
          src/counters_json.cpp
  PUBLIC_DEPS staracc::telemetry staracc::mission nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::headers fec::fec)
