// LlrpReader against the scripted fake reader: the setup sequence, read cycles, refusals, status
// errors, connection loss and reconnect, antenna events, malformed input and keepalives.
#include "drivers/llrp/llrp_reader.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "drivers/llrp/test/fake_reader.hpp"

namespace rfgrasp::drivers::llrp {
namespace {

using testing::B;
using testing::FakeReader;
using testing::FakeScript;
using testing::FakeSession;

constexpr std::uint64_t kUtc0_us = 1'700'000'000'000'000ull;

LlrpReaderOptions optionsFor(const FakeReader& fake) {
  LlrpReaderOptions o;
  o.host = "127.0.0.1";
  o.port = fake.port();
  o.response_timeout_s = 2.0;
  o.keepalive_period_s = 0.0;
  o.reconnect_initial_s = 0.05;
  o.reconnect_max_s = 0.2;
  o.antennas = {hw::AntennaInfo{1, {}}, hw::AntennaInfo{2, {}}};
  return o;
}

B twoReads() {
  return testing::message(
      61, 0,
      testing::cat({testing::tagReport(0x10, 1, 1, 2048, -5000, kUtc0_us),
                    testing::tagReport(0x20, 2, 3, 0, -6000, kUtc0_us + 2000)}));
}

TEST(LlrpReader, RunsTheSetupSequenceInOrder) {
  FakeReader fake(FakeScript{});
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  // IMPINJ_ENABLE_EXTENSIONS, GET_READER_CAPABILITIES, SET_READER_CONFIG, DELETE_ROSPEC,
  // ADD_ROSPEC, ENABLE_ROSPEC.
  EXPECT_EQ(fake.received(), (std::vector<unsigned>{1023, 1, 3, 21, 20, 24}));
  EXPECT_TRUE((*reader)->connected());
  EXPECT_EQ((*reader)->powerIndex(), 3);  // 30 dBm
  EXPECT_EQ((*reader)->channelFrequencies_hz().size(), 3u);
  EXPECT_EQ((*reader)->antennas().size(), 2u);
}

TEST(LlrpReader, ReadCycleReturnsReads) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int) {
    s.send(twoReads());
    // A report without the Impinj phase: dropped and counted.
    s.send(testing::message(
        61, 0, testing::tlv(240, testing::cat({B{0x8D}, B(12, 7), B{0x81, 0, 1, 0x87, 0, 1}}))));
    return true;
  };
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  auto reads = (*reader)->readCycle(0.2);
  ASSERT_TRUE(reads.has_value()) << reads.error().message;
  ASSERT_EQ(reads->size(), 2u);
  EXPECT_EQ((*reads)[0].antenna, 1);
  EXPECT_EQ((*reads)[0].epc[0], 0x10);
  EXPECT_DOUBLE_EQ((*reads)[0].frequency_hz, 902.75e6);
  EXPECT_DOUBLE_EQ((*reads)[0].phase_rad, std::numbers::pi);
  EXPECT_DOUBLE_EQ((*reads)[0].rssi_dbm, -50.0);
  EXPECT_EQ((*reads)[1].antenna, 2);
  EXPECT_DOUBLE_EQ((*reads)[1].frequency_hz, 903.75e6);
  EXPECT_NEAR((*reads)[1].stamp_s - (*reads)[0].stamp_s, 0.002, 1e-9);
  EXPECT_EQ((*reader)->dropCounts().no_phase, 1u);
  const auto got = fake.received();
  ASSERT_GE(got.size(), 8u);
  EXPECT_EQ(got[6], 22u);  // START_ROSPEC
  EXPECT_EQ(got[7], 23u);  // STOP_ROSPEC
}

