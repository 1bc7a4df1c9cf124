// SPDX-License-Identifier: Apache-2.0
#pragma once
// The block tables (schema/sql/008_sample_blocks.sql, schema/postgresql/001): storing a batch's
// samples into their blocks, reading an interval back, counting, and packing the row
// tables of an older store. Internal to the store.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "repositories.hpp"
#include "sample_blocks.hpp"
#include "sql.hpp"

namespace staracc::store {

// "attitude_block" or "aux_block": the table of a sample type.
template <class Sample>
const char* block_table();

// Stores samples into one kind's blocks, within the caller's transaction.
template <class Sample>
class BlockWriter {
 public:
  static Result<BlockWriter> prepare(sql::Database& db);
  // Merges `samples` of one unit into their blocks (blocks::merge says how a duplicate
  // is found): the counts of one call. `samples` need not be sorted.
  Result<blocks::MergeCount> store(std::int64_t unit_id, std::span<const Sample> samples,
                                   std::int64_t source_id);

 private:
  BlockWriter(sql::Statement get, sql::Statement put)
      : get_(std::move(get)), put_(std::move(put)) {}
  sql::Statement get_, put_;
  std::vector<Sample> sorted_;  // reused between calls
  blocks::Block<Sample> block_;
};

// Binds a unit (?1) and the blocks that [from, to) spans (?2 to ?3) to a query of
// blocks_query's or blocks_size_query's form.
void bind_block_range(sql::Statement& s, std::int64_t unit_id, double from, double to);

// The query that reads a unit's blocks from ?2 to ?3, and the one that counts their
// samples, for append_interval.
template <class Sample>
std::string blocks_query();
template <class Sample>
std::string blocks_size_query();

// Appends a unit's samples with a time in [from, to) to `out`, in time order.
// `query` and `size_query` are CachedStatements of blocks_query<Sample>() and
// blocks_size_query<Sample>(): `out` is grown once, to the blocks' size, so that a day
// read into a new vector touches its memory once rather than at every doubling.
template <class Sample>
Result<void> append_interval(CachedStatement& query, CachedStatement& size_query,
                             const sql::Database& db, std::int64_t unit_id, double from, double to,
                             std::vector<Sample>& out);

// A unit's number of samples of one kind in [from, to), and the first one's time.
template <class Sample>
Result<blocks::TimeSpanCount> count_interval(const sql::Database& db, std::int64_t unit_id,
                                             double from, double to);

// The time of a unit's first sample of one kind in [from, to), if any: it reads blocks
// only until it finds one.
template <class Sample>
Result<std::optional<double>> first_time(const sql::Database& db, std::int64_t unit_id, double from,
                                         double to);

// Moves the samples of a version 7 store's attitude_sample and aux_sample rows into
// blocks and drops those tables (schema/sql/008_sample_blocks.sql).
Result<void> pack_sample_rows(sql::Database& db);

}  // namespace staracc::store
