// The codec on exact bytes: framing, the requests field by field, reports to TagRead values, and
// malformed input giving errors that name what is wrong.
#include "drivers/llrp/llrp_codec.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "drivers/llrp/test/llrp_bytes.hpp"

namespace rfgrasp::drivers::llrp {
namespace {

using testing::B;
using testing::cat;
using testing::tlv;
using testing::u16;
using testing::u32;

Message parse(const B& bytes) {
  std::size_t consumed = 0;
  auto m = takeMessage(bytes, consumed);
  EXPECT_TRUE(m.has_value()) << m.error().message;
  EXPECT_TRUE(m->has_value());
  EXPECT_EQ(consumed, bytes.size());
  return **m;
}

std::string parseError(const B& bytes) {
  std::size_t consumed = 0;
  auto m = takeMessage(bytes, consumed);
  EXPECT_FALSE(m.has_value());
  return m ? "" : m.error().message;
}

TEST(LlrpCodec, FramesKeepaliveAndItsAck) {
  const B keepalive{0x04, 0x3E, 0, 0, 0, 10, 0, 0, 0, 7};
  const Message m = parse(keepalive);
  EXPECT_EQ(m.type, msg::kKeepalive);
  EXPECT_EQ(m.id, 7u);
  EXPECT_TRUE(m.body.empty());
  EXPECT_EQ(encodeKeepaliveAck(0x01020304), (B{0x04, 0x48, 0, 0, 0, 10, 1, 2, 3, 4}));
}

TEST(LlrpCodec, WaitsForWholeMessages) {
  const B keepalive{0x04, 0x3E, 0, 0, 0, 10, 0, 0, 0, 7};
  std::size_t consumed = 99;
  auto partial = takeMessage(std::span(keepalive).first(9), consumed);
  ASSERT_TRUE(partial.has_value());
  EXPECT_FALSE(partial->has_value());
  EXPECT_EQ(consumed, 0u);
}

TEST(LlrpCodec, EncodesAddRospecFieldByField) {
  RoSpecRequest r;
  r.rospec_id = 5;
  r.antenna_ids = {1, 2};
  r.report_every_n_tags = 1;
  const Message m = parse(encodeAddRospec(0x11, r));
  EXPECT_EQ(m.type, msg::kAddRospec);
  EXPECT_EQ(m.id, 0x11u);
  const B expected_prefix = cat({
      u16(177), u16(static_cast<unsigned>(m.body.size())), u32(5),
      B{0, 0},                                                         // ROSpec: id, prio, state
      tlv(178, cat({tlv(179, B{0}), tlv(182, cat({B{0}, u32(0)}))})),  // null start & stop
      tlv(183, cat({u16(2), u16(1), u16(2),                            // AISpec antennas 1, 2
                    tlv(184, cat({B{0}, u32(0)})),                     // null AISpec stop
                    tlv(186, cat({u16(1), B{1}}))})),                  // Gen2 inventory
  });
  ASSERT_GE(m.body.size(), expected_prefix.size());
  EXPECT_EQ(B(m.body.begin(), m.body.begin() + static_cast<long>(expected_prefix.size())),
            expected_prefix);
  const B report_spec = tlv(237, cat({B{1}, u16(1), tlv(238, u16(0x1E00)),
                                      tlv(1023, cat({u32(25882), u32(50), testing::impinj16(52, 1),
                                                     testing::impinj16(53, 1)}))}));
  EXPECT_EQ(B(m.body.begin() + static_cast<long>(expected_prefix.size()), m.body.end()),
            report_spec);
}

TEST(LlrpCodec, EncodesSetReaderConfigAndImpinjExtensions) {
  ReaderConfigRequest c;
  c.antenna_ids = {3};
  c.power_index = 81;
  c.keepalive_ms = 1000;
  const Message m = parse(encodeSetReaderConfig(2, c));
  ASSERT_FALSE(m.body.empty());
  EXPECT_EQ(m.body[0], 0x80);  // ResetToFactoryDefault
  auto params = splitParams(std::span(m.body).subspan(1), 0);
  ASSERT_TRUE(params.has_value());
  ASSERT_EQ(params->size(), 4u);
  EXPECT_EQ((*params)[0].type, 244);
  EXPECT_EQ(B((*params)[1].value.begin(), (*params)[1].value.end()),
            cat({u16(3), tlv(224, cat({u16(1), u16(1), u16(81)}))}));
  EXPECT_EQ((*params)[2].type, 237);
  EXPECT_EQ(B((*params)[3].value.begin(), (*params)[3].value.end()), cat({B{1}, u32(1000)}));
  EXPECT_EQ(encodeImpinjEnableExtensions(9),
            testing::message(1023, 9, cat({u32(25882), B{21}, u32(0)})));
  EXPECT_EQ(encodeRospecCommand(msg::kStartRospec, 4, 5), testing::message(22, 4, u32(5)));
}

TEST(LlrpCodec, DecodesReportToExactTagRead) {
  const B report = testing::message(
      61, 3, testing::tagReport(0xA0, 2, 3, 1024, -6744, 1'700'000'000'001'500ull));
  // Byte by byte, the first fields: header, TagReportData header, EPC-96 TV.
  ASSERT_EQ(report.size(), 72u);
  EXPECT_EQ(B(report.begin(), report.begin() + 15),
            (B{0x04, 0x3D, 0, 0, 0, 72, 0, 0, 0, 3, 0x00, 0xF0, 0x00, 62, 0x8D}));
  auto reports = decodeRoAccessReport(parse(report));
  ASSERT_TRUE(reports.has_value()) << reports.error().message;
  ASSERT_EQ(reports->size(), 1u);
  const TagReport& r = reports->front();
  EXPECT_EQ(r.epc_bits, 96u);
  EXPECT_EQ(r.antenna_id, 2);
  EXPECT_EQ(r.channel_index, 3);
  EXPECT_EQ(r.peak_rssi_dbm, -67);
  EXPECT_EQ(r.impinj_phase, 1024);
  EXPECT_EQ(r.impinj_rssi_cdbm, -6744);
  const std::vector<double> channels{902.75e6, 903.25e6, 903.75e6};
  DropCounts drops;
  auto read = toTagRead(r, channels, {1'700'000'000'000'000ull, 100.0}, 0.0, drops);
  ASSERT_TRUE(read.has_value());
  for (int i = 0; i < 12; ++i) EXPECT_EQ(read->epc[i], 0xA0 + i);
  EXPECT_EQ(read->antenna, 2);
  EXPECT_DOUBLE_EQ(read->frequency_hz, 903.75e6);
  EXPECT_DOUBLE_EQ(read->phase_rad, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(read->rssi_dbm, -67.44);
  EXPECT_NEAR(read->stamp_s, 100.0015, 1e-9);
  EXPECT_EQ(drops.total(), 0u);
}

TEST(LlrpCodec, CountsReportsThatCannotBecomeReads) {
  const std::vector<double> channels{902.75e6};
  DropCounts drops;
  TagReport no_phase;
  no_phase.epc = B(12, 1);
  no_phase.epc_bits = 96;
  no_phase.antenna_id = 1;
  no_phase.channel_index = 1;
  EXPECT_FALSE(toTagRead(no_phase, channels, {}, 0.0, drops));
  TagReport short_epc = no_phase;
  short_epc.epc = B(8, 1);
  short_epc.epc_bits = 64;
  short_epc.impinj_phase = 1;
  EXPECT_FALSE(toTagRead(short_epc, channels, {}, 0.0, drops));
  TagReport bad_channel = no_phase;
  bad_channel.impinj_phase = 1;
  bad_channel.channel_index = 2;
  EXPECT_FALSE(toTagRead(bad_channel, channels, {}, 0.0, drops));
  EXPECT_EQ(drops.no_phase, 1u);
  EXPECT_EQ(drops.non_epc96, 1u);
  EXPECT_EQ(drops.unknown_channel, 1u);
  // EPCData of 64 bits decodes (and is then skipped by the mapping).
  const B epc64 = tlv(241, cat({u16(64), B(8, 0xEE)}));
  auto reports = decodeRoAccessReport(parse(testing::message(61, 1, tlv(240, epc64))));
  ASSERT_TRUE(reports.has_value());
  EXPECT_EQ(reports->front().epc_bits, 64u);
}

TEST(LlrpCodec, DecodesCapabilities) {
  auto caps = decodeCapabilities(parse(testing::capabilitiesResponse(1, 4)));
  ASSERT_TRUE(caps.has_value()) << caps.error().message;
  EXPECT_EQ(caps->max_antennas, 4);
  ASSERT_EQ(caps->power_levels.size(), 3u);
  EXPECT_EQ(caps->power_levels[2].index, 3);
  EXPECT_DOUBLE_EQ(caps->power_levels[2].power_dbm, 30.0);
  EXPECT_EQ(caps->hop_table_id, 1);
  EXPECT_EQ(caps->channel_hz, (std::vector<double>{902.75e6, 903.25e6, 903.75e6}));
}

TEST(LlrpCodec, StatusErrorNamesMessageCodeAndDescription) {
  const Message m = parse(testing::message(13, 2, testing::status(101, "bad power index")));
  auto ok = checkResponse(m);
  ASSERT_FALSE(ok.has_value());
  EXPECT_EQ(ok.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(ok.error().message.find("SET_READER_CONFIG_RESPONSE"), std::string::npos);
  EXPECT_NE(ok.error().message.find("M_FieldError (101)"), std::string::npos);
  EXPECT_NE(ok.error().message.find("bad power index"), std::string::npos);
  EXPECT_TRUE(checkResponse(parse(testing::message(13, 2, testing::status(0)))).has_value());
}

TEST(LlrpCodec, RejectsMalformedFrames) {
  EXPECT_NE(parseError({0x04, 0x3E, 0, 0, 0, 9, 0, 0, 0, 7}).find("length 9"), std::string::npos);
  EXPECT_NE(parseError({0x04, 0x3E, 0x7F, 0, 0, 0, 0, 0, 0, 7}).find("length"), std::string::npos);
  EXPECT_NE(parseError({0x0C, 0x3E, 0, 0, 0, 10, 0, 0, 0, 7}).find("version 3"), std::string::npos);
  EXPECT_FALSE(decodeHeader(B{0x04, 0x3E, 0}).has_value());
}

TEST(LlrpCodec, RejectsMalformedParameters) {
  auto error = [](const B& body) {
    auto r = decodeRoAccessReport(parse(testing::message(61, 1, body)));
    EXPECT_FALSE(r.has_value());
    return r ? std::string() : r.error().message;
  };
  // A parameter longer than its message, a length below its header, a cut-off header.
  EXPECT_NE(error(cat({u16(240), u16(40), B(4, 0)})).find("longer than"), std::string::npos);
  EXPECT_NE(error(cat({u16(240), u16(2)})).find("below its 4-byte header"), std::string::npos);
  EXPECT_NE(error(B{0x00, 0xF0}).find("cut off"), std::string::npos);
  // A TV type of unknown size, and a TV value cut off.
  EXPECT_NE(error(tlv(240, B{0xE3, 1, 2})).find("no known size"), std::string::npos);
  EXPECT_NE(error(tlv(240, B{0x8D, 1, 2})).find("needs 12 bytes"), std::string::npos);
  // EPCData claiming more bits than it carries, an Impinj parameter too short.
  EXPECT_NE(error(tlv(240, tlv(241, cat({u16(96), B(4, 0)})))).find("EPCData"), std::string::npos);
  EXPECT_NE(error(tlv(240, cat({B{0x8D}, B(12, 0), tlv(1023, cat({u32(25882), u32(56)}))})))
                .find("ImpinjRFPhaseAngle"),
            std::string::npos);
  EXPECT_NE(error(tlv(240, B{0x81, 0, 1})).find("no EPC"), std::string::npos);
  // Nesting beyond the limit.
  auto deep = splitParams(B{}, kMaxNestingDepth + 1);
  ASSERT_FALSE(deep.has_value());
  EXPECT_NE(deep.error().message.find("nested deeper"), std::string::npos);
  // A status description longer than its parameter.
  auto status = decodeStatus(parse(testing::message(13, 1, tlv(287, cat({u16(0), u16(50)})))));
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("description"), std::string::npos);
}

TEST(LlrpCodec, DecodesReaderEvents) {
  auto attempt = decodeReaderEvent(parse(testing::readerEvent(tlv(256, u16(2)))));
  ASSERT_TRUE(attempt.has_value());
  EXPECT_EQ(attempt->connection_attempt, 2);
  auto antenna = decodeReaderEvent(parse(testing::readerEvent(tlv(255, cat({B{0}, u16(3)})))));
  ASSERT_TRUE(antenna.has_value());
  ASSERT_TRUE(antenna->antenna.has_value());
  EXPECT_EQ(antenna->antenna->id, 3);
  EXPECT_FALSE(antenna->antenna->connected);
  auto level = decodeReaderEvent(parse(testing::readerEvent(tlv(250, B{85}))));
  ASSERT_TRUE(level.has_value());
  EXPECT_EQ(level->buffer_fill_percent, 85);
  EXPECT_FALSE(decodeReaderEvent(parse(testing::readerEvent(tlv(255, B{0})))).has_value());
}

}  // namespace
}  // namespace rfgrasp::drivers::llrp
