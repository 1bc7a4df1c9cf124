// SPDX-License-Identifier: Apache-2.0
#pragma once
// A live link's raw archive: every byte the link receives is appended here before it
// is decoded, so the store is a product of the raw archives (`staracc ingest` of
// them rebuilds it) and a crash loses nothing that arrived (docs/store.md, "Raw
// archives"). One file per feed and UTC day, written with write(2), so a killed
// process leaves every byte it accepted in the kernel; sync() makes them durable
// across a power cut too, and the links call it every second.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::daemon {

class RawArchive {
 public:
  // A new file under `dir`/<link as a file name>/, named for the UTC time it opens.
  static Result<RawArchive> open(const std::filesystem::path& dir, const std::string& link);
  RawArchive(RawArchive&& other) noexcept;
  RawArchive& operator=(RawArchive&& other) noexcept;
  RawArchive(const RawArchive&) = delete;
  RawArchive& operator=(const RawArchive&) = delete;
  ~RawArchive();

  // Writes `rest` to the file's end. On success `rest` is empty; on an error (ENOSPC,
  // EIO, a read-only file system) it holds the bytes not written, which the caller
  // keeps and offers again: the file never has a hole.
  Result<void> append(std::span<const std::uint8_t>& rest);
  Result<void> sync();
  // The bytes of the file from `offset` to its end (at most `max_bytes`; fewer means
  // the rest was longer than that).
  Result<std::vector<std::uint8_t>> read_from(std::uint64_t offset, std::size_t max_bytes) const;

  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  // Days since 1970-01-01 UTC of the time the file was opened: a new day, a new file.
  std::int64_t day() const { return day_; }

 private:
  RawArchive(int fd, std::string path, std::int64_t day)
      : fd_(fd), path_(std::move(path)), day_(day) {}
  int fd_ = -1;
  std::string path_;
  std::uint64_t size_ = 0;
  std::int64_t day_ = 0;
};

// Days since 1970-01-01 UTC of a unix time.
std::int64_t utc_day(double unix_seconds);

// A link name as a directory name: letters, digits, '.' and '-' kept, the rest '_'.
std::string link_file_name(const std::string& link);

// Every raw archive file under `dir`, in name order (oldest first within a link).
std::vector<std::filesystem::path> raw_archive_files(const std::filesystem::path& dir);

}  // namespace staracc::daemon