TEST(LlrpReader, AnotherClientConnectedIsAnError) {
  FakeScript script;
  script.connection_status = 2;
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_FALSE(reader.has_value());
  EXPECT_EQ(reader.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(reader.error().message.find("another client is connected"), std::string::npos);
  EXPECT_NE(reader.error().message.find("127.0.0.1"), std::string::npos);
}

TEST(LlrpReader, ErrorStatusNamesMessageCodeAndDescription) {
  FakeScript script;
  script.set_config_status = 101;
  script.set_config_text = "TransmitPower index out of range";
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_FALSE(reader.has_value());
  EXPECT_EQ(reader.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(reader.error().message.find("SET_READER_CONFIG_RESPONSE"), std::string::npos);
  EXPECT_NE(reader.error().message.find("M_FieldError (101)"), std::string::npos);
  EXPECT_NE(reader.error().message.find("index out of range"), std::string::npos);
}

TEST(LlrpReader, RejectsAntennaPortsTheReaderLacks) {
  FakeScript script;
  script.antennas = 1;
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_FALSE(reader.has_value());
  EXPECT_EQ(reader.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(reader.error().message.find("antenna port 2"), std::string::npos);
}

TEST(LlrpReader, ConnectionDropIsUnavailableThenReconnects) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int cycle) {
    if (cycle == 0) return false;  // the reader goes away mid-cycle
    s.send(twoReads());
    return true;
  };
  FakeReader fake(script);
  auto options = optionsFor(fake);
  auto reader = LlrpReader::connect(options);
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  auto lost = (*reader)->readCycle(0.1);
  ASSERT_FALSE(lost.has_value());
  EXPECT_EQ(lost.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(lost.error().message.find(fmt::format("127.0.0.1:{}", options.port)),
            std::string::npos);
  EXPECT_FALSE((*reader)->connected());
  auto again = (*reader)->readCycle(0.1);
  ASSERT_TRUE(again.has_value()) << again.error().message;
  EXPECT_EQ(again->size(), 2u);
  EXPECT_EQ(fake.connections(), 2);
}

TEST(LlrpReader, AntennaDisconnectKeepsReadsFromTheOthers) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int) {
    s.send(testing::readerEvent(testing::tlv(255, testing::cat({B{0}, testing::u16(2)}))));
    s.send(testing::message(61, 0, testing::tagReport(0x30, 1, 2, 100, -4000, kUtc0_us)));
    return true;
  };
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  auto reads = (*reader)->readCycle(0.1);
  ASSERT_TRUE(reads.has_value()) << reads.error().message;
  EXPECT_EQ(reads->size(), 1u);
  EXPECT_EQ((*reader)->disconnectedAntennas(), (std::vector<int>{2}));
}

TEST(LlrpReader, MalformedMessageIsAnErrorAndTheNextCycleRecovers) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int cycle) {
    if (cycle == 0) {
      s.send(B{0x1C, 0x3D, 0, 0, 0, 10, 0, 0, 0, 1});  // version 7
    } else {
      s.send(twoReads());
    }
    return true;
  };
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  auto bad = (*reader)->readCycle(0.1);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::kParse);
  EXPECT_NE(bad.error().message.find("version 7"), std::string::npos);
  auto good = (*reader)->readCycle(0.1);
  ASSERT_TRUE(good.has_value()) << good.error().message;
  EXPECT_EQ(good->size(), 2u);
}

TEST(LlrpReader, ErrorMessageDuringCycleIsAnError) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int) {
    s.send(testing::message(100, 0, testing::status(109, "unsupported")));
    return true;
  };
  FakeReader fake(script);
  auto reader = LlrpReader::connect(optionsFor(fake));
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  auto failed = (*reader)->readCycle(0.1);
  ASSERT_FALSE(failed.has_value());
  EXPECT_NE(failed.error().message.find("ERROR_MESSAGE"), std::string::npos);
  EXPECT_NE(failed.error().message.find("M_UnsupportedMessage (109)"), std::string::npos);
}

TEST(LlrpReader, AnswersKeepalivesAndDetectsADeadLink) {
  FakeScript script;
  script.on_start = [](const FakeSession& s, int cycle) {
    if (cycle == 0) s.send(testing::message(62, 77, {}));
    return true;  // later cycles: silence
  };
  FakeReader fake(script);
  auto options = optionsFor(fake);
  options.keepalive_period_s = 0.05;
  auto reader = LlrpReader::connect(options);
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  ASSERT_TRUE((*reader)->readCycle(0.01).has_value());
  auto dead = (*reader)->readCycle(0.5);
  ASSERT_FALSE(dead.has_value());
  EXPECT_EQ(dead.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(dead.error().message.find("3 keepalive periods"), std::string::npos);
  const auto got = fake.received();
  EXPECT_NE(std::find(got.begin(), got.end(), 72u), got.end());  // KEEPALIVE_ACK
}

TEST(LlrpReader, RejectsBadOptions) {
  LlrpReaderOptions o;
  EXPECT_EQ(LlrpReader::connect(o).error().code, ErrorCode::kInvalidArgument);
  o.host = "127.0.0.1";
  o.antennas = {hw::AntennaInfo{1, {}}, hw::AntennaInfo{1, {}}};
  EXPECT_EQ(LlrpReader::connect(o).error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace rfgrasp::drivers::llrp
