// SPDX-License-Identifier: Apache-2.0
#pragma once
// Text that comes from outside (a request, a file name, a unit name, a log line
// built from either): checked before it is used, escaped before it is printed.

#include <string>
#include <string_view>

namespace staracc {

// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates,
// nothing above U+10FFFF). JSON can carry only such text.
bool is_valid_utf8(std::string_view s);

// `s` with every control character (below 0x20, and 0x7F) written as \xNN and every
// byte of an invalid UTF-8 sequence as \xNN, so that text typed by a client can never
// start a new log line or break a terminal.
std::string escape_control(std::string_view s);

}  // namespace staracc
