// The LLRP driver against the reader emulator (sim/llrp_emulator), which shares no code with it:
// reads cross the real protocol and come back as the backing reader made them.
#include "sim/llrp_emulator/llrp_emulator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/geometry/pose.hpp"
#include "core/hw/testing/fakes.hpp"
#include "drivers/llrp/llrp_reader.hpp"

namespace rfgrasp::drivers::llrp {
namespace {

hw::TagRead read(int antenna, double frequency_hz, double phase_rad, double stamp_s) {
  hw::TagRead r;
  for (int i = 0; i < 12; ++i) r.epc[i] = static_cast<std::uint8_t>(0x30 + i);
  r.antenna = antenna;
  r.frequency_hz = frequency_hz;
  r.phase_rad = phase_rad;
  r.rssi_dbm = -61.25;
  r.stamp_s = stamp_s;
  return r;
}

class LlrpEmulatorDriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    backing_.push({read(1, 903.25e6, 1.0, 0.010), read(2, 910.75e6, 4.0, 0.020)});
    sim::LlrpEmulatorOptions eo;
    eo.port = 0;
    auto emu = sim::LlrpEmulator::start(backing_, eo);
    ASSERT_TRUE(emu) << emu.error().message;
    emu_ = std::move(*emu);
    options_.host = "127.0.0.1";
    options_.port = emu_->port();
    options_.antennas = backing_.antennas();
    options_.keepalive_period_s = 0.05;
  }
  hw::testing::FakeRfReader backing_{{hw::AntennaInfo{1, geometry::Pose::Identity()},
                                      hw::AntennaInfo{2, geometry::Pose::Identity()}}};
  std::unique_ptr<sim::LlrpEmulator> emu_;
  LlrpReaderOptions options_;
};

TEST_F(LlrpEmulatorDriverTest, ReadsComeBackWithTheirAntennaChannelAndPhase) {
  auto reader = LlrpReader::connect(options_);
  ASSERT_TRUE(reader) << reader.error().message;
  auto reads = (*reader)->readCycle(0.3);
  ASSERT_TRUE(reads) << reads.error().message;
  ASSERT_EQ(reads->size(), 2u);
  const auto& a = (*reads)[0];
  EXPECT_EQ(a.epc[0], 0x30);
  EXPECT_EQ(a.epc[11], 0x3B);
  EXPECT_EQ(a.antenna, 1);
  EXPECT_DOUBLE_EQ(a.frequency_hz, 903.25e6);  // channel 2 of the hop table
  EXPECT_NEAR(a.phase_rad, 1.0, 2 * geometry::kPi / 4096);
  EXPECT_NEAR(a.rssi_dbm, -61.25, 0.01);
  const auto& b = (*reads)[1];
  EXPECT_EQ(b.antenna, 2);
  EXPECT_DOUBLE_EQ(b.frequency_hz, 910.75e6);
  EXPECT_NEAR(b.phase_rad, 4.0, 2 * geometry::kPi / 4096);
  EXPECT_NEAR(b.stamp_s - a.stamp_s, 0.010, 1e-6);
}

TEST_F(LlrpEmulatorDriverTest, KeepalivesThatQueuedUpBetweenCyclesAreNotADeadLink) {
  auto reader = LlrpReader::connect(options_);
  ASSERT_TRUE(reader) << reader.error().message;
  ASSERT_TRUE((*reader)->readCycle(0.1));
  // Idle for many keepalive periods: nobody reads, the keepalives wait in the socket.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  auto next = (*reader)->readCycle(0.1);
  EXPECT_TRUE(next) << next.error().message;
}

TEST_F(LlrpEmulatorDriverTest, AnUnpluggedAntennaIsReportedAndADroppedLinkReconnects) {
  auto reader = LlrpReader::connect(options_);
  ASSERT_TRUE(reader) << reader.error().message;
  ASSERT_TRUE(emu_->setAntennaConnected(2, false));
  ASSERT_TRUE((*reader)->readCycle(0.2));
  EXPECT_EQ((*reader)->disconnectedAntennas(), std::vector<int>{2});
  emu_->dropConnection();
  auto failed = (*reader)->readCycle(0.2);
  ASSERT_FALSE(failed);
  EXPECT_EQ(failed.error().code, ErrorCode::kUnavailable);
  auto again = (*reader)->readCycle(0.2);
  EXPECT_TRUE(again) << again.error().message;
}

}  // namespace
}  // namespace rfgrasp::drivers::llrp
