// SPDX-License-Identifier: Apache-2.0
#include "staracc/core/text.hpp"

#include <gtest/gtest.h>

namespace staracc {
namespace {

TEST(Utf8, AcceptsAsciiAndEveryWellFormedLength) {
  EXPECT_TRUE(is_valid_utf8(""));
  EXPECT_TRUE(is_valid_utf8("APS"));
  EXPECT_TRUE(is_valid_utf8("\xC3\xA9"));          // é
  EXPECT_TRUE(is_valid_utf8("\xE2\x80\xB3"));      // ″
  EXPECT_TRUE(is_valid_utf8("\xF0\x9F\x9B\xB0"));  // a satellite, U+1F6F0
  EXPECT_TRUE(is_valid_utf8("\xF4\x8F\xBF\xBF"));  // U+10FFFF, the last code point
}

TEST(Utf8, RefusesWhatJsonCannotCarry) {
  EXPECT_FALSE(is_valid_utf8("\xFF"));
  EXPECT_FALSE(is_valid_utf8("\x80"));              // a continuation byte alone
  EXPECT_FALSE(is_valid_utf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(is_valid_utf8("\xE0\x80\xAF"));      // overlong '/', 3 bytes
  EXPECT_FALSE(is_valid_utf8("\xED\xA0\x80"));      // a UTF-16 surrogate
  EXPECT_FALSE(is_valid_utf8("\xF4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(is_valid_utf8("\xE2\x80"));          // cut short
  EXPECT_FALSE(is_valid_utf8("ok\xC3"));            // cut short at the end
}

TEST(EscapeControl, NewlinesAndBadBytesCannotForgeALogLine) {
  EXPECT_EQ(escape_control("ops-anna"), "ops-anna");
  EXPECT_EQ(escape_control("anna\n2026-01-01 error forged"), "anna\\x0A2026-01-01 error forged");
  EXPECT_EQ(escape_control("a\rb\x1b[31m\x7f"), "a\\x0Db\\x1B[31m\\x7F");
  EXPECT_EQ(escape_control("\xFFz"), "\\xFFz");
  EXPECT_EQ(escape_control("\xE2\x80\xB3"), "\xE2\x80\xB3");  // valid text stays as it is
}

}  // namespace
}  // namespace staracc
