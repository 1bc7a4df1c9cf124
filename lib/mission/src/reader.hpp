// SPDX-License-Identifier: Apache-2.0
#pragma once
// The dictionary parser's reader: typed access to the JSON that names the place of
// every error ("file: packets[2].fields[1].byte: ..."), shared by the parser's files.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "staracc/core/enum_names.hpp"
#include "staracc/core/text.hpp"

namespace staracc::mission::parse {

using nlohmann::json;

// Validation that names the place of every error: "file: packets[2].fields[1].offset: ...".
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + path + ": " + what);
  }

  const json& member(const json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "must be an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(path.empty() ? key : path + "." + key, "is missing");
    return *it;
  }

  std::string text(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_string()) fail(join(path, key), "must be a string");
    return v.get<std::string>();
  }

  double number(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_number()) fail(join(path, key), "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(join(path, key), "must be a finite number");
    return x;
  }

  // A number in [lo, hi], or in (lo, hi] with `open_low`: the ranges in which the
  // methods and the time conversions are defined.
  double number_in(const json& obj, const std::string& path, const char* key, double lo, double hi,
                   bool open_low, const char* meaning) const {
    const double x = number(obj, path, key);
    if (x < lo || x > hi || (open_low && x == lo)) {
      fail(join(path, key), format(x) + " is outside " + (open_low ? "(" : "[") + format(lo) +
                                ", " + format(hi) + "]: " + meaning);
    }
    return x;
  }

  static std::string format(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", x);
    return b;
  }

  // A misspelt key would otherwise be ignored and its default used in silence.
  void only(const json& obj, const std::string& path,
            std::initializer_list<const char*> keys) const {
    if (!obj.is_object()) fail(path.empty() ? "(top)" : path, "must be an object");
    for (const auto& [k, v] : obj.items()) {
      bool known = false;
      for (const char* key : keys) known = known || k == key;
      if (!known) fail(join(path, k.c_str()), "unknown key");
    }
  }

  // Names end up in JSON, file names and log lines: UTF-8, printable, not empty.
  std::string name(const json& obj, const std::string& path, const char* key) const {
    std::string n = text(obj, path, key);
    if (n.empty() || n.size() > 64 || !is_valid_utf8(n))
      fail(join(path, key), "must be 1 to 64 characters of UTF-8");
    for (const char ch : n) {
      const auto c = static_cast<unsigned char>(ch);
      if (c < 0x20 || c == 0x7F) fail(join(path, key), "must not hold control characters");
    }
    return n;
  }

  std::uint64_t whole(const json& obj, const std::string& path, const char* key, std::uint64_t lo,
                      std::uint64_t hi) const {
    const json& v = member(obj, path, key);
    if (!v.is_number_unsigned()) fail(join(path, key), "must be a whole number");
    const auto x = v.get<std::uint64_t>();
    if (x < lo || x > hi) {
      fail(join(path, key),
           std::to_string(x) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return x;
  }

  // One of an enum's names at obj.key; else "'TEXT' is not LISTING".
  template <class Enum, std::size_t N>
  Enum one_of(const json& obj, const std::string& path, const char* key,
              const EnumNames<Enum, N>& names, const std::string& listing) const {
    const std::string t = text(obj, path, key);
    const auto e = names.parse(t);
    if (!e) fail(join(path, key), "'" + t + "' is not " + listing);
    return *e;
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string file_;
};

}  // namespace staracc::mission::parse
