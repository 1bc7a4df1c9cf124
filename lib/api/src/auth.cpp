// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/auth.hpp"

#include <sys/stat.h>

#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "staracc/core/text.hpp"

namespace staracc::api {

const char* role_name(Role r) {
  switch (r) {
    case Role::kRead:
      return "read";
    case Role::kOperate:
      return "operate";
    case Role::kAdmin:
      return "admin";
  }
  return "read";
}

Result<Access> parse_access(const std::string& json_text, const std::string& name) {
  const auto j = nlohmann::json::parse(json_text, nullptr, false);
  auto fail = [&](const std::string& path, const std::string& what) {
    return make_error(name + ": " + path + ": " + what);
  };
  if (j.is_discarded() || !j.is_object()) return make_error(name + ": not a JSON object");
  Access a;
  for (const auto& item : j.items()) {
    if (item.key() != "tokens" && item.key() != "tokens_for_reads")
      return fail(item.key(), "unknown key");
  }
  if (j.contains("tokens_for_reads")) {
    if (!j["tokens_for_reads"].is_boolean())
      return fail("tokens_for_reads", "must be true or false");
    a.tokens_for_reads = j["tokens_for_reads"].get<bool>();
  }
  if (!j.contains("tokens") || !j["tokens"].is_array())
    return fail("tokens", "must be a list of {name, role, token}");
  std::set<std::string> names, secrets;
  for (std::size_t i = 0; i < j["tokens"].size(); ++i) {
    const auto& t = j["tokens"][i];
    const std::string path = "tokens[" + std::to_string(i) + "]";
    if (!t.is_object()) return fail(path, "must be an object {name, role, token}");
    for (const auto& item : t.items()) {
      if (item.key() != "name" && item.key() != "role" && item.key() != "token")
        return fail(path + "." + item.key(), "unknown key");
    }
    ApiToken tok;
    if (!t.contains("name") || !t["name"].is_string())
      return fail(path + ".name", "must be a string");
    tok.name = t["name"].get<std::string>();
    if (tok.name.empty() || tok.name.size() > 64 || !is_valid_utf8(tok.name) ||
        escape_control(tok.name) != tok.name) {
      return fail(path + ".name", "must be 1 to 64 printable characters");
    }
    if (!t.contains("role") || !t["role"].is_string())
      return fail(path + ".role", "must be read, operate or admin");
    const std::string role = t["role"].get<std::string>();
    if (role == "read") {
      tok.role = Role::kRead;
    } else if (role == "operate") {
      tok.role = Role::kOperate;
    } else if (role == "admin") {
      tok.role = Role::kAdmin;
    } else {
      return fail(path + ".role", "'" + escape_control(role) + "' is not read, operate or admin");
    }
    if (!t.contains("token") || !t["token"].is_string())
      return fail(path + ".token", "must be a string");
    tok.secret = t["token"].get<std::string>();
    if (tok.secret.size() < 16 || tok.secret.size() > 256)
      return fail(path + ".token", "must be 16 to 256 characters");
    for (const char c : tok.secret) {
      if (!std::isgraph(static_cast<unsigned char>(c)))
        return fail(path + ".token", "must be printable ASCII without spaces");
    }
    if (!names.insert(tok.name).second)
      return fail(path + ".name", "'" + tok.name + "' appears twice");
    if (!secrets.insert(tok.secret).second)
      return fail(path + ".token", "the same token as another");
    a.tokens.push_back(std::move(tok));
  }
  return a;
}

Result<Access> load_access(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return make_error(path + ": cannot read the tokens file");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    return make_error(path + ": the tokens file must be readable by its owner only (chmod 600 " +
                      path + ")");
  }
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot read the tokens file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_access(text.str(), path);
}

namespace {

// Equal in time that depends only on the lengths: a client cannot find a secret byte
// by byte from how long a refusal takes.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto y = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

}  // namespace

std::optional<ApiToken> authenticate(const Access& access, const std::string& authorization) {
  constexpr std::string_view kScheme = "bearer ";
  if (authorization.size() <= kScheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != kScheme[i])
      return std::nullopt;
  }
  std::string presented = authorization.substr(kScheme.size());
  while (!presented.empty() && presented.front() == ' ') presented.erase(0, 1);
  while (!presented.empty() && presented.back() == ' ') presented.pop_back();
  std::optional<ApiToken> found;
  for (const ApiToken& t : access.tokens) {  // every one compared: no early exit
    if (same_secret(t.secret, presented)) found = t;
  }
  return found;
}

}  // namespace staracc::api
