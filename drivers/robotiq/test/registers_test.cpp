#include "drivers/robotiq/registers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace rfgrasp::drivers::robotiq {
namespace {

TEST(RobotiqRegistersTest, EncodesTheManualsRequests) {
  // The data bytes of the manual's example frames: clear, activate, close at full speed/force.
  EXPECT_EQ(encode(Request{}), (std::array<std::uint16_t, 3>{0x0000, 0x0000, 0x0000}));
  Request act;
  act.activate = true;
  EXPECT_EQ(encode(act), (std::array<std::uint16_t, 3>{0x0100, 0x0000, 0x0000}));
  Request close = act;
  close.go_to = true;
  close.position = 0xFF;
  close.speed = 0xFF;
  close.force = 0xFF;
  EXPECT_EQ(encode(close), (std::array<std::uint16_t, 3>{0x0900, 0x00FF, 0xFFFF}));
  Request release;
  release.activate = release.auto_release = release.release_open = true;
  release.position = 0x12;
  release.speed = 0x34;
  release.force = 0x56;
  EXPECT_EQ(encode(release), (std::array<std::uint16_t, 3>{0x3100, 0x0012, 0x3456}));
}

TEST(RobotiqRegistersTest, DecodesTheManualsStatusReplies) {
  // Opening completed: gACT 1, gGTO 1, gSTA 3, gOBJ 3; position 13 (the software limit).
  const std::vector<std::uint16_t> opened{0xF900, 0x0000, 0x0D00};
  auto s = decodeStatus(opened);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_TRUE(s->activated);
  EXPECT_TRUE(s->go_to);
  EXPECT_TRUE(s->activationComplete());
  EXPECT_EQ(s->objectStatus(), ObjectStatus::kAtRequested);
  EXPECT_EQ(s->fault, 0);
  EXPECT_EQ(s->position_echo, 0);
  EXPECT_EQ(s->position, 0x0D);
  EXPECT_EQ(s->current, 0);
  // Grasp completed on an object at 189/255.
  const std::vector<std::uint16_t> grasped{0xB900, 0x00FF, 0xBD00};
  s = decodeStatus(grasped);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->objectStatus(), ObjectStatus::kContactClosing);
  EXPECT_EQ(s->position_echo, 0xFF);
  EXPECT_EQ(s->position, 0xBD);
  // Activation in progress, a controller fault 0xA and gFLT 0x0E, 120 mA.
  const std::vector<std::uint16_t> faulted{0x1100, 0xAE00, 0x000C};
  s = decodeStatus(faulted);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->activation, static_cast<std::uint8_t>(Activation::kInProgress));
  EXPECT_FALSE(s->go_to);
  EXPECT_EQ(s->fault, fault::kOvercurrent);
  EXPECT_EQ(s->controller_fault, 0x0A);
  EXPECT_DOUBLE_EQ(s->current_a(), 0.12);
  EXPECT_EQ(describeFault(*s), "gFLT 0x0E (overcurrent triggered), controller fault kFLT 0xA");
}

TEST(RobotiqRegistersTest, StatusOfTheWrongLengthIsAParseError) {
  const std::vector<std::uint16_t> two{0xF900, 0x0000};
  auto s = decodeStatus(two);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kParse);
  EXPECT_NE(s.error().message.find("got 2"), std::string::npos);
  EXPECT_FALSE(decodeStatus(std::vector<std::uint16_t>(4)));
  EXPECT_FALSE(decodeStatus({}));
}

TEST(RobotiqRegistersTest, NamesEveryDocumentedFaultCode) {
  EXPECT_EQ(faultName(0x00), "no fault");
  for (std::uint8_t code : {0x05, 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C, 0x0D, 0x0E, 0x0F}) {
    EXPECT_NE(faultName(code), "undocumented fault code") << int{code};
  }
  EXPECT_EQ(faultName(0x01), "undocumented fault code");
  EXPECT_EQ(faultName(0x0D), "activation fault; check that nothing blocks the fingers");
  Status ok;
  EXPECT_EQ(describeFault(ok), "");
}

TEST(RobotiqRegistersTest, MapsForceSpeedAndWidthLinearlyOverTheManualsRanges) {
  EXPECT_EQ(forceToCount(20.0), 0);
  EXPECT_EQ(forceToCount(235.0), 255);
  EXPECT_EQ(forceToCount(127.5), 128);  // the middle of the range (127.5 rounds up)
  EXPECT_EQ(forceToCount(5.0), 0);
  EXPECT_EQ(forceToCount(1e9), 255);
  EXPECT_DOUBLE_EQ(countToForce_n(0), 20.0);
  EXPECT_DOUBLE_EQ(countToForce_n(255), 235.0);
  EXPECT_EQ(speedToCount(0.02), 0);
  EXPECT_EQ(speedToCount(0.15), 255);
  EXPECT_DOUBLE_EQ(countToSpeed_m_s(255), 0.15);
  EXPECT_NEAR(countToSpeed_m_s(51), 0.046, 1e-12);
  EXPECT_EQ(widthToCount(0.085), 0);
  EXPECT_EQ(widthToCount(0.0), 255);
  EXPECT_EQ(widthToCount(0.04), 135);
  EXPECT_DOUBLE_EQ(countToWidth_m(0), 0.085);
  EXPECT_DOUBLE_EQ(countToWidth_m(255), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(forceToCount(nan), 0);
  EXPECT_EQ(speedToCount(nan), 0);
  EXPECT_EQ(widthToCount(nan), 255);
  for (int c = 0; c < 256; ++c) {
    const auto count = static_cast<std::uint8_t>(c);
    EXPECT_EQ(forceToCount(countToForce_n(count)), count);
    EXPECT_EQ(speedToCount(countToSpeed_m_s(count)), count);
    EXPECT_EQ(widthToCount(countToWidth_m(count)), count);
  }
}

}  // namespace
}  // namespace rfgrasp::drivers::robotiq
