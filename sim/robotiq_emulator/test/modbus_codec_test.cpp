#include "sim/robotiq_emulator/modbus_codec.hpp"

#include <gtest/gtest.h>

#include <map>

namespace rfgrasp::sim::modbus {
namespace {

using Bytes = std::vector<std::uint8_t>;

// The frames of the gripper manual's Modbus RTU examples, with the CRC bytes it prints.
TEST(ModbusCodecTest, CrcMatchesTheManualsExampleFrames) {
  const std::vector<std::pair<Bytes, Bytes>> frames = {
      // Clear the request registers (rACT 0): the manual's first activation step.
      {{0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0, 0, 0, 0, 0, 0}, {0x73, 0x30}},
      // Activate (rACT 1).
      {{0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x01, 0, 0, 0, 0, 0}, {0x72, 0xE1}},
      // Close at full speed and force.
      {{0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x09, 0, 0, 0xFF, 0xFF, 0xFF}, {0x42, 0x29}},
      // Read the three status registers.
      {{0x09, 0x04, 0x07, 0xD0, 0x00, 0x03}, {0xB1, 0xCE}},
      // Replies: opening completed; grasp completed on an object at 189/255.
      {{0x09, 0x04, 0x06, 0xF9, 0x00, 0x00, 0x00, 0x0D, 0x00}, {0x17, 0xAA}},
      {{0x09, 0x04, 0x06, 0xB9, 0x00, 0x00, 0xFF, 0xBD, 0x00}, {0x5C, 0x9A}},
  };
  for (const auto& [body, crc_bytes] : frames) {
    const std::uint16_t crc = crc16(body);
    EXPECT_EQ(crc & 0xFF, crc_bytes[0]);
    EXPECT_EQ(crc >> 8, crc_bytes[1]);
    Bytes framed = withCrc(body);
    EXPECT_TRUE(crcValid(framed));
    framed.back() ^= 0x01;
    EXPECT_FALSE(crcValid(framed));
  }
}

TEST(ModbusCodecTest, RtuRequestLengthsFollowTheFunctionCode) {
  EXPECT_EQ(rtuRequestLength(Bytes{0x09}), 0u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x04}), 8u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x03}), 8u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x06}), 8u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x10, 0x03, 0xE8, 0x00}), 0u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06}), 15u);
  EXPECT_EQ(rtuRequestLength(Bytes{0x09, 0x2B}), std::nullopt);
}

TEST(ModbusCodecTest, MbapHeaderRoundTrips) {
  const Bytes pdu{0x04, 0x07, 0xD0, 0x00, 0x03};
  const Bytes frame = mbapFrame(0x1234, 9, pdu);
  EXPECT_EQ(frame, (Bytes{0x12, 0x34, 0x00, 0x00, 0x00, 0x06, 0x09, 0x04, 0x07, 0xD0, 0, 3}));
  const auto h = parseMbap(frame);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->transaction_id, 0x1234);
  EXPECT_EQ(h->protocol_id, 0);
  EXPECT_EQ(h->length, 6);
  EXPECT_EQ(h->unit_id, 9);
  EXPECT_FALSE(parseMbap(std::span(frame).first(6)));
}

// A bank of 4 registers from 0x0100 that records writes.
class SmallBank final : public RegisterBank {
 public:
  std::uint8_t read(std::uint16_t address, std::span<std::uint16_t> out, bool input) override {
    last_input = input;
    if (address < 0x0100 || address + out.size() > 0x0104) return kIllegalDataAddress;
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = regs[address - 0x0100 + i];
    return 0;
  }
  std::uint8_t write(std::uint16_t address, std::span<const std::uint16_t> values) override {
    if (address < 0x0100 || address + values.size() > 0x0104) return kIllegalDataAddress;
    for (std::size_t i = 0; i < values.size(); ++i) regs[address - 0x0100 + i] = values[i];
    return 0;
  }
  std::uint16_t regs[4] = {0x1122, 0x3344, 0x5566, 0x7788};
  bool last_input = false;
};

TEST(ModbusCodecTest, ServesReadsAndWrites) {
  SmallBank bank;
  EXPECT_EQ(servePdu(Bytes{0x04, 0x01, 0x01, 0x00, 0x02}, bank),
            (Bytes{0x04, 0x04, 0x33, 0x44, 0x55, 0x66}));
  EXPECT_TRUE(bank.last_input);
  EXPECT_EQ(servePdu(Bytes{0x03, 0x01, 0x00, 0x00, 0x01}, bank), (Bytes{0x03, 0x02, 0x11, 0x22}));
  EXPECT_FALSE(bank.last_input);
  EXPECT_EQ(servePdu(Bytes{0x10, 0x01, 0x02, 0x00, 0x02, 0x04, 0xAA, 0xBB, 0xCC, 0xDD}, bank),
            (Bytes{0x10, 0x01, 0x02, 0x00, 0x02}));
  EXPECT_EQ(bank.regs[2], 0xAABB);
  EXPECT_EQ(bank.regs[3], 0xCCDD);
  const Bytes single{0x06, 0x01, 0x00, 0xBE, 0xEF};
  EXPECT_EQ(servePdu(single, bank), single);
  EXPECT_EQ(bank.regs[0], 0xBEEF);
}

TEST(ModbusCodecTest, AnswersBadRequestsWithTheRightException) {
  SmallBank bank;
  const std::map<std::string, std::pair<Bytes, Bytes>> cases = {
      {"unknown function", {{0x2B, 0x0E, 0x01}, {0xAB, kIllegalFunction}}},
      {"outside the bank", {{0x04, 0x02, 0x00, 0x00, 0x01}, {0x84, kIllegalDataAddress}}},
      {"count of zero", {{0x03, 0x01, 0x00, 0x00, 0x00}, {0x83, kIllegalDataValue}}},
      {"count over 125", {{0x04, 0x01, 0x00, 0x00, 0x7E}, {0x84, kIllegalDataValue}}},
      {"short read", {{0x04, 0x01, 0x00}, {0x84, kIllegalDataValue}}},
      {"byte count mismatch",
       {{0x10, 0x01, 0x00, 0x00, 0x02, 0x03, 0, 0, 0}, {0x90, kIllegalDataValue}}},
      {"write outside", {{0x10, 0x00, 0x10, 0x00, 0x01, 0x02, 0, 0}, {0x90, kIllegalDataAddress}}},
  };
  for (const auto& [name, c] : cases) EXPECT_EQ(servePdu(c.first, bank), c.second) << name;
}

}  // namespace
}  // namespace rfgrasp::sim::modbus
