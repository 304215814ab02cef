// The emulator against a raw client: connection, capabilities, the full inventory setup and
// its reports, refusals and error statuses, malformed input, keepalives, and a simulated cell.

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "sim/drivers/sim_cell.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"
#include "sim/llrp_emulator/test/llrp_fixture.hpp"

namespace rfgrasp::sim::llrp_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

hw::TagRead read(std::uint8_t last_epc_byte, int antenna, int channel, double phase_rad,
                 double rssi_dbm, double stamp_s) {
  hw::TagRead r;
  r.epc = {0x30, 0x34, 0x25, 0x7B, 0, 0, 0, 0, 0, 0, 0, last_epc_byte};
  r.antenna = antenna;
  r.frequency_hz = 902.75e6 + 500e3 * channel;
  r.phase_rad = phase_rad;
  r.rssi_dbm = rssi_dbm;
  r.stamp_s = stamp_s;
  return r;
}

double circularDistance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), kTwoPi);
  return std::min(d, kTwoPi - d);
}

using LlrpEmulatorTest = LlrpFixture;

TEST_F(LlrpEmulatorTest, ConnectSendsASuccessfulConnectionAttemptEvent) {
  start();
  auto c = TestClient::connect(emu_->port());
  ASSERT_TRUE(c);
  auto m = c->receive();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->version, 1);
  EXPECT_EQ(m->type, 63);
  const auto data = params(m->body);
  ASSERT_EQ(data.size(), 1u);
  ASSERT_EQ(data[0].type, 246);
  const auto events = params(data[0].value);
  const RawParam* stamp = find(events, 128);
  ASSERT_TRUE(stamp);
  EXPECT_GT(rd64(stamp->value, 0), 1'600'000'000'000'000ull);  // microseconds, after 2020
  const RawParam* attempt = find(events, 256);
  ASSERT_TRUE(attempt);
  EXPECT_EQ(rd16(attempt->value, 0), 0);  // success
  EXPECT_TRUE(eventually([&] { return emu_->connected(); }));
}

TEST_F(LlrpEmulatorTest, CapabilitiesDescribeTheBackingReaderAndChannelPlan) {
  options_.channel_plan = {865.7e6, 600e3, 4};
  start();
  auto c = connect();
  Bytes all{0};
  const RawMessage r = request(*c, 1, all, 11);
  EXPECT_EQ(statusCode(r), 0);
  const auto ps = params(r.body);
  const RawParam* general = find(ps, 137);
  ASSERT_TRUE(general);
  EXPECT_EQ(rd16(general->value, 0), 4);  // antennas
  ASSERT_TRUE(find(ps, 142));
  const RawParam* regulatory = find(ps, 143);
  ASSERT_TRUE(regulatory);
  const auto band_list = params(std::span(regulatory->value).subspan(4));
  const RawParam* band = find(band_list, 144);
  ASSERT_TRUE(band);
  const auto band_ps = params(band->value);
  std::vector<std::int16_t> powers;
  for (const auto& p : band_ps) {
    if (p.type == 145) powers.push_back(static_cast<std::int16_t>(rd16(p.value, 2)));
  }
  ASSERT_EQ(powers.size(), 81u);  // 10..30 dBm in 0.25 dB
  EXPECT_EQ(powers.front(), 1000);
  EXPECT_EQ(powers.back(), 3000);
  const RawParam* info = find(band_ps, 146);
  ASSERT_TRUE(info);
  const auto hop_list = params(std::span(info->value).subspan(1));
  const RawParam* hop = find(hop_list, 147);
  ASSERT_TRUE(hop);
  ASSERT_EQ(rd16(hop->value, 2), 4);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rd32(hop->value, 4 + 4 * i), static_cast<std::uint32_t>(865700 + 600 * i));
  }
  EXPECT_TRUE(find(band_ps, 328));  // the Gen2 RF mode table
  const RawParam* air = find(ps, 327);
  EXPECT_TRUE(air);
  // PerAntennaAirProtocol: EPCGlobalClass1Gen2 (1) on each antenna.
  const auto general_ps = params(std::span(general->value).subspan(14 + rd16(general->value, 12)));
  int gen2_antennas = 0;
  for (const auto& p : general_ps) gen2_antennas += p.type == 140 && p.value[4] == 1;
  EXPECT_EQ(gen2_antennas, 4);
}

