// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/prometheus.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace staracc::api {
namespace {

// HELP text escapes backslash and newline; a label value also the double quote.
void append_escaped(std::string& out, std::string_view s, bool quote) {
  for (const char c : s) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (quote && c == '"') {
      out += "\\\"";
    } else {
      out += c;
    }
  }
}

void append_value(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "NaN";
  } else if (std::isinf(v)) {
    out += v > 0 ? "+Inf" : "-Inf";
  } else {
    char b[32];
    // Counts are written as integers up to 2^53 (where a double stops being exact);
    // anything else in the shortest form that reads back as the same double.
    if (v == std::floor(v) && std::fabs(v) < 9.007199254740992e15) {
      std::snprintf(b, sizeof b, "%.0f", v);
      out += b;
    } else {
      const auto r = std::to_chars(b, b + sizeof b, v);
      out.append(b, r.ptr);
    }
  }
}

}  // namespace

Exposition& Exposition::family(std::string_view name, std::string_view type,
                               std::string_view help) {
  text_ += "# HELP ";
  text_ += name;
  text_ += ' ';
  append_escaped(text_, help, false);
  text_ += "\n# TYPE ";
  text_ += name;
  text_ += ' ';
  text_ += type;
  text_ += '\n';
  return *this;
}

Exposition& Exposition::sample(std::string_view name, Labels labels, double value) {
  text_ += name;
  if (labels.size() > 0) {
    text_ += '{';
    bool first = true;
    for (const auto& [label, v] : labels) {
      if (!first) text_ += ',';
      first = false;
      text_ += label;
      text_ += "=\"";
      append_escaped(text_, v, true);
      text_ += '"';
    }
    text_ += '}';
  }
  text_ += ' ';
  append_value(text_, value);
  text_ += '\n';
  return *this;
}

}  // namespace staracc::api
