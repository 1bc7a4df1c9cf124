// SPDX-License-Identifier: Apache-2.0
#include "staracc/core/data_dir.hpp"

#include <cstdlib>
#include <system_error>

namespace staracc {

std::optional<std::filesystem::path> data_dir() {
  if (const char* env = std::getenv("STARACC_DATA_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env);
  }
  std::error_code ec;
  // Linux: the running executable, with symbolic links resolved.
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "staracc";
  if (!std::filesystem::is_directory(share, ec)) return std::nullopt;
  return share;
}

}  // namespace staracc
