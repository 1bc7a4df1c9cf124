// SPDX-License-Identifier: Apache-2.0
// "packets": each packet's kind, unit, length, fields and status rules.

#include "names.hpp"
#include "parsers.hpp"

namespace staracc::mission::parse {
namespace {

using Roles = std::vector<Role>;

// The roles a packet of each kind must carry, and those it may carry besides.
Roles required_roles(PacketKind kind) {
  switch (kind) {
    case PacketKind::kAttitude:
      return {Role::kTime, Role::kQScalar, Role::kQX, Role::kQY, Role::kQZ};
    case PacketKind::kOrbitAngles:
      return {Role::kTime, Role::kRollDeg, Role::kPitchDeg, Role::kYawDeg};
    case PacketKind::kAux:
      return {Role::kTime};
    case PacketKind::kDual:
      return {Role::kTime, Role::kOrbit, Role::kArgLatDeg, Role::kTimeA, Role::kQaScalar,
              Role::kQaX,  Role::kQaY,   Role::kQaZ,       Role::kTimeB, Role::kQbScalar,
              Role::kQbX,  Role::kQbY,   Role::kQbZ};
  }
  return {};
}

Roles optional_roles(PacketKind kind) {
  switch (kind) {
    case PacketKind::kAttitude: {
      // A tracker that sends its status with its attitude (the NST): aux roles too.
      Roles roles{Role::kMode};
      roles.insert(roles.end(), kAuxRoles.begin(), kAuxRoles.end());
      return roles;
    }
    case PacketKind::kAux:
      return {kAuxRoles.begin(), kAuxRoles.end()};
    case PacketKind::kOrbitAngles:
    case PacketKind::kDual:
      return {};
  }
  return {};
}

bool holds(const Roles& roles, Role r) {
  if (r == Role::kHeaderTime) return true;  // any packet may have one
  for (Role x : roles) {
    if (x == r) return true;
  }
  return false;
}

const char* kind_name(PacketKind kind) {
  switch (kind) {
    case PacketKind::kAttitude:
      return "an attitude";
    case PacketKind::kOrbitAngles:
      return "an orbit_angles";
    case PacketKind::kAux:
      return "an aux";
    case PacketKind::kDual:
      return "a dual";
  }
  return "a";
}

std::uint16_t parse_apid(const Reader& r, const json& p, const std::string& path) {
  const json& v = r.member(p, path, "apid");
  std::uint64_t apid = 0;
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    char* end = nullptr;
    apid = std::strtoull(s.c_str(), &end, 0);
    if (s.empty() || *end != '\0')
      r.fail(path + ".apid", "'" + s + "' is not a number such as \"0x101\"");
  } else if (v.is_number_unsigned()) {
    apid = v.get<std::uint64_t>();
  } else {
    r.fail(path + ".apid", "must be a number or a string such as \"0x101\"");
  }
  if (apid >= 0x7FF) r.fail(path + ".apid", "must be below 0x7FF (0x7FF is the idle packet)");
  return static_cast<std::uint16_t>(apid);
}

// The fields of a packet: each name and role once, each role one its kind has, and
// every role its kind needs.
void parse_fields(const json& pj, const std::string& path, const Reader& r, PacketLayout& p) {
  const json& fields = r.member(pj, path, "fields");
  if (!fields.is_array()) r.fail(path + ".fields", "must be an array");
  const Roles need = required_roles(p.kind), may = optional_roles(p.kind);
  std::array<bool, kRoleCount> seen{};
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const std::string fpath = path + ".fields[" + std::to_string(k) + "]";
    Field f = parse_field(fields[k], fpath, r, p.length);
    for (const Field& other : p.fields) {
      if (other.name == f.name)
        r.fail(fpath + ".name", "'" + f.name + "' appears twice in the packet");
    }
    if (f.role) {
      const std::string name = role_name(*f.role);
      if (!holds(need, *f.role) && !holds(may, *f.role))
        r.fail(fpath + ".role",
               std::string(kind_name(p.kind)) + " packet has no role '" + name + "'");
      if (seen[static_cast<std::size_t>(*f.role)])
        r.fail(fpath + ".role", "'" + name + "' appears twice in the packet");
      seen[static_cast<std::size_t>(*f.role)] = true;
    }
    p.fields.push_back(std::move(f));
  }
  for (Role role : need) {
    if (!seen[static_cast<std::size_t>(role)])
      r.fail(path + ".fields", std::string(kind_name(p.kind)) +
                                   " packet needs a field with role '" + role_name(role) + "'");
  }
}

// A rule's value: a number, or a name of the field's states.
std::uint64_t rule_value(const json& v, const std::string& path, const Reader& r, const Field& f) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_string()) {
    for (const auto& [raw, name] : f.states) {
      if (name == v.get<std::string>()) return raw;
    }
    r.fail(path, "'" + v.get<std::string>() + "' is not one of the states of '" + f.name + "'");
  }
  r.fail(path, "must be a raw value or a state's name");
}