TEST_F(LlrpEmulatorTest, FullSetupReportsTheBackingReadsExactly) {
  reader_.push({read(1, 1, 6, 6.282, -55.4, 12.345678), read(2, 2, 10, 2.0, -40.0, 12.36),
                read(3, 3, 49, 1.0, -60.6, 12.4)});
  start();
  auto c = connect();
  enableExtensions(*c);
  const Bytes config =
      cat({antennaConfiguration(1), antennaConfiguration(3),
           reportSpec(2, 0, kSelectAntennaChannelRssiFirstSeen | 0x8000), keepaliveSpec(0)});
  EXPECT_EQ(statusCode(request(*c, 3, setReaderConfig(true, config), 13)), 0);
  RoSpecShape shape;
  shape.id = 42;
  shape.stop = 1;
  shape.duration_ms = 100;
  shape.antennas = {1, 3};
  addAndEnable(*c, shape);
  EXPECT_EQ(state(42), LlrpRoSpecState::kInactive);
  EXPECT_EQ(statusCode(request(*c, 22, roSpecId(42), 32)), 0);

  auto report = c->receiveType(61);
  ASSERT_TRUE(report);
  const auto tags = tagReports(*report);
  ASSERT_EQ(tags.size(), 2u);  // antenna 2 is not in the AISpec
  const hw::TagRead expected[] = {read(1, 1, 6, 6.282, -55.4, 12.345678),
                                  read(3, 3, 49, 1.0, -60.6, 12.4)};
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& t = tags[i];
    const auto& e = expected[i];
    EXPECT_EQ(t.epc, Bytes(e.epc.begin(), e.epc.end()));
    EXPECT_EQ(t.antenna, e.antenna);
    EXPECT_EQ(t.rospec_id, 42u);
    ASSERT_TRUE(t.channel);
    EXPECT_DOUBLE_EQ(902.75e6 + 500e3 * (*t.channel - 1), e.frequency_hz);
    ASSERT_TRUE(t.phase);
    EXPECT_LT(*t.phase, 4096);
    EXPECT_LE(circularDistance(*t.phase * kTwoPi / 4096.0, e.phase_rad), kTwoPi / 4096.0);
    EXPECT_EQ(t.rssi_dbm, static_cast<std::int8_t>(std::lround(e.rssi_dbm)));
    EXPECT_EQ(t.impinj_rssi_cdbm, static_cast<std::int16_t>(std::lround(e.rssi_dbm * 100)));
    EXPECT_EQ(t.first_seen_us, static_cast<std::uint64_t>(std::llround(e.stamp_s * 1e6)));
  }
  // The duration trigger ends the ROSpec; it waits, inactive, for the next START.
  EXPECT_TRUE(eventually([&] { return state(42) == LlrpRoSpecState::kInactive; }));
  const auto types = emu_->receivedMessageTypes();
  EXPECT_EQ(types, (std::vector<std::uint16_t>{1023, 3, 20, 24, 22}));
}

TEST_F(LlrpEmulatorTest, UponNTagsReportsAsReadsArriveUntilStopped) {
  for (int i = 0; i < 200; ++i) reader_.push({read(7, 1 + i % 4, i % 50, 0.5, -50.0, i * 0.02)});
  start();
  auto c = connect();
  enableExtensions(*c);
  RoSpecShape shape;
  shape.report = reportSpec(1, 1, kSelectAntennaChannelRssiFirstSeen, false);
  addAndEnable(*c, shape);
  EXPECT_EQ(statusCode(request(*c, 22, roSpecId(1), 32)), 0);
  for (int i = 0; i < 3; ++i) {
    auto report = c->receiveType(61);
    ASSERT_TRUE(report);
    const auto tags = tagReports(*report);
    ASSERT_EQ(tags.size(), 1u);
    EXPECT_FALSE(tags[0].phase);  // the Impinj switches are off in this report spec
    EXPECT_TRUE(tags[0].antenna);
  }
  EXPECT_EQ(state(1), LlrpRoSpecState::kActive);
  EXPECT_EQ(statusCode(request(*c, 23, roSpecId(1), 33)), 0);
  EXPECT_EQ(state(1), LlrpRoSpecState::kInactive);
  EXPECT_EQ(statusCode(request(*c, 25, roSpecId(1), 35)), 0);
  EXPECT_EQ(state(1), LlrpRoSpecState::kDisabled);
  EXPECT_EQ(statusCode(request(*c, 21, roSpecId(0), 31)), 0);
  EXPECT_TRUE(emu_->roSpecs().empty());
}

