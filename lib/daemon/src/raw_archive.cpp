// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/raw_archive.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "staracc/core/time.hpp"

namespace staracc::daemon {
namespace fs = std::filesystem;

std::int64_t utc_day(double unix_seconds) {
  return static_cast<std::int64_t>(std::floor(unix_seconds / 86400.0));
}

std::string link_file_name(const std::string& link) {
  std::string out = link;
  for (char& c : out) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '-';
    if (!keep) c = '_';
  }
  return out.empty() ? "link" : out;
}

Result<RawArchive> RawArchive::open(const fs::path& dir, const std::string& link) {
  static std::atomic<unsigned> sequence{0};
  const double now = unix_now();
  const fs::path folder = dir / link_file_name(link);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return make_error("raw archive " + folder.string() + ": " + ec.message());
  // 2026-01-01T000000Z-<pid>-<n>.raw: sorts by time, unique within and across runs.
  std::string stamp = format_iso8601(now).substr(0, 19) + "Z";
  stamp.erase(std::remove(stamp.begin(), stamp.end(), ':'), stamp.end());
  const fs::path file = folder / (stamp + "-" + std::to_string(::getpid()) + "-" +
                                  std::to_string(++sequence) + ".raw");
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fd < 0) return make_error("raw archive " + file.string() + ": " + std::strerror(errno));
  return RawArchive(fd, file.string(), utc_day(now));
}

RawArchive::RawArchive(RawArchive&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), path_(std::move(o.path_)), size_(o.size_), day_(o.day_) {}

RawArchive& RawArchive::operator=(RawArchive&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    path_ = std::move(o.path_);
    size_ = o.size_;
    day_ = o.day_;
  }
  return *this;
}

RawArchive::~RawArchive() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> RawArchive::append(std::span<const std::uint8_t>& rest) {
  while (!rest.empty()) {
    const ssize_t n = ::write(fd_, rest.data(), rest.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return make_error(path_ + ": " + std::strerror(errno));
    }
    size_ += static_cast<std::uint64_t>(n);
    rest = rest.subspan(static_cast<std::size_t>(n));
  }
  return {};
}

Result<void> RawArchive::sync() {
  if (::fdatasync(fd_) != 0) return make_error(path_ + ": " + std::strerror(errno));
  return {};
}

Result<std::vector<std::uint8_t>> RawArchive::read_from(std::uint64_t offset,
                                                        std::size_t max_bytes) const {
  std::vector<std::uint8_t> out;
  if (offset >= size_) return out;
  out.resize(static_cast<std::size_t>(std::min<std::uint64_t>(size_ - offset, max_bytes)));
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(path_ + ": " + std::strerror(errno));
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n =
        ::pread(fd, out.data() + got, out.size() - got, static_cast<off_t>(offset + got));
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  out.resize(got);
  return out;
}

std::vector<fs::path> raw_archive_files(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec) && it->path().extension() == ".raw") out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace staracc::daemon
