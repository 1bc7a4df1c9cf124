#pragma once
// The store's private state, shared by its source files.

#include "sqlite.hpp"
#include "staracc/store/store.hpp"

namespace staracc::store {

struct Store::Impl {
  sql::Database db;
  int version = 0;
};

}  // namespace staracc::store
