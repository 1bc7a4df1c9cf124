# SPDX-License-Identifier: Apache-2.0
find_package(SQLite3 REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)  # the PostgreSQL backend

# The numbered migrations, schema/sql/ for SQLite and schema/postgresql/ for
# PostgreSQL, are compiled in, so the binary needs no schema path at run time;
# Store::open applies those above the store's version. The two go together: each
# number in one directory must be in the other.
set(MIGRATIONS_CPP ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp)
set(body "")
foreach(dialect sql postgresql)
  file(GLOB files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/${dialect}/*.sql)
  list(SORT files)
  set(names_${dialect} "")
  string(APPEND body "const std::vector<Migration>& ${dialect}_migrations() {\n"
                     "  static const std::vector<Migration> all{\n")
  foreach(file ${files})
    # An edited migration regenerates migrations.cpp (the glob sees only new files).
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
    file(READ ${file} text)
    get_filename_component(name ${file} NAME)
    string(REGEX MATCH "^[0-9]+" number ${name})
    list(APPEND names_${dialect} ${number})
    string(APPEND body "  {\"${name}\", R\"staracc_sql(${text})staracc_sql\"},\n")
  endforeach()
  string(APPEND body "  };\n  return all;\n}\n")
endforeach()
if(NOT names_sql STREQUAL names_postgresql)
  message(FATAL_ERROR "schema/sql and schema/postgresql must have migrations of the same "
                      "numbers: ${names_sql} against ${names_postgresql}")
endif()
file(CONFIGURE OUTPUT ${MIGRATIONS_CPP} CONTENT
"// Generated from schema/sql/*.sql and schema/postgresql/*.sql by lib/store/CMakeLists.txt;
// do not edit.
#include \"migrations.hpp\"
namespace staracc::store {
namespace {
${body}}  // namespace
const std::vector<Migration>& migrations(sql::Dialect dialect) {
  return dialect == sql::Dialect::kPostgres ? postgresql_migrations() : sql_migrations();
}
}  // namespace staracc::store
")

staracc_module(store
  SOURCES src/names.cpp src/copy.cpp src/sql.cpp src/sqlite.cpp src/postgres.cpp src/store.cpp src/sql_samples.cpp src/sample_blocks.cpp src/sql_blocks.cpp src/sql_orbits.cpp src/sql_jobs.cpp
          src/sql_alerts.cpp src/sql_outbox.cpp ${MIGRATIONS_CPP}
  PUBLIC_DEPS staracc::telemetry staracc::mission staracc::analysis
  PRIVATE_DEPS staracc::link SQLite::SQLite3 PkgConfig::LIBPQ)
target_include_directories(staracc_store PRIVATE src)
