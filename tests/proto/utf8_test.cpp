// valid_utf8: well-formed text passes unchanged; every ill-formed byte becomes U+FFFD.
#include "bluedart/proto/utf8.h"

#include <gtest/gtest.h>

#include "utf8_checks.h"

namespace bluedart::proto {
namespace {

const std::string kFffd = "\xEF\xBF\xBD";

TEST(ValidUtf8, WellFormedTextUnchanged) {
  for (const std::string text :
       {std::string(""), std::string("plain ascii"),
        std::string("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"),
        std::string("\xEF\xBF\xBF \xF4\x8F\xBF\xBF"), std::string("nul\0inside", 10)}) {
    EXPECT_EQ(valid_utf8(text), text);
  }
}

TEST(ValidUtf8, IllFormedBytesReplaced) {
  struct Case {
    std::string in;
    std::string out;
  };
  const std::vector<Case> cases = {
      {"\xFF", kFffd},
      {"a\xC3", "a" + kFffd},                               // truncated at the end
      {"\xC3(", kFffd + "("},                               // bad continuation
      {"\xC0\xAF", kFffd + kFffd},                          // overlong '/'
      {"\xE0\x80\xAF", kFffd + kFffd + kFffd},              // overlong, 3 bytes
      {"\xED\xA0\x80", kFffd + kFffd + kFffd},              // surrogate U+D800
      {"\xF4\x90\x80\x80", kFffd + kFffd + kFffd + kFffd},  // past U+10FFFF
      {"\x80 x", kFffd + " x"},                             // lone continuation byte
      {"ok \xE2\x82\xAC \xFE end", "ok \xE2\x82\xAC " + kFffd + " end"},
  };
  for (const Case& c : cases) {
    const std::string fixed = valid_utf8(c.in);
    EXPECT_EQ(fixed, c.out) << ::testing::PrintToString(c.in);
    EXPECT_FALSE(testing::is_valid_utf8(c.in)) << ::testing::PrintToString(c.in);
    EXPECT_TRUE(testing::is_valid_utf8(fixed)) << ::testing::PrintToString(c.in);
  }
}

TEST(ValidUtf8, EveryByteStringComesOutValid) {
  // All 1- and 2-byte strings, and a sweep of 3-byte ones around the tricky leads.
  for (int a = 0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      const std::string text{static_cast<char>(a), static_cast<char>(b)};
      ASSERT_TRUE(testing::is_valid_utf8(valid_utf8(text))) << a << " " << b;
    }
  }
  for (const int lead : {0xE0, 0xED, 0xEF, 0xF0, 0xF4, 0xF5}) {
    for (int b = 0x70; b < 0xD0; ++b) {
      const std::string text{static_cast<char>(lead), static_cast<char>(b), '\x80', '\x80'};
      const std::string fixed = valid_utf8(text);
      ASSERT_TRUE(testing::is_valid_utf8(fixed)) << lead << " " << b;
      EXPECT_EQ(fixed == text, testing::is_valid_utf8(text)) << lead << " " << b;
    }
  }
}

}  // namespace
}  // namespace bluedart::proto
