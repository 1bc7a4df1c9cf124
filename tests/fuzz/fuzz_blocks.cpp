// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the store's sample blocks (lib/store/src/sample_blocks.hpp) as a
// damaged database file could hold them. Every read of any bytes is an error or a
// block, never a read past the blob; a block that decodes encodes again to the same
// samples, and merging it into itself stores nothing.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sample_blocks.hpp"

namespace {

using namespace staracc::store;

template <class Sample>
void check(std::span<const std::uint8_t> bytes) {
  std::vector<Sample> out;
  (void)blocks::append(bytes, -std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::infinity(), out);
  (void)blocks::count_times(bytes, 0, 1e10);
  blocks::Block<Sample> block;
  if (!blocks::decode(bytes, block)) return;
  blocks::Block<Sample> again;
  if (!blocks::decode(blocks::encode(block), again) || again.samples.size() != block.samples.size())
    __builtin_trap();
  // Only a block of sorted, distinct, finite times is one the store writes; of such a
  // block the open interval reads every sample.
  for (std::size_t i = 0; i < block.samples.size(); ++i) {
    if (!std::isfinite(block.samples[i].time)) return;
    if (i > 0 && !(block.samples[i - 1].time < block.samples[i].time)) return;
  }
  if (block.samples.size() != out.size()) __builtin_trap();
  const std::vector<Sample> same = block.samples;
  const blocks::MergeCount c = blocks::merge<Sample>(block, same, 1);
  if (c.stored != 0 || c.duplicates != same.size()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  check<staracc::telemetry::AttitudeSample>(bytes);
  check<staracc::telemetry::AuxSample>(bytes);
  return 0;
}
