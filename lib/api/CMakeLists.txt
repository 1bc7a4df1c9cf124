# The OpenAPI document is compiled in from schema/api/openapi.json.
set(OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi.cpp)
file(READ ${PROJECT_SOURCE_DIR}/schema/api/openapi.json OPENAPI_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/api/openapi.json)
file(CONFIGURE OUTPUT ${OPENAPI_CPP} @ONLY CONTENT
"// Generated from schema/api/openapi.json by lib/api/CMakeLists.txt; do not edit.
#include \"staracc/api/handler.hpp\"
namespace staracc::api {
const std::string& openapi_document() {
  static const std::string doc = R\"staracc_json(@OPENAPI_JSON@)staracc_json\";
  return doc;
}
}  // namespace staracc::api
")

find_package(Boost 1.74 REQUIRED)  # Asio and Beast, header-only
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # HTTPS: Asio's SSL streams are built on it
staracc_module(api SOURCES src/auth.cpp src/handler.cpp src/query.cpp src/alerts_api.cpp src/http_server.cpp ${OPENAPI_CPP}
  PUBLIC_DEPS staracc::store staracc::jobs staracc::alerts
  PRIVATE_DEPS Boost::headers Threads::Threads OpenSSL::SSL OpenSSL::Crypto)
