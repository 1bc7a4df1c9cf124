// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the API's query string parser and the typed parameters read from it.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "query.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto q =
      staracc::api::Query::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!q) return 0;
  try {
    (void)q.value().time("from");
    (void)q.value().limit(staracc::api::ApiOptions{});
  } catch (const staracc::api::BadParameter&) {
    // the 400 the handler answers
  }
  (void)staracc::api::reply(400, {{"text", q.value().text("from")}});
  return 0;
}
