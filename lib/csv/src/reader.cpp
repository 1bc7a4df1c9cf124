// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include "staracc/core/time.hpp"
#include "staracc/csv/samples_csv.hpp"

namespace staracc::csv {
namespace {

using analysis::UnitInput;
using telemetry::AttitudeSample;
using telemetry::AuxSample;
using telemetry::DualSample;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Reads one CSV file row by row against a declared set of columns, and makes every
// error say where: "file:line: column 'q0' (3): ...".
class Table {
 public:
  Table(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  // Reads the header; `required` must all be there, `optional` may be; anything else
  // is refused (a misspelt optional column would otherwise be ignored silently).
  std::optional<Error> read_header(const std::vector<std::string>& required,
                                   const std::vector<std::string>& optional) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      const std::string_view t = trim(line);
      if (t.empty() || t.front() == '#') continue;
      const auto names = split(t);
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string n(names[i]);
        const bool known = std::find(required.begin(), required.end(), n) != required.end() ||
                           std::find(optional.begin(), optional.end(), n) != optional.end();
        if (!known) return where("", i, "unknown column '" + n + "' in the header");
        if (index_.count(n) != 0) return where("", i, "column '" + n + "' appears twice");
        index_[n] = i;
      }
      columns_ = names.size();
      for (const std::string& r : required) {
        if (index_.count(r) == 0) return where("", 0, "the header has no column '" + r + "'");
      }
      return std::nullopt;
    }
    return make_error(name_ + ": empty file, expected a header line");
  }

  bool has(const std::string& column) const { return index_.count(column) != 0; }

  // Advances to the next data row; false at the end of the file.
  bool next_row(std::optional<Error>& error) {
    while (std::getline(in_, row_text_)) {
      ++line_no_;
      const std::string_view t = trim(row_text_);
      if (t.empty() || t.front() == '#') continue;
      fields_ = split(t);
      if (fields_.size() != columns_) {
        error = where(
            "", 0,
            std::to_string(fields_.size()) + " fields, the header has " + std::to_string(columns_));
        return false;
      }
      return true;
    }
    return false;
  }

  std::string_view text(const std::string& column) const { return fields_[index_.at(column)]; }

  Result<double> number(const std::string& column) const {
    const std::string_view f = text(column);
    double v = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ec != std::errc{} || end != f.data() + f.size() || !std::isfinite(v)) {
      return bad(column, "'" + std::string(f) + "' is not a finite number");
    }
    return v;
  }

  Result<long long> integer(const std::string& column, long long lo, long long hi) const {
    const std::string_view f = text(column);
    long long v = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ec != std::errc{} || end != f.data() + f.size()) {
      return bad(column, "'" + std::string(f) + "' is not a whole number");
    }
    if (v < lo || v > hi) {
      return bad(column, std::to_string(v) + " is outside " + std::to_string(lo) + ".." +
                             std::to_string(hi));
    }
    return v;
  }

  Result<double> time(const std::string& column) const {
    auto t = parse_time(text(column));
    if (!t) return bad(column, t.error());
    return t.value();
  }

  Error bad(const std::string& column, const std::string& what) const {
    return where(column, index_.at(column), what);
  }

 private:
  Error where(const std::string& column, std::size_t index, const std::string& what) const {
    std::string s = name_ + ":" + std::to_string(line_no_) + ": ";
    if (!column.empty()) s += "column '" + column + "' (" + std::to_string(index + 1) + "): ";
    return make_error(s + what);
  }

  std::istream& in_;
  std::string name_;
  std::map<std::string, std::size_t> index_;
  std::size_t columns_ = 0;
  std::size_t line_no_ = 0;
  std::string row_text_;
  std::vector<std::string_view> fields_;
};

// `var` is pasted into names, not an expression.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define STARACC_ASSIGN_OR_RETURN(var, expr)         \
  auto var##_result = (expr);                       \
  if (!var##_result) return var##_result.failure(); \
  const auto var = var##_result.value()
// NOLINTEND(bugprone-macro-parentheses)

Result<attitude::Quaternion> quaternion(const Table& t, const char* c0, const char* c1,
                                        const char* c2, const char* c3) {
  STARACC_ASSIGN_OR_RETURN(a, t.number(c0));
  STARACC_ASSIGN_OR_RETURN(b, t.number(c1));
  STARACC_ASSIGN_OR_RETURN(c, t.number(c2));
  STARACC_ASSIGN_OR_RETURN(d, t.number(c3));
  return attitude::Quaternion{a, b, c, d};
}

Result<std::vector<UnitInput>> fail_open(const std::string& path) {
  return make_error(path + ": cannot open for reading");
}

}  // namespace

