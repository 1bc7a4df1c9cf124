find_package(SQLite3 REQUIRED)

# The numbered migrations under schema/sql/ are compiled in, so the binary needs no
# schema path at run time; Store::open applies those above PRAGMA user_version.
file(GLOB STARACC_MIGRATIONS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/sql/*.sql)
list(SORT STARACC_MIGRATIONS)
set(MIGRATIONS_CPP ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp)
set(body "")
foreach(file ${STARACC_MIGRATIONS})
  # An edited migration regenerates migrations.cpp (the glob sees only new files).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} sql)
  get_filename_component(name ${file} NAME)
  string(APPEND body "  {\"${name}\", R\"staracc_sql(${sql})staracc_sql\"},\n")
endforeach()
file(CONFIGURE OUTPUT ${MIGRATIONS_CPP} CONTENT
"// Generated from schema/sql/*.sql by lib/store/CMakeLists.txt; do not edit.
#include \"migrations.hpp\"
namespace staracc::store {
const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all{
${body}  };
  return all;
}
}  // namespace staracc::store
")

staracc_module(store
  SOURCES src/names.cpp src/sqlite.cpp src/store.cpp src/sqlite_samples.cpp src/sample_blocks.cpp src/sqlite_blocks.cpp src/sqlite_orbits.cpp src/sqlite_jobs.cpp
          src/sqlite_alerts.cpp src/sqlite_outbox.cpp ${MIGRATIONS_CPP}
  PUBLIC_DEPS staracc::link staracc::analysis
  PRIVATE_DEPS SQLite::SQLite3)
target_include_directories(staracc_store PRIVATE src)
