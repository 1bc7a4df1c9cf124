// SPDX-License-Identifier: Apache-2.0
#include "sample_blocks.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace staracc::store::blocks {

static_assert(std::endian::native == std::endian::little,
              "sample blocks are written in the machine's byte order, which must be little-endian");

namespace {

constexpr std::uint8_t kFormat = 1;
constexpr std::uint8_t kAttitude = 1, kAux = 2;
constexpr std::size_t kHeader = 8;
// The size of each column's values, in the order of the layout in sample_blocks.hpp,
// and of a sample over all its columns.
constexpr std::array<std::size_t, 8> kAttitudeColumns{8, 8, 8, 8, 8, 1, 1, 8};
constexpr std::array<std::size_t, 10> kAuxColumns{8, 1, 4, 4, 4, 8, 8, 8, 8, 8};
template <std::size_t N>
constexpr std::size_t row_bytes(const std::array<std::size_t, N>& columns) {
  std::size_t n = 0;
  for (std::size_t b : columns) n += b;
  return n;
}
constexpr std::size_t kAttitudeRow = row_bytes(kAttitudeColumns);
constexpr std::size_t kAuxRow = row_bytes(kAuxColumns);

enum AuxPresent : std::uint8_t {
  kStars = 1,
  kMount = 2,
  kDetector = 4,
  kGray = 8,
  kIntegration = 16,
};

// Writes columns one after the other into a buffer of the block's final size.
class ColumnWriter {
 public:
  ColumnWriter(std::uint8_t kind, std::size_t n, std::size_t row_bytes)
      : bytes_(kHeader + n * row_bytes), n_(n) {
    bytes_[0] = kFormat;
    bytes_[1] = kind;
    const auto count = static_cast<std::uint32_t>(n);
    std::memcpy(bytes_.data() + 4, &count, sizeof count);
  }
  // One column: the value `of(i)` of each sample i, as T.
  template <class T, class Of>
  void column(Of of) {
    for (std::size_t i = 0; i < n_; ++i) {
      const T v = of(i);
      std::memcpy(bytes_.data() + at_ + i * sizeof(T), &v, sizeof(T));
    }
    at_ += n_ * sizeof(T);
  }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t n_;
  std::size_t at_ = kHeader;
};

// A block's columns after checking its header and size, so that no read goes past
// the blob: column(k) is where the k-th column of the kind's layout begins.
class ColumnReader {
 public:
  static Result<ColumnReader> open(std::span<const std::uint8_t> blob, std::uint8_t kind,
                                   std::span<const std::size_t> column_bytes) {
    if (blob.size() < kHeader || blob[0] != kFormat || blob[1] != kind)
      return make_error("a sample block of an unknown format or kind");
    std::uint32_t n = 0;
    std::memcpy(&n, blob.data() + 4, sizeof n);
    std::size_t row = 0;
    for (std::size_t b : column_bytes) row += b;
    if (blob.size() != kHeader + std::size_t{n} * row)
      return make_error("a sample block of " + std::to_string(blob.size()) + " bytes, not the " +
                        std::to_string(kHeader + std::size_t{n} * row) + " its header says");
    ColumnReader r(n);
    std::size_t at = kHeader;
    for (std::size_t k = 0; k < column_bytes.size() && k < kMaxColumns; ++k) {
      r.columns_[k] = blob.data() + at;
      at += n * column_bytes[k];
    }
    return r;
  }
  std::size_t size() const { return n_; }
  // Sample i's value in column k, as T (the column's type).
  template <class T>
  T at(std::size_t k, std::size_t i) const {
    T v;
    std::memcpy(&v, columns_[k] + i * sizeof(T), sizeof(T));
    return v;
  }

