// SPDX-License-Identifier: Apache-2.0
#pragma once
// The console's pages and assets (docs/console.md): every console URL (/, /orbits/N,
// /alerts, /alerts/N, /links) answers the page shell, which routes in the browser;
// /assets/ the bundle. Each answer carries its ETag and `Cache-Control: no-cache`
// (revalidated, then 304), and goes gzip-compressed to a client that accepts it.

#include <optional>
#include <string_view>

#include "staracc/api/handler.hpp"

namespace staracc::api {

// The answer to a GET or HEAD of `path` when it is the console's; nothing otherwise.
std::optional<Response> console_answer(std::string_view path, const Request& request);

}  // namespace staracc::api
