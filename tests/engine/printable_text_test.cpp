// Tests of engine/printable_text: escapes for printing and UTF-8 validation.
#include "engine/printable_text.h"

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

TEST(PrintableText, PlainTextAndUtf8AreUnchanged) {
  EXPECT_EQ(printable("dock_level1"), "dock_level1");
  EXPECT_EQ(printable("Tétracoptère 四面体 🚁"), "Tétracoptère 四面体 🚁");
  EXPECT_EQ(printable(""), "");
}

TEST(PrintableText, ControlCharactersAreEscaped) {
  EXPECT_EQ(printable("\x1b[31mred\x1b[0m"), "\\x1b[31mred\\x1b[0m");
  EXPECT_EQ(printable("a\nb\tc\rd"), "a\\nb\\tc\\rd");
  EXPECT_EQ(printable(std::string("nul\0x", 5)), "nul\\x00x");
  EXPECT_EQ(printable("del\x7f"), "del\\x7f");
  EXPECT_EQ(printable("csi\xc2\x9b" "2J"), "csi\\u009b2J");  // U+009B, the C1 control sequence introducer
  EXPECT_EQ(printable("nbsp\xc2\xa0"), "nbsp\xc2\xa0");      // U+00A0 is printable
}

TEST(PrintableText, BytesThatAreNotUtf8AreEscapedOneByOne) {
  EXPECT_EQ(printable("a\xff" "b"), "a\\xffb");
  EXPECT_EQ(printable("\xc3"), "\\xc3");              // cut short
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");     // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
}

TEST(PrintableText, Utf8Validation) {
  EXPECT_TRUE(is_valid_utf8("plain"));
  EXPECT_TRUE(is_valid_utf8("\xf4\x8f\xbf\xbf"));   // U+10FFFF
  EXPECT_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_FALSE(is_valid_utf8("\xe0\x80\xaf"));      // overlong
  EXPECT_FALSE(is_valid_utf8("\xed\xbf\xbf"));      // a surrogate
  EXPECT_FALSE(is_valid_utf8("\x80"));              // a continuation byte alone
  EXPECT_EQ(valid_utf8_prefix("name: caf\xc3\xa9\xff!"), 11u);
}

}  // namespace
}  // namespace ftasim::engine