 private:
  static constexpr std::size_t kMaxColumns = 12;
  explicit ColumnReader(std::size_t n) : n_(n) {}
  std::size_t n_;
  std::array<const std::uint8_t*, kMaxColumns> columns_{};
};

// The samples [first, end) of an attitude block into out[i - first], row by row (each
// column is read in order, and the output written once); their sources into
// `sources` when given.
void read_attitude(const ColumnReader& r, std::size_t first, std::size_t end,
                   telemetry::AttitudeSample* out, std::int64_t* sources) {
  for (std::size_t i = first; i < end; ++i) {
    telemetry::AttitudeSample& o = out[i - first];
    o.time = r.at<double>(0, i);
    o.q = {r.at<double>(1, i), r.at<double>(2, i), r.at<double>(3, i), r.at<double>(4, i)};
    o.valid = r.at<std::uint8_t>(5, i) == 1;
    o.mode = r.at<std::uint8_t>(6, i);
    if (sources != nullptr) sources[i - first] = r.at<std::int64_t>(7, i);
  }
}

void read_aux(const ColumnReader& r, std::size_t first, std::size_t end, telemetry::AuxSample* out,
              std::int64_t* sources) {
  auto optional = [&](std::uint8_t present, AuxPresent bit, std::size_t k, std::size_t i) {
    return (present & bit) != 0 ? std::optional<double>(r.at<double>(k, i)) : std::nullopt;
  };
  for (std::size_t i = first; i < end; ++i) {
    telemetry::AuxSample& o = out[i - first];
    const auto present = r.at<std::uint8_t>(1, i);
    o.time = r.at<double>(0, i);
    o.stars.reset();
    if ((present & kStars) != 0)
      o.stars = telemetry::StarCounts{r.at<std::int32_t>(2, i), r.at<std::int32_t>(3, i),
                                      r.at<std::int32_t>(4, i)};
    o.mount_temp_c = optional(present, kMount, 5, i);
    o.detector_temp_c = optional(present, kDetector, 6, i);
    o.gray_dn = optional(present, kGray, 7, i);
    o.integration_ms = optional(present, kIntegration, 8, i);
    if (sources != nullptr) sources[i - first] = r.at<std::int64_t>(9, i);
  }
}

// The first and end index of the samples with a time in [from, to): the time column
// is sorted.
std::pair<std::size_t, std::size_t> time_range(const ColumnReader& r, double from, double to) {
  std::size_t first = 0, end = r.size();
  while (first < end && !(r.at<double>(0, first) >= from)) ++first;
  while (end > first && !(r.at<double>(0, end - 1) < to)) --end;
  return {first, end};
}

template <class Sample, class Read>
Result<void> append_block(std::span<const std::uint8_t> blob, std::uint8_t kind,
                          std::span<const std::size_t> columns, double from, double to,
                          std::vector<Sample>& out, Read read) {
  auto r = ColumnReader::open(blob, kind, columns);
  if (!r) return r.failure();
  const auto [first, end] = time_range(r.value(), from, to);
  const std::size_t at = out.size();
  out.resize(at + (end - first));
  read(r.value(), first, end, out.data() + at, nullptr);
  return {};
}

template <class Sample, class Read>
Result<void> decode_block(std::span<const std::uint8_t> blob, std::uint8_t kind,
                          std::span<const std::size_t> columns, Block<Sample>& into, Read read) {
  auto r = ColumnReader::open(blob, kind, columns);
  if (!r) return r.failure();
  const std::size_t n = r.value().size();
  into.samples.resize(n);
  into.sources.resize(n);
  read(r.value(), 0, n, into.samples.data(), into.sources.data());
  return {};
}

}  // namespace

std::int64_t block_of(double time) {
  constexpr double kLimit = 9007199254740992.0;  // 2^53
  const double b = std::floor(time / kSpan_s);
  if (!(b > -kLimit)) return static_cast<std::int64_t>(-kLimit);  // NaN too
  if (b > kLimit) return static_cast<std::int64_t>(kLimit);
  return static_cast<std::int64_t>(b);
}

std::vector<std::uint8_t> encode(const Block<telemetry::AttitudeSample>& block) {
  const auto& s = block.samples;
  ColumnWriter w(kAttitude, s.size(), kAttitudeRow);
  w.column<double>([&](std::size_t i) { return s[i].time; });
  w.column<double>([&](std::size_t i) { return s[i].q.q0; });
  w.column<double>([&](std::size_t i) { return s[i].q.q1; });
  w.column<double>([&](std::size_t i) { return s[i].q.q2; });
  w.column<double>([&](std::size_t i) { return s[i].q.q3; });
  w.column<std::uint8_t>(
      [&](std::size_t i) { return static_cast<std::uint8_t>(s[i].valid ? 1 : 0); });
  w.column<std::uint8_t>([&](std::size_t i) { return s[i].mode; });
  w.column<std::int64_t>([&](std::size_t i) { return block.sources[i]; });
  return w.take();
}