TEST_F(LlrpEmulatorTest, SecondClientIsRefusedAndTheFirstKeepsServing) {
  start();
  auto first = connect();
  auto second = TestClient::connect(emu_->port());
  ASSERT_TRUE(second);
  auto m = second->receive();
  ASSERT_TRUE(m);
  ASSERT_EQ(m->type, 63);
  const auto data = params(m->body);
  ASSERT_FALSE(data.empty());
  const auto events = params(data[0].value);
  const RawParam* attempt = find(events, 256);
  ASSERT_TRUE(attempt);
  EXPECT_NE(rd16(attempt->value, 0), 0);
  EXPECT_TRUE(second->closedByPeer());
  EXPECT_EQ(statusCode(request(*first, 1, Bytes{0}, 11)), 0);
}

TEST_F(LlrpEmulatorTest, BadRequestsGetErrorStatuses) {
  start();
  auto c = connect();
  // ROSpecs that do not exist, or are not in the state the command needs.
  EXPECT_NE(statusCode(request(*c, 22, roSpecId(5), 32)), 0);
  EXPECT_NE(statusCode(request(*c, 24, roSpecId(5), 34)), 0);
  EXPECT_NE(statusCode(request(*c, 21, roSpecId(5), 31)), 0);
  RoSpecShape shape;
  shape.id = 5;
  EXPECT_EQ(statusCode(request(*c, 20, addRoSpec(shape), 30)), 0);
  EXPECT_NE(statusCode(request(*c, 20, addRoSpec(shape), 30)), 0);  // duplicate
  EXPECT_NE(statusCode(request(*c, 22, roSpecId(5), 32)), 0);       // disabled
  EXPECT_NE(statusCode(request(*c, 23, roSpecId(5), 33)), 0);       // not active
  // Antennas the reader lacks, in an AISpec and in the reader config.
  RoSpecShape bad = shape;
  bad.id = 6;
  bad.antennas = {9};
  const RawMessage r = request(*c, 20, addRoSpec(bad), 30);
  EXPECT_EQ(statusCode(r), 100);  // M_ParameterError, with a ParameterError and a description
  const auto body = params(r.body);
  const RawParam* status = find(body, 287);
  ASSERT_TRUE(status);
  const std::uint16_t description_bytes = rd16(status->value, 2);
  EXPECT_GT(description_bytes, 0);
  const auto details = params(std::span(status->value).subspan(4 + description_bytes));
  EXPECT_TRUE(find(details, 289));
  EXPECT_NE(statusCode(request(*c, 3, setReaderConfig(false, antennaConfiguration(9)), 13)), 0);
  // The Impinj selector before IMPINJ_ENABLE_EXTENSIONS; an LLRP 1.1 report trigger.
  EXPECT_NE(statusCode(request(*c, 3, setReaderConfig(false, reportSpec(1, 1, 0x1E00)), 13)), 0);
  EXPECT_NE(statusCode(request(*c, 3, setReaderConfig(false, reportSpec(5, 1, 0, false)), 13)), 0);
  // A periodic start trigger is not served; ROSpecID 0 is reserved.
  RoSpecShape periodic = shape;
  periodic.id = 7;
  periodic.start = 2;
  EXPECT_NE(statusCode(request(*c, 20, addRoSpec(periodic), 30)), 0);
  RoSpecShape zero = shape;
  zero.id = 0;
  EXPECT_NE(statusCode(request(*c, 20, addRoSpec(zero), 30)), 0);
  EXPECT_EQ(emu_->roSpecs().size(), 1u);
}

