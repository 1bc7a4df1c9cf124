// SPDX-License-Identifier: Apache-2.0
#pragma once
// The two backends' constructors, for sql.cpp's Database::open. Internal to the store.

#include <memory>
#include <string>

#include "sql.hpp"

namespace staracc::store::sql {

Result<std::unique_ptr<ConnectionBackend>> open_sqlite(const std::string& path, bool create);
Result<std::unique_ptr<ConnectionBackend>> open_postgres(const std::string& uri);

}  // namespace staracc::store::sql