std::vector<std::uint8_t> encode(const Block<telemetry::AuxSample>& block) {
  const auto& s = block.samples;
  ColumnWriter w(kAux, s.size(), kAuxRow);
  w.column<double>([&](std::size_t i) { return s[i].time; });
  w.column<std::uint8_t>([&](std::size_t i) {
    const auto bit = [](bool has, AuxPresent b) { return has ? b : 0; };
    return static_cast<std::uint8_t>(
        bit(s[i].stars.has_value(), kStars) | bit(s[i].mount_temp_c.has_value(), kMount) |
        bit(s[i].detector_temp_c.has_value(), kDetector) | bit(s[i].gray_dn.has_value(), kGray) |
        bit(s[i].integration_ms.has_value(), kIntegration));
  });
  w.column<std::int32_t>([&](std::size_t i) { return s[i].stars ? s[i].stars->detected : 0; });
  w.column<std::int32_t>([&](std::size_t i) { return s[i].stars ? s[i].stars->guide : 0; });
  w.column<std::int32_t>([&](std::size_t i) { return s[i].stars ? s[i].stars->attitude : 0; });
  w.column<double>([&](std::size_t i) { return s[i].mount_temp_c.value_or(0); });
  w.column<double>([&](std::size_t i) { return s[i].detector_temp_c.value_or(0); });
  w.column<double>([&](std::size_t i) { return s[i].gray_dn.value_or(0); });
  w.column<double>([&](std::size_t i) { return s[i].integration_ms.value_or(0); });
  w.column<std::int64_t>([&](std::size_t i) { return block.sources[i]; });
  return w.take();
}

Result<void> decode(std::span<const std::uint8_t> blob, Block<telemetry::AttitudeSample>& into) {
  return decode_block(blob, kAttitude, kAttitudeColumns, into, read_attitude);
}
Result<void> decode(std::span<const std::uint8_t> blob, Block<telemetry::AuxSample>& into) {
  return decode_block(blob, kAux, kAuxColumns, into, read_aux);
}

Result<void> append(std::span<const std::uint8_t> blob, double from, double to,
                    std::vector<telemetry::AttitudeSample>& out) {
  return append_block(blob, kAttitude, kAttitudeColumns, from, to, out, read_attitude);
}
Result<void> append(std::span<const std::uint8_t> blob, double from, double to,
                    std::vector<telemetry::AuxSample>& out) {
  return append_block(blob, kAux, kAuxColumns, from, to, out, read_aux);
}

Result<TimeSpanCount> count_times(std::span<const std::uint8_t> blob, double from, double to) {
  if (blob.size() < kHeader) return make_error("a sample block of an unknown format or kind");
  auto r = blob[1] == kAttitude ? ColumnReader::open(blob, kAttitude, kAttitudeColumns)
                                : ColumnReader::open(blob, kAux, kAuxColumns);
  if (!r) return r.failure();
  const auto [first, end] = time_range(r.value(), from, to);
  TimeSpanCount c;
  c.n = end - first;
  if (c.n > 0) c.first = r.value().at<double>(0, first);
  return c;
}

template <class Sample>
MergeCount merge(Block<Sample>& block, std::span<const Sample> incoming, std::int64_t source_id) {
  MergeCount count;
  Block<Sample> out;
  out.samples.reserve(block.samples.size() + incoming.size());
  out.sources.reserve(block.samples.size() + incoming.size());
  std::size_t kept = 0;
  auto keep_older = [&](double until) {  // the block's samples before `until`
    while (kept < block.samples.size() && block.samples[kept].time < until) {
      out.samples.push_back(block.samples[kept]);
      out.sources.push_back(block.sources[kept]);
      ++kept;
    }
  };
  for (const Sample& s : incoming) {
    keep_older(s.time);
    const bool in_block = kept < block.samples.size() && block.samples[kept].time == s.time;
    const bool repeated = !out.samples.empty() && out.samples.back().time == s.time;
    if (in_block || repeated) {
      ++count.duplicates;
      continue;
    }
    out.samples.push_back(s);
    out.sources.push_back(source_id);
    if (count.stored == 0) count.min_time = count.max_time = s.time;
    count.min_time = std::min(count.min_time, s.time);
    count.max_time = std::max(count.max_time, s.time);
    ++count.stored;
  }
  keep_older(std::numeric_limits<double>::infinity());
  block = std::move(out);
  return count;
}

template MergeCount merge(Block<telemetry::AttitudeSample>&,
                          std::span<const telemetry::AttitudeSample>, std::int64_t);
template MergeCount merge(Block<telemetry::AuxSample>&, std::span<const telemetry::AuxSample>,
                          std::int64_t);

}  // namespace staracc::store::blocks
