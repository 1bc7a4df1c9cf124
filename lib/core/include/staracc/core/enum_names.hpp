// SPDX-License-Identifier: Apache-2.0
#pragma once
// The names an enum has in the database and the API, one table per enum: the
// enumerators are 0, 1, 2… in the order of their names.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace staracc {

template <class Enum, std::size_t N>
struct EnumNames {
  std::array<std::string_view, N> names;

  constexpr std::string_view name(Enum e) const {
    const auto i = static_cast<std::size_t>(e);
    return i < N ? names[i] : std::string_view{};
  }
  constexpr std::optional<Enum> parse(std::string_view text) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (names[i] == text) return static_cast<Enum>(i);
    }
    return std::nullopt;
  }
};

}  // namespace staracc
