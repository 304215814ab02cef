#include "core/rf/locate.hpp"

#include <gtest/gtest.h>

#include "core/rf/test/rf_test_cell.hpp"

namespace rfgrasp::rf {
namespace {

using testing::epcOf;
using testing::poseAt;

class FixTest : public ::testing::Test {
 protected:
  FixTest() : cell(sim::RfChannelConfig::defaults()) {}

  // The channel's cycles, counted.
  ReadCycleFn reader() {
    return [this](double duration_s) {
      ++cycles;
      return cell.channel->readCycle(duration_s);
    };
  }

  testing::SimCell cell;
  int cycles = 0;
  const hw::Epc target = epcOf(77);
  const hw::Epc other = epcOf(78);
};

TEST_F(FixTest, AConfidentFirstWindowIsTheFix) {
  cell.channel->setTags({{target, poseAt({0.62, 0.05, 0.02}), std::nullopt}});
  ReadPlan plan;
  plan.confident_sigma_m = 1.0;  // any fix is confident
  auto fix = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_TRUE(fix.has_value()) << fix.error().message;
  EXPECT_EQ(fix->windows, 1);
  EXPECT_GE(fix->estimate.read_count, plan.min_reads);
  EXPECT_DOUBLE_EQ(fix->read_s, cycles * plan.cycle_s);
  EXPECT_LT((fix->estimate.p_W - geometry::Vec3(0.62, 0.05, 0.02)).norm(), 0.01);
}

TEST_F(FixTest, AFixThatIsNotConfidentLocatesWithTheReadsOfMoreWindows) {
  cell.channel->setTags({{target, poseAt({0.62, 0.05, 0.02}), std::nullopt}});
  ReadPlan plan;
  plan.min_reads = 300;
  plan.confident_sigma_m = 0.0;  // never confident: every window is read
  plan.max_windows = 3;
  auto fix = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_TRUE(fix.has_value()) << fix.error().message;
  EXPECT_EQ(fix->windows, 3);
  // All three windows' reads, each window at least min_reads of them.
  EXPECT_GE(fix->estimate.read_count, 3 * plan.min_reads);
  EXPECT_LT((fix->estimate.p_W - geometry::Vec3(0.62, 0.05, 0.02)).norm(), 0.01);

  // With the gate at the fix's own sigma, one window is enough.
  plan.confident_sigma_m = 1.0;
  auto one = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->windows, 1);
  EXPECT_LT(one->estimate.read_count, fix->estimate.read_count);
}

TEST_F(FixTest, ATagTheReaderDoesNotHearIsNotFoundAfterOneWindow) {
  cell.channel->setTags({{other, poseAt({0.62, 0.05, 0.02}), std::nullopt}});
  ReadPlan plan;
  plan.window_s = 2.0;
  plan.cycle_s = 0.5;
  auto fix = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_FALSE(fix.has_value());
  EXPECT_EQ(fix.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(fix.error().message, "no reads in 2 s");
  EXPECT_EQ(cycles, 4);  // one window of 2 s in 0.5 s cycles, and no second
}

TEST_F(FixTest, AReaderFaultIsPassedOnAndABadPlanIsNamed) {
  const ReadCycleFn broken = [](double) -> Expected<std::vector<hw::TagRead>> {
    return fail(ErrorCode::kUnavailable, "reader: no answer on port 5084");
  };
  auto fault = locateTag(*cell.localizer, target, broken, ReadPlan{});
  ASSERT_FALSE(fault.has_value());
  EXPECT_EQ(fault.error().code, ErrorCode::kUnavailable);
  EXPECT_EQ(fault.error().message, "reader: no answer on port 5084");

  ReadPlan plan;
  plan.max_windows = 0;
  auto bad = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(bad.error().message, "read plan: max_windows: must be >= 1");
  plan = ReadPlan{};
  plan.window_s = 0.1;
  bad = locateTag(*cell.localizer, target, reader(), plan);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().message, "read plan: window_s: must be >= cycle_s");
  EXPECT_EQ(cycles, 0);
}

TEST_F(FixTest, ACancelStopsTheReadingAndLocatesWhatWasRead) {
  cell.channel->setTags({{target, poseAt({0.62, 0.05, 0.02}), std::nullopt}});
  std::atomic<bool> cancel{false};
  const ReadCycleFn read = [&](double duration_s) {
    cancel = true;  // set during the first cycle
    ++cycles;
    return cell.channel->readCycle(duration_s);
  };
  ReadPlan plan;
  plan.confident_sigma_m = 0.0;
  auto fix = locateTag(*cell.localizer, target, read, plan, &cancel);
  ASSERT_TRUE(fix.has_value()) << fix.error().message;
  EXPECT_EQ(cycles, 1);
  EXPECT_EQ(fix->windows, 1);
}

}  // namespace
}  // namespace rfgrasp::rf
