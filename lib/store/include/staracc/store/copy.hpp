// SPDX-License-Identifier: Apache-2.0
#pragma once
// Copying a whole store into an empty PostgreSQL one (staracc migrate): every table,
// row for row, its values as they are, then each table's rows counted on both sides.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::store {

struct TableCopy {
  std::string table;
  std::int64_t source_rows = 0, target_rows = 0;
};

// Copies the store at `from` (an SQLite path, or a URI) into the store at `to`, a
// postgresql:// URI of a database with no rows of a store (it may be new), in one
// transaction of the target: all of it or, on an error, nothing. Both are migrated to
// this staracc's schema version first; `progress` hears of each table once it is
// copied (source_rows: the rows sent). After the commit each table's rows are
// counted on both sides: the copy is whole when every table's counts match (the
// caller says so, or not).
Result<std::vector<TableCopy>> copy_store(const std::string& from, const std::string& to,
                                          const std::function<void(const TableCopy&)>& progress);

}  // namespace staracc::store
