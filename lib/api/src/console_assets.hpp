// SPDX-License-Identifier: Apache-2.0
#pragma once
// The operator console's built files (web/), compiled into the executable by
// cmake/EmbedAssets.cmake: each with its content type, its ETag and its gzip form.

#include <span>
#include <string_view>

namespace staracc::api {

struct ConsoleAsset {
  std::string_view path;  // "/assets/app.js"
  std::string_view content_type;
  std::string_view etag;  // quoted, as the header carries it
  std::string_view body;
  std::string_view gzip;  // the body gzip-compressed
};

std::span<const ConsoleAsset> console_assets();

}  // namespace staracc::api