// A status rule at packet key `key`: "always", or {"field": NAME, "equals": V},
// {"field": NAME, "in": [V, ...]}, {"field": NAME, "mask": M, "equals": V}.
StatusRule parse_rule(const json& pj, const std::string& path, const char* key, const Reader& r,
                      const PacketLayout& p) {
  const std::string rpath = Reader::join(path, key);
  const json& j = r.member(pj, path, key);
  StatusRule rule;
  if (j.is_string() && j.get<std::string>() == "always") return rule;
  r.only(j, rpath, {"field", "equals", "in", "mask"});
  const std::string name = r.text(j, rpath, "field");
  std::optional<std::size_t> index;
  for (std::size_t i = 0; i < p.fields.size(); ++i) {
    if (p.fields[i].name == name) index = i;
  }
  if (!index) r.fail(rpath + ".field", "'" + name + "' is not a field of the packet");
  const Field& f = p.fields[*index];
  if (f.encoding != Encoding::kUnsigned && f.encoding != Encoding::kSigned)
    r.fail(rpath + ".field", "'" + name + "' is not an integer field");
  rule.field = *index;
  if (j.contains("in") == j.contains("equals"))
    r.fail(rpath, "needs \"equals\" (with or without \"mask\") or \"in\"");
  if (j.contains("in")) {
    if (j.contains("mask")) r.fail(rpath + ".mask", "goes with \"equals\", not \"in\"");
    const json& in = j["in"];
    if (!in.is_array() || in.empty()) r.fail(rpath + ".in", "must be a non-empty array");
    rule.kind = StatusRule::Kind::kIn;
    for (std::size_t i = 0; i < in.size(); ++i)
      rule.values.push_back(rule_value(in[i], rpath + ".in[" + std::to_string(i) + "]", r, f));
    return rule;
  }
  rule.kind = StatusRule::Kind::kEquals;
  if (j.contains("mask")) {
    rule.kind = StatusRule::Kind::kMask;
    rule.mask = r.whole(j, rpath, "mask", 1, ~std::uint64_t{0});
  }
  rule.values.push_back(rule_value(j["equals"], rpath + ".equals", r, f));
  return rule;
}

// The status rules a packet of its kind has: valid; for attitude, tracking too (on its
// mode field, "always" when it has none); for dual, one valid rule per unit.
void parse_rules(const json& pj, const std::string& path, const Reader& r, PacketLayout& p) {
  switch (p.kind) {
    case PacketKind::kAttitude: {
      p.valid = parse_rule(pj, path, "valid", r, p);
      const Field* mode = nullptr;
      for (const Field& f : p.fields) {
        if (f.role == Role::kMode) mode = &f;
      }
      if (!mode) {
        if (pj.contains("tracking")) p.tracking = parse_rule(pj, path, "tracking", r, p);
        if (p.tracking.kind != StatusRule::Kind::kAlways)
          r.fail(path + ".tracking", "with no field of role 'mode' it can only be \"always\"");
        return;
      }
      p.tracking = parse_rule(pj, path, "tracking", r, p);
      if (p.tracking.kind == StatusRule::Kind::kAlways) return;
      if (p.fields[p.tracking.field].name != mode->name)
        r.fail(path + ".tracking.field", "must be the field of role 'mode', '" + mode->name + "'");
      return;
    }
    case PacketKind::kOrbitAngles:
      p.valid = parse_rule(pj, path, "valid", r, p);
      return;
    case PacketKind::kDual:
      p.valid_a = parse_rule(pj, path, "valid_a", r, p);
      p.valid_b = parse_rule(pj, path, "valid_b", r, p);
      return;
    case PacketKind::kAux:
      return;
  }
}

}  // namespace

void parse_packets(const json& j, const Reader& r, MissionDictionary& m) {
  const json& packets = r.member(j, "", "packets");
  if (!packets.is_array() || packets.empty()) r.fail("packets", "must be a non-empty array");
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const std::string path = "packets[" + std::to_string(i) + "]";
    const json& pj = packets[i];
    if (pj.is_object() && pj.contains("user_data_length"))
      r.fail(path + ".user_data_length",
             "is now \"length\", the whole packet with its primary header (docs/link.md)");
    r.only(pj, path,
           {"apid", "kind", "unit", "length", "secondary_header", "fields", "valid", "valid_a",
            "valid_b", "tracking", "description"});
    PacketLayout p;
    p.apid = parse_apid(r, pj, path);
    if (m.find(p.apid)) r.fail(path + ".apid", "APID appears twice");
    p.kind = r.one_of(pj, path, "kind", kPacketKindNames, "attitude, orbit_angles, aux or dual");
    if (p.kind != PacketKind::kDual) {
      const std::string unit = r.text(pj, path, "unit");
      const auto u = m.unit_index(unit);
      if (!u) r.fail(path + ".unit", "'" + unit + "' is not one of the units");
      p.unit = *u;
    } else if (pj.contains("unit")) {
      r.fail(path + ".unit", "a dual packet carries both units of the pair, not one");
    }
    // The primary header and at least one byte: CCSDS 133.0-B-2's shortest packet.
    p.length = r.whole(pj, path, "length", 7, 65542);
    if (pj.contains("secondary_header")) {
      if (!pj["secondary_header"].is_boolean())
        r.fail(path + ".secondary_header", "must be true or false");
      p.secondary_header = pj["secondary_header"].get<bool>();
    }
    parse_fields(pj, path, r, p);
    parse_rules(pj, path, r, p);
    m.packets.push_back(std::move(p));
  }
}

}  // namespace staracc::mission::parse
