// SPDX-License-Identifier: Apache-2.0
#pragma once
// Who may do what. Tokens come from a file the config names (never the command
// line, where `ps` shows them to every user), each with a name and a role. Without
// a tokens file the API is read-only. docs/operations.md, "Access".

#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::api {

// read: GET (when reads need a token at all); operate: acknowledge and shelve
// alerts; admin: reprocess orbits and run analyses. Each role includes the ones before.
enum class Role { kRead = 0, kOperate = 1, kAdmin = 2 };

const char* role_name(Role r);

struct ApiToken {
  std::string name;  // who acts: recorded as `by` of an acknowledgement, in the log
  Role role = Role::kRead;
  std::string secret;
};

struct Access {
  std::vector<ApiToken> tokens;   // empty: the API is read-only
  bool tokens_for_reads = false;  // GETs need a token too (of any role)
};

// Reads a tokens file: {"tokens": [{"name", "role", "token"}], "tokens_for_reads"}.
// Refused: a file others can read, unknown keys, a token shorter than 16 characters,
// two tokens with one name or one secret.
Result<Access> load_access(const std::string& path);
Result<Access> parse_access(const std::string& json_text, const std::string& name);

// The token an Authorization header presents ("Bearer <token>", the scheme in any
// case, RFC 6750 §2.1), compared with every configured secret in constant time.
std::optional<ApiToken> authenticate(const Access& access, const std::string& authorization);

}  // namespace staracc::api
