# SPDX-License-Identifier: Apache-2.0
# The OpenAPI document is compiled in from schema/api/openapi.json.
set(OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi.cpp)
staracc_embed_text(${OPENAPI_CPP} ${PROJECT_SOURCE_DIR}/schema/api/openapi.json
                   staracc/api/handler.hpp staracc::api openapi_document)

find_package(Boost 1.74 REQUIRED)  # Asio and Beast, header-only
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # HTTPS: Asio's SSL streams are built on it
staracc_module(api SOURCES src/auth.cpp src/handler.cpp src/query.cpp src/alerts_api.cpp src/series_api.cpp src/http_server.cpp src/http_session.cpp src/link_status.cpp src/prometheus.cpp src/console.cpp src/trends_api.cpp src/mission_view.cpp src/orbit_ref.cpp
  ${OPENAPI_CPP}
  PUBLIC_DEPS staracc::store staracc::jobs staracc::alerts
  PRIVATE_DEPS staracc::link staracc::console_assets Boost::headers Threads::Threads OpenSSL::SSL OpenSSL::Crypto)