// A row's auxiliary sample from the optional columns: a column left out, or a cell
// left empty, is a value the row does not have (the API's sample CSV leaves a cell
// empty where the telemetry had none); the three star counts come together or not at
// all. nullopt when the row has no auxiliary value.
Result<std::optional<telemetry::AuxSample>> aux_of_row(const Table& t, double time) {
  telemetry::AuxSample a;
  a.time = time;
  auto given = [&t](const char* column) { return t.has(column) && !t.text(column).empty(); };
  const int counts = int{given("detected")} + int{given("guide")} + int{given("attitude_stars")};
  if (counts != 0 && counts != 3) {
    return t.bad("detected", "star counts need all three of detected, guide and attitude_stars");
  }
  if (counts == 3) {
    STARACC_ASSIGN_OR_RETURN(detected, t.integer("detected", 0, 255));
    STARACC_ASSIGN_OR_RETURN(guide, t.integer("guide", 0, 255));
    STARACC_ASSIGN_OR_RETURN(att, t.integer("attitude_stars", 0, 255));
    a.stars = telemetry::StarCounts{static_cast<int>(detected), static_cast<int>(guide),
                                    static_cast<int>(att)};
  }
  const std::pair<const char*, std::optional<double> telemetry::AuxSample::*> numbers[] = {
      {"mount_temp_c", &telemetry::AuxSample::mount_temp_c},
      {"detector_temp_c", &telemetry::AuxSample::detector_temp_c},
      {"gray_dn", &telemetry::AuxSample::gray_dn}};
  bool any = counts == 3;
  for (const auto& [column, member] : numbers) {
    if (!given(column)) continue;
    STARACC_ASSIGN_OR_RETURN(v, t.number(column));
    a.*member = v;
    any = true;
  }
  if (!any) return std::optional<telemetry::AuxSample>{};
  return std::optional<telemetry::AuxSample>{a};
}

Result<std::vector<UnitInput>> read_samples(std::istream& in, const std::string& name) {
  Table t(in, name);
  const std::vector<std::string> aux_columns{"detected",     "guide",           "attitude_stars",
                                             "mount_temp_c", "detector_temp_c", "gray_dn"};
  if (auto e =
          t.read_header({"unit", "time", "q0", "q1", "q2", "q3", "valid", "mode"}, aux_columns)) {
    return *e;
  }
  const bool has_stars = t.has("detected") || t.has("guide") || t.has("attitude_stars");
  if (has_stars && !(t.has("detected") && t.has("guide") && t.has("attitude_stars"))) {
    return make_error(name +
                      ": star counts need all three columns detected, guide and attitude_stars");
  }

  std::vector<UnitInput> units;
  std::map<std::string, std::size_t, std::less<>> unit_index;
  std::optional<Error> error;
  while (t.next_row(error)) {
    const std::string_view unit_name = t.text("unit");
    if (unit_name.empty()) return t.bad("unit", "empty unit name");
    auto it = unit_index.find(unit_name);
    if (it == unit_index.end()) {
      it = unit_index.emplace(std::string(unit_name), units.size()).first;
      units.push_back(UnitInput{std::string(unit_name), {}, {}});
    }
    UnitInput& unit = units[it->second];

    STARACC_ASSIGN_OR_RETURN(time, t.time("time"));
    STARACC_ASSIGN_OR_RETURN(q, quaternion(t, "q0", "q1", "q2", "q3"));
    STARACC_ASSIGN_OR_RETURN(valid, t.integer("valid", 0, 1));
    STARACC_ASSIGN_OR_RETURN(mode, t.integer("mode", 0, 255));
    unit.attitude.push_back(
        telemetry::AttitudeSample{time, q, valid == 1, static_cast<std::uint8_t>(mode)});
    STARACC_ASSIGN_OR_RETURN(aux, aux_of_row(t, time));
    if (aux) unit.aux.push_back(*aux);
  }
  if (error) return *error;
  return units;
}

Result<std::vector<UnitInput>> read_samples_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail_open(path);
  return read_samples(in, path);
}

Result<std::vector<telemetry::DualSample>> read_dual(std::istream& in, const std::string& name) {
  Table t(in, name);
  if (auto e = t.read_header({"time", "orbit", "arg_lat_deg", "time_a", "qa0", "qa1", "qa2", "qa3",
                              "valid_a", "time_b", "qb0", "qb1", "qb2", "qb3", "valid_b"},
                             {})) {
    return *e;
  }
  std::vector<telemetry::DualSample> out;
  std::optional<Error> error;
  while (t.next_row(error)) {
    telemetry::DualSample d;
    STARACC_ASSIGN_OR_RETURN(time, t.time("time"));
    STARACC_ASSIGN_OR_RETURN(orbit, t.integer("orbit", 0, 4294967295LL));
    STARACC_ASSIGN_OR_RETURN(arg_lat, t.number("arg_lat_deg"));
    STARACC_ASSIGN_OR_RETURN(time_a, t.time("time_a"));
    STARACC_ASSIGN_OR_RETURN(qa, quaternion(t, "qa0", "qa1", "qa2", "qa3"));
    STARACC_ASSIGN_OR_RETURN(valid_a, t.integer("valid_a", 0, 1));
    STARACC_ASSIGN_OR_RETURN(time_b, t.time("time_b"));
    STARACC_ASSIGN_OR_RETURN(qb, quaternion(t, "qb0", "qb1", "qb2", "qb3"));
    STARACC_ASSIGN_OR_RETURN(valid_b, t.integer("valid_b", 0, 1));
    if (arg_lat < 0 || arg_lat >= 360) return t.bad("arg_lat_deg", "outside [0, 360)");
    d.time = time;
    d.orbit = static_cast<std::uint32_t>(orbit);
    d.arg_lat_deg = arg_lat;
    d.time_a = time_a;
    d.q_a = qa;
    d.valid_a = valid_a == 1;
    d.time_b = time_b;
    d.q_b = qb;
    d.valid_b = valid_b == 1;
    out.push_back(d);
  }
  if (error) return *error;
  return out;
}

Result<std::vector<telemetry::DualSample>> read_dual_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot open for reading");
  return read_dual(in, path);
}

}  // namespace staracc::csv
