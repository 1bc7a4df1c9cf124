// SPDX-License-Identifier: Apache-2.0
#pragma once
// The sections of a dictionary, each parsed and checked by a file of its own.

#include "reader.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::mission::parse {

// "packets": each APID once, its kind, unit, length, fields and status rules.
void parse_packets(const json& j, const Reader& r, MissionDictionary& m);

// One field of a packet of `length` bytes at `path`.
Field parse_field(const json& fj, const std::string& path, const Reader& r, std::size_t length);

// A role's name in the dictionary ("q_scalar").
std::string role_name(Role role);

// An epoch: an ISO 8601 date ("1958-01-01T00:00:00Z") from 1958 to 2100.
double parse_epoch(const json& obj, const std::string& path, const char* key, const Reader& r);

}  // namespace staracc::mission::parse