TEST_F(LlrpEmulatorTest, MalformedInputGetsErrorMessagesAndNoCrash) {
  start();
  auto c = connect();
  ASSERT_TRUE(c->send(999, 1));
  auto e = c->receiveType(100);
  ASSERT_TRUE(e);
  EXPECT_EQ(statusCode(*e), 109);  // M_UnsupportedMessage
  EXPECT_EQ(e->id, 1u);
  // Version 2.
  ASSERT_TRUE(c->sendRaw({0x08, 0x01, 0, 0, 0, 10, 0, 0, 0, 2}));
  e = c->receiveType(100);
  ASSERT_TRUE(e);
  EXPECT_EQ(statusCode(*e), 110);  // M_UnsupportedVersion
  // A parameter whose length runs past the message: the response says so.
  const Bytes overrun = {0x80, 0x00, 0xDE, 0x00, 0x40, 0x00, 0x01};
  EXPECT_EQ(statusCode(request(*c, 3, overrun, 13)), 100);
  EXPECT_NE(statusCode(request(*c, 20, Bytes{0x00, 0xB1, 0x00}, 30)), 0);
  // A header whose length is below the header's own.
  ASSERT_TRUE(c->sendRaw({0x04, 0x01, 0, 0, 0, 4, 0, 0, 0, 3}));
  e = c->receiveType(100);
  ASSERT_TRUE(e);
  EXPECT_NE(statusCode(*e), 0);
  // Still serving.
  EXPECT_EQ(statusCode(request(*c, 1, Bytes{0}, 11)), 0);
}

TEST_F(LlrpEmulatorTest, KeepalivesComeAtThePeriodAndCloseConnectionCloses) {
  start();
  auto c = connect();
  EXPECT_EQ(statusCode(request(*c, 3, setReaderConfig(false, keepaliveSpec(50)), 13)), 0);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(c->receiveType(62));
  ASSERT_TRUE(c->receiveType(62));
  ASSERT_TRUE(c->send(72, 9));  // KEEPALIVE_ACK: accepted without an answer
  ASSERT_TRUE(c->receiveType(62));
  EXPECT_GT(secondsSince(t0), 0.1);
  EXPECT_EQ(statusCode(request(*c, 14, {}, 4)), 0);
  EXPECT_TRUE(c->closedByPeer());
  EXPECT_TRUE(eventually([&] { return !emu_->connected(); }));
}

TEST(LlrpEmulatorSimCellTest, ServesTheSimulatedCellsReads) {
  auto robot = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                           "/configs/robots/ur5e_cell.urdf");
  ASSERT_TRUE(robot);
  const Scene scene = testing::oneBoxScene("llrp-emulator-test");
  SimCellOptions cell_options;
  auto cell = SimCell::create(scene, *robot, cell_options);
  ASSERT_TRUE(cell) << cell.error().message;
  LlrpEmulatorOptions options;
  options.port = 0;
  const auto& rf = cell_options.rf;
  options.channel_plan = {rf.first_channel_hz, rf.channel_spacing_hz, rf.channel_count};
  auto emu = LlrpEmulator::start((*cell)->rfReader(), options);
  ASSERT_TRUE(emu) << emu.error().message;
  auto c = TestClient::connect((*emu)->port());
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->receiveType(63));
  RoSpecShape shape;
  shape.start = 1;  // immediate: ENABLE starts it
  shape.stop = 1;
  shape.duration_ms = 300;
  shape.report = reportSpec(2, 0, kSelectAntennaChannelRssiFirstSeen, false);
  ASSERT_TRUE(c->send(20, 1, addRoSpec(shape)));
  ASSERT_TRUE(c->send(24, 2, roSpecId(1)));
  auto report = c->receiveType(61, 5.0);
  ASSERT_TRUE(report);
  const auto tags = tagReports(*report);
  ASSERT_FALSE(tags.empty());
  const std::string epc_hex = testing::kOneBoxEpc;
  for (const auto& t : tags) {
    std::string hex;
    for (auto b : t.epc) hex += fmt::format("{:02X}", b);
    EXPECT_EQ(hex, epc_hex);
    ASSERT_TRUE(t.antenna && t.channel);
    EXPECT_GE(*t.antenna, 1);
    EXPECT_LE(*t.antenna, static_cast<int>((*cell)->rfReader().antennas().size()));
    EXPECT_GE(*t.channel, 1);
    EXPECT_LE(*t.channel, rf.channel_count);
  }
}

}  // namespace
}  // namespace rfgrasp::sim::llrp_test
