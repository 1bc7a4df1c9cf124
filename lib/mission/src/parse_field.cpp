// SPDX-License-Identifier: Apache-2.0
// One field of a packet: where its bits are, how they are read, what they convert to.

#include <map>

#include "names.hpp"
#include "parsers.hpp"
#include "staracc/core/time.hpp"

namespace staracc::mission::parse {
namespace {

bool is_time_role(Role r) {
  return r == Role::kTime || r == Role::kHeaderTime || r == Role::kTimeA || r == Role::kTimeB;
}

// A span of bits at `path`: "byte", "bit" (default 0) and "bits", inside the packet.
BitSpan parse_span(const json& j, const std::string& path, const Reader& r, std::size_t length,
                   std::optional<unsigned> bits) {
  BitSpan s;
  s.byte = r.whole(j, path, "byte", 0, 65541);
  s.bit = j.contains("bit") ? static_cast<unsigned>(r.whole(j, path, "bit", 0, 7)) : 0;
  s.bits = bits ? *bits : static_cast<unsigned>(r.whole(j, path, "bits", 1, 64));
  if (s.end_byte() > length) {
    r.fail(path + ".byte", "the field ends at byte " + std::to_string(s.end_byte()) +
                               ", past the packet's length " + std::to_string(length));
  }
  return s;
}

// "conversion": {"poly": [c0, c1, ...]} or {"scale": s, "offset": o}.
std::vector<double> parse_conversion(const json& fj, const std::string& fpath, const Reader& r) {
  if (!fj.contains("conversion")) return {};
  const std::string path = fpath + ".conversion";
  const json& c = fj["conversion"];
  if (c.is_object() && c.contains("poly")) {
    r.only(c, path, {"poly"});
    const json& p = c["poly"];
    if (!p.is_array() || p.empty() || p.size() > 8)
      r.fail(path + ".poly", "must be 1 to 8 coefficients c0, c1, ...");
    std::vector<double> poly;
    for (const json& x : p) {
      if (!x.is_number() || !std::isfinite(x.get<double>()) || std::fabs(x.get<double>()) > 1e15)
        r.fail(path + ".poly", "must be finite numbers of magnitude at most 1e15");
      poly.push_back(x.get<double>());
    }
    return poly;
  }
  r.only(c, path, {"scale", "offset"});
  const double scale = r.number(c, path, "scale");
  // raw × scale and, encoding, value / scale must stay finite and their conversion to
  // the field's integer defined.
  if (!(std::fabs(scale) >= 1e-15 && std::fabs(scale) <= 1e15))
    r.fail(path + ".scale", Reader::format(scale) + " must be from 1e-15 to 1e15 in magnitude");
  const double offset = c.contains("offset") ? r.number_in(c, path, "offset", -1e15, 1e15, false,
                                                           "an offset of magnitude at most 1e15")
                                             : 0.0;
  return {offset, scale};
}

// "states": {"0": "ok", "3": "tracking"}: an enumeration's names by raw value.
std::map<std::uint64_t, std::string> parse_states(const json& fj, const std::string& fpath,
                                                  const Reader& r, unsigned bits) {
  std::map<std::uint64_t, std::string> states;
  if (!fj.contains("states")) return states;
  const json& s = fj["states"];
  if (!s.is_object()) r.fail(fpath + ".states", "must be an object of raw values and names");
  for (const auto& [key, name] : s.items()) {
    const std::string path = fpath + ".states." + key;
    char* end = nullptr;
    const std::uint64_t v = std::strtoull(key.c_str(), &end, 0);
    if (key.empty() || *end != '\0') r.fail(path, "the key must be a raw value such as \"3\"");
    if (bits < 64 && v >> bits)
      r.fail(path, "does not fit in the field's " + std::to_string(bits) + " bits");
    if (!name.is_string() || name.get<std::string>().empty()) r.fail(path, "must be a name");
    states[v] = name.get<std::string>();
  }
  return states;
}

TimeScale parse_scale(const json& fj, const std::string& fpath, const Reader& r) {
  if (!fj.contains("scale")) return TimeScale::kUtc;
  return r.one_of(fj, fpath, "scale", kTimeScaleNames, "utc, tai or gps");
}

// "parts" of a calendar time: each a bit span of its own.
CalendarCode parse_calendar(const json& fj, const std::string& fpath, const Reader& r,
                            std::size_t length) {
  const std::string path = fpath + ".parts";
  const json& parts = r.member(fj, fpath, "parts");
  r.only(parts, path, {"year", "day_of_year", "hour", "minute", "second", "microsecond"});
  CalendarCode c;
  auto part = [&](const char* name) {
    const std::string p = path + "." + name;
    const json& pj = r.member(parts, path, name);
    r.only(pj, p, {"byte", "bit", "bits"});
    return parse_span(pj, p, r, length, std::nullopt);
  };
  c.year = part("year");
  c.day_of_year = part("day_of_year");
  c.hour = part("hour");
  c.minute = part("minute");
  c.second = part("second");
  if (parts.contains("microsecond")) c.microsecond = part("microsecond");
  if (fj.contains("first_day"))
    c.first_day = static_cast<int>(r.whole(fj, fpath, "first_day", 0, 1));
  return c;
}

// The keys a field of each encoding may have beyond the common ones.
void check_keys(const json& fj, const std::string& fpath, const Reader& r, Encoding e) {
  switch (e) {
    case Encoding::kUnsigned:
    case Encoding::kSigned:
    case Encoding::kFloat:
      r.only(fj, fpath,
             {"name", "type", "byte", "bit", "bits", "byte_order", "conversion", "states", "role",
              "unit", "description"});
      return;
    case Encoding::kCuc:
      r.only(fj, fpath,
             {"name", "type", "byte", "coarse", "fine", "epoch", "scale", "role", "description"});
      return;
    case Encoding::kCds:
      r.only(fj, fpath,
             {"name", "type", "byte", "day_bits", "microseconds", "scale", "role", "description"});
      return;
    case Encoding::kCalendar:
      r.only(fj, fpath, {"name", "type", "parts", "first_day", "scale", "role", "description"});
      return;
  }
}

// Where a field's bits are and how many, by encoding.
void parse_layout(const json& fj, const std::string& fpath, const Reader& r, std::size_t length,
                  Field& f) {
  switch (f.encoding) {
    case Encoding::kUnsigned:
    case Encoding::kSigned:
    case Encoding::kFloat:
      f.at = parse_span(fj, fpath, r, length, std::nullopt);
      break;
    case Encoding::kCuc:
      f.cuc.coarse = static_cast<unsigned>(r.whole(fj, fpath, "coarse", 1, 4));
      f.cuc.fine =
          fj.contains("fine") ? static_cast<unsigned>(r.whole(fj, fpath, "fine", 0, 3)) : 0;
      f.cuc.epoch_unix = parse_epoch(fj, fpath, "epoch", r);
      f.at = parse_span(fj, fpath, r, length, 8 * (f.cuc.coarse + f.cuc.fine));
      break;
    case Encoding::kCds: {
      f.cds.day_bits = fj.contains("day_bits")
                           ? static_cast<unsigned>(r.whole(fj, fpath, "day_bits", 16, 24))
                           : 16;
      if (f.cds.day_bits != 16 && f.cds.day_bits != 24)
        r.fail(fpath + ".day_bits", "must be 16 or 24");
      if (fj.contains("microseconds")) {
        if (!fj["microseconds"].is_boolean())
          r.fail(fpath + ".microseconds", "must be true or false");
        f.cds.microseconds = fj["microseconds"].get<bool>();
      }
      f.at = parse_span(fj, fpath, r, length, f.cds.day_bits + 32 + (f.cds.microseconds ? 16 : 0));
      break;
    }
    case Encoding::kCalendar:
      f.calendar = parse_calendar(fj, fpath, r, length);
      break;
  }
}

// "byte_order": little-endian needs whole bytes; floats are 32 or 64 bits, aligned.
void check_bits(const json& fj, const std::string& fpath, const Reader& r, Field& f) {
  if (fj.contains("byte_order")) {
    const std::string o = r.text(fj, fpath, "byte_order");
    if (o != "big" && o != "little") r.fail(fpath + ".byte_order", "must be \"big\" or \"little\"");
    f.order = o == "little" ? ByteOrder::kLittle : ByteOrder::kBig;
  }
  const bool aligned = f.at.bit == 0 && f.at.bits % 8 == 0;
  if (f.order == ByteOrder::kLittle && !aligned)
    r.fail(fpath + ".byte_order", "a little-endian field must start on a byte and be whole bytes");
  if (f.encoding == Encoding::kFloat && (!aligned || (f.at.bits != 32 && f.at.bits != 64)))
    r.fail(fpath + ".bits", "a float is 32 or 64 bits starting on a byte");
  if (f.encoding == Encoding::kSigned && f.at.bits < 2)
    r.fail(fpath + ".bits", "a signed field needs at least 2 bits");
}

Encoding parse_encoding(const json& fj, const std::string& fpath, const Reader& r) {
  if (fj.is_object() && fj.contains("offset"))
    r.fail(fpath + ".offset",
           "is now \"byte\", counted from the packet's first byte (docs/link.md)");
  return r.one_of(fj, fpath, "type", kEncodingNames, "uint, int, float, cuc, cds or calendar");
}

}  // namespace

double parse_epoch(const json& obj, const std::string& path, const char* key, const Reader& r) {
  const std::string text = r.text(obj, path, key);
  const auto t = parse_time(text);
  // The CCSDS epochs' range; beyond it an epoch is a typo (1e300 once gave dates in
  // the year -292,275,055).
  if (!t || t.value() < -378691200.0 || t.value() > 4102444800.0)
    r.fail(Reader::join(path, key), "'" + text +
                                        "' is not a date from 1958-01-01 to 2100-01-01 "
                                        "such as \"1958-01-01T00:00:00Z\"");
  return t.value();
}

Field parse_field(const json& fj, const std::string& fpath, const Reader& r, std::size_t length) {
  Field f;
  f.encoding = parse_encoding(fj, fpath, r);
  check_keys(fj, fpath, r, f.encoding);
  f.name = r.name(fj, fpath, "name");
  parse_layout(fj, fpath, r, length, f);
  if (!f.is_time()) {
    check_bits(fj, fpath, r, f);
    f.poly = parse_conversion(fj, fpath, r);
    f.states = parse_states(fj, fpath, r, f.at.bits);
  } else {
    f.scale = parse_scale(fj, fpath, r);
  }
  if (fj.contains("role")) {
    f.role = r.one_of(fj, fpath, "role", kRoleNames, "a known role");
    if (is_time_role(*f.role) != f.is_time())
      r.fail(fpath + ".type", is_time_role(*f.role) ? "a time must be cuc, cds or calendar"
                                                    : "only a time role takes a time code");
    if (*f.role == Role::kMode &&
        (f.encoding != Encoding::kUnsigned || f.at.bits > 8 || !f.poly.empty()))
      r.fail(fpath + ".type", "a mode is a uint of at most 8 bits with no conversion");
  }
  return f;
}

std::string role_name(Role role) { return std::string(kRoleNames.name(role)); }

}  // namespace staracc::mission::parse
