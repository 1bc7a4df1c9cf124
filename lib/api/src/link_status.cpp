// SPDX-License-Identifier: Apache-2.0
// The names of a link's kind and state (GET /api/v1/links, /metrics).

#include "staracc/api/handler.hpp"
#include "staracc/core/enum_names.hpp"

namespace staracc::api {
namespace {

constexpr EnumNames<LinkKind, 6> kLinkKinds{
    {"file", "tcp-server", "tcp-client", "udp", "drop-dir", "raw-archive"}};
constexpr EnumNames<LinkState, 8> kLinkStates{
    {"idle", "listening", "connecting", "connected", "retrying", "watching", "ingesting", "done"}};

}  // namespace

std::string_view link_kind_name(LinkKind kind) { return kLinkKinds.name(kind); }
std::string_view link_state_name(LinkState state) { return kLinkStates.name(state); }

}  // namespace staracc::api
