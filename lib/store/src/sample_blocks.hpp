// SPDX-License-Identifier: Apache-2.0
#pragma once
// The 2 s series of each unit, attitude and aux samples, are stored in blocks of
// columns: one row per unit and kSpan_s of time, its samples sorted by time in one
// BLOB (schema/sql/008_sample_blocks.sql). An orbit of two units is then about thirty
// rows read with a memcpy per column, where it was 12 000 rows decoded value by value
// (issue 10: the read was half of an orbit's job). Internal to the store.
//
// A block's bytes, little-endian (the byte order of every machine StarAcc builds for;
// sample_blocks.cpp asserts it):
//   u8 format (1), u8 kind (1 attitude, 2 aux), u16 zero, u32 n, then n values of each
//   column in turn.
//   attitude: time f64, q0 q1 q2 q3 f64, valid u8, mode u8, source_id i64
//   aux:      time f64, present u8 (bit 0 stars, 1 mount, 2 detector, 3 gray,
//             4 integration), detected guide attitude i32, mount_temp_c
//             detector_temp_c gray_dn integration_ms f64 (0 where absent), source_id i64
// Values are the decoder's doubles bit for bit, as the row tables kept them.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::store::blocks {

// The time one block spans: 512 samples of a 2 s series.
inline constexpr double kSpan_s = 1024;

// The block a time falls in, floor(time / kSpan_s), clamped to ±2^53 so that the
// open ends of an interval (±1e300) map to blocks too.
std::int64_t block_of(double time);

// A block's samples and, beside each, the ingest source that stored it.
template <class Sample>
struct Block {
  std::vector<Sample> samples;  // sorted by time, each time once
  std::vector<std::int64_t> sources;
  void clear() {
    samples.clear();
    sources.clear();
  }
};

std::vector<std::uint8_t> encode(const Block<telemetry::AttitudeSample>& block);
std::vector<std::uint8_t> encode(const Block<telemetry::AuxSample>& block);

// The whole block, for a merge. A blob that is not a block of this kind is an error.
Result<void> decode(std::span<const std::uint8_t> blob, Block<telemetry::AttitudeSample>& into);
Result<void> decode(std::span<const std::uint8_t> blob, Block<telemetry::AuxSample>& into);

// Appends the block's samples with a time in [from, to) to `out`, for the readers.
Result<void> append(std::span<const std::uint8_t> blob, double from, double to,
                    std::vector<telemetry::AttitudeSample>& out);
Result<void> append(std::span<const std::uint8_t> blob, double from, double to,
                    std::vector<telemetry::AuxSample>& out);

// How many of a block's samples have a time in [from, to), and the first such time.
struct TimeSpanCount {
  std::size_t n = 0;
  double first = 0;  // meaningful when n > 0
};
Result<TimeSpanCount> count_times(std::span<const std::uint8_t> blob, double from, double to);

// Samples of one source's batch stored into a block, or found there already.
struct MergeCount {
  std::uint64_t stored = 0, duplicates = 0;
  double min_time = 0, max_time = 0;  // of those stored, when stored > 0
};

// Merges `incoming` (sorted by time; of equal times the first counts) into `block`,
// as INSERT OR IGNORE on the (unit, time) key did: a sample whose time the block
// already holds, or that came earlier in `incoming`, is a duplicate and changes nothing.
template <class Sample>
MergeCount merge(Block<Sample>& block, std::span<const Sample> incoming, std::int64_t source_id);

}  // namespace staracc::store::blocks
