#include "core/rf/epc.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::rf {
namespace {

// The worked example of the GS1 EPC Tag Data Standard: GTIN 80614141123458 with company prefix
// 0614141 (7 digits), serial 6789, filter 3 encodes as 3074257BF7194E4000001A85.
TEST(EpcTest, DecodesTheTdsExample) {
  auto epc = parseEpcHex("3074257BF7194E4000001A85");
  ASSERT_TRUE(epc.has_value()) << epc.error().message;
  auto s = decodeSgtin96(*epc);
  ASSERT_TRUE(s.has_value()) << s.error().message;
  EXPECT_EQ(s->filter, 3);
  EXPECT_EQ(s->partition(), 5);
  EXPECT_EQ(s->company_prefix, "0614141");
  EXPECT_EQ(s->item_reference, "812345");
  EXPECT_EQ(s->serial, 6789u);
  EXPECT_EQ(s->gtin14(), "80614141123458");
  EXPECT_EQ(s->pureIdentityUri(), "urn:epc:id:sgtin:0614141.812345.6789");
}

TEST(EpcTest, EncodesTheTdsExample) {
  Sgtin96 s{3, "0614141", "812345", 6789};
  auto epc = encodeSgtin96(s);
  ASSERT_TRUE(epc.has_value()) << epc.error().message;
  EXPECT_EQ(toHex(*epc), "3074257BF7194E4000001A85");
}

TEST(EpcTest, RoundTripsEveryPartitionAndExtremeSerials) {
  // One GTIN, split at every company prefix length the partition table allows.
  const std::string gtin = "10614141000019";
  ASSERT_TRUE(validateGtin14(gtin).has_value());
  for (int digits = 6; digits <= 12; ++digits) {
    for (std::uint64_t serial : {std::uint64_t{0}, std::uint64_t{1}, kSgtin96MaxSerial}) {
      auto s = sgtinFromGtin(gtin, digits, serial, 1);
      ASSERT_TRUE(s.has_value()) << s.error().message;
      EXPECT_EQ(s->partition(), 12 - digits);
      auto epc = encodeSgtin96(*s);
      ASSERT_TRUE(epc.has_value());
      auto back = decodeSgtin96(*epc);
      ASSERT_TRUE(back.has_value()) << back.error().message;
      EXPECT_EQ(*back, *s);
      EXPECT_EQ(back->gtin14(), gtin);
      auto hex = parseEpcHex(toHex(*epc));
      ASSERT_TRUE(hex.has_value());
      EXPECT_EQ(*hex, *epc);
    }
  }
}

TEST(EpcTest, HexParsingIsCaseInsensitiveAndPlainEpcsWork) {
  auto a = parseEpcHex("e2801160600002054cc2096f");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(toHex(*a), "E2801160600002054CC2096F");
  EXPECT_EQ((*a)[0], 0xE2);
  EXPECT_EQ((*a)[11], 0x6F);
}

TEST(EpcTest, MalformedHexSaysWhatIsWrong) {
  auto short_hex = parseEpcHex("3074257BF7");
  ASSERT_FALSE(short_hex.has_value());
  EXPECT_EQ(short_hex.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(short_hex.error().message.find("has 10 characters; expected 24"), std::string::npos)
      << short_hex.error().message;
  auto bad_char = parseEpcHex("3074257BF7194E4000001AZ5");
  ASSERT_FALSE(bad_char.has_value());
  EXPECT_NE(bad_char.error().message.find("'Z' at position 22"), std::string::npos)
      << bad_char.error().message;
}

TEST(EpcTest, NonSgtinAndInvalidFieldsAreRejected) {
  auto plain = parseEpcHex("E2801160600002054CC2096F");
  auto not_sgtin = decodeSgtin96(*plain);
  ASSERT_FALSE(not_sgtin.has_value());
  EXPECT_NE(not_sgtin.error().message.find("header 0xE2; an SGTIN-96 has header 0x30"),
            std::string::npos)
      << not_sgtin.error().message;

  // Partition 7 (bits 11..13 all set).
  auto p7 = parseEpcHex("301C257BF7194E4000001A85");
  auto r7 = decodeSgtin96(*p7);
  ASSERT_FALSE(r7.has_value());
  EXPECT_NE(r7.error().message.find("partition 7"), std::string::npos) << r7.error().message;

  // Partition 6: 20-bit company prefix of 6 digits (bits 14..33); all ones = 1048575 does not
  // fit.
  auto big = parseEpcHex("303BFFFFC000000000000001");
  auto rb = decodeSgtin96(*big);
  ASSERT_FALSE(rb.has_value());
  EXPECT_NE(rb.error().message.find("company prefix value 1048575 does not fit the 6 digits"),
            std::string::npos)
      << rb.error().message;

  auto bad_serial = encodeSgtin96({1, "0614141", "812345", kSgtin96MaxSerial + 1});
  ASSERT_FALSE(bad_serial.has_value());
  EXPECT_NE(bad_serial.error().message.find("does not fit 38 bits"), std::string::npos);
  auto bad_item = encodeSgtin96({1, "0614141", "81234", 1});
  ASSERT_FALSE(bad_item.has_value());
  EXPECT_NE(bad_item.error().message.find("must be 6 decimal digits"), std::string::npos)
      << bad_item.error().message;
  auto bad_prefix = encodeSgtin96({1, "06141A1", "812345", 1});
  ASSERT_FALSE(bad_prefix.has_value());
  EXPECT_NE(bad_prefix.error().message.find("6 to 12 decimal digits"), std::string::npos);
  auto bad_filter = encodeSgtin96({8, "0614141", "812345", 1});
  ASSERT_FALSE(bad_filter.has_value());
  EXPECT_NE(bad_filter.error().message.find("filter 8"), std::string::npos);
}

TEST(EpcTest, GtinCheckDigits) {
  EXPECT_EQ(gs1CheckDigit("8061414112345"), 8);
  EXPECT_EQ(gs1CheckDigit("0061414112345"), 2);
  EXPECT_TRUE(validateGtin14("00614141123452").has_value());
  auto wrong = validateGtin14("00614141123453");
  ASSERT_FALSE(wrong.has_value());
  EXPECT_NE(wrong.error().message.find("check digit 3; the digits before it give 2"),
            std::string::npos)
      << wrong.error().message;
  EXPECT_FALSE(validateGtin14("0061414112345").has_value());
  auto s = sgtinFromGtin("00614141123452", 13, 1);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("company prefix length 13"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::rf
