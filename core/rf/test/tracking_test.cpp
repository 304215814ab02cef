#include "core/rf/tracking.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "core/rf/test/rf_test_cell.hpp"

namespace rfgrasp::rf {
namespace {

using geometry::Mat3;
using geometry::Pose;
using geometry::Vec3;
using testing::epcOf;

TagEstimate estimateAt(const Vec3& p, double sigma_m, double stamp_s) {
  TagEstimate e;
  e.epc = epcOf(1);
  e.p_W = p;
  e.Sigma_p = Mat3::Identity() * sigma_m * sigma_m;
  e.first_seen_s = stamp_s - 0.5;
  e.last_seen_s = stamp_s;
  return e;
}

Pose tcpAt(const Vec3& p) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  T.translation() = p;
  return T;
}

TEST(TrackerTest, FusesARestingTagAndRestartsWhenItMoves) {
  Tracker tracker;
  tracker.update(std::vector{estimateAt({0.5, 0.0, 0.02}, 0.004, 1.0)});
  tracker.update(std::vector{estimateAt({0.502, 0.0, 0.02}, 0.004, 2.0)});
  const TagTrack* t = tracker.find(epcOf(1));
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->moves(), 0);
  EXPECT_NEAR(t->p_W().x(), 0.501, 5e-4);
  EXPECT_LT(t->Sigma_p()(0, 0), 0.004 * 0.004);  // two looks are better than one
  tracker.update(std::vector{estimateAt({0.5, 0.0, 0.15}, 0.004, 3.0)});
  EXPECT_EQ(t->moves(), 1);
  EXPECT_DOUBLE_EQ(t->p_W().z(), 0.15);
  EXPECT_EQ(t->history().size(), 3u);
  EXPECT_DOUBLE_EQ(t->lastSeen_s(), 3.0);
  EXPECT_EQ(tracker.find(epcOf(2)), nullptr);
}

TEST(InHandTest, TagThatFollowsTheTcpIsInHand) {
  std::vector<TrackPoint> obs;
  std::vector<Pose> tcp;
  for (int i = 0; i < 3; ++i) {
    const Pose T = tcpAt({0.6, 0.1, 0.05 + 0.06 * i});
    tcp.push_back(T);
    obs.push_back({1.0 * i, T * Vec3(0.004, -0.006, 0.01) + Vec3(0.001 * i, 0.0, -0.001),
                   Mat3::Identity() * 1e-5});
  }
  const auto r = inHand(obs, tcp);
  EXPECT_TRUE(r.in_hand) << r.reason;
  EXPECT_EQ(r.passed, 3);
  EXPECT_TRUE(r.motion_informative);
}

TEST(InHandTest, TagLyingFiveCentimetresBesideIsNot) {
  std::vector<TrackPoint> obs;
  std::vector<Pose> tcp;
  for (int i = 0; i < 3; ++i) {
    tcp.push_back(tcpAt({0.6, 0.1, 0.05 + 0.06 * i}));
    obs.push_back({1.0 * i, Vec3(0.65, 0.1, 0.03), Mat3::Identity() * 1e-5});
  }
  const auto r = inHand(obs, tcp);
  EXPECT_FALSE(r.in_hand) << r.reason;
  EXPECT_GT(r.max_consistency_chi2, 11.34);
  EXPECT_NE(r.reason.find("did not follow"), std::string::npos);
}

TEST(InHandTest, NoMotionOrUncertainEstimatesAreInconclusive) {
  std::vector<TrackPoint> obs;
  std::vector<Pose> tcp;
  for (int i = 0; i < 3; ++i) {
    tcp.push_back(tcpAt({0.6, 0.1, 0.05}));
    obs.push_back({1.0 * i, Vec3(0.6, 0.1, 0.04), Mat3::Identity() * 1e-5});
  }
  auto r = inHand(obs, tcp);
  EXPECT_FALSE(r.in_hand);
  EXPECT_NE(r.reason.find("inconclusive"), std::string::npos) << r.reason;
  InHandConfig static_ok;
  static_ok.require_motion = false;
  EXPECT_TRUE(inHand(obs, tcp, static_ok).in_hand);

  for (auto& o : obs) o.Sigma_p = Mat3::Identity() * 0.1 * 0.1;  // 10 cm: no evidence
  r = inHand(obs, tcp, static_ok);
  EXPECT_FALSE(r.in_hand);
  EXPECT_EQ(r.uninformative, 3);
  EXPECT_NE(r.reason.find("inconclusive"), std::string::npos);

  const auto mismatch = inHand(obs, std::vector<Pose>{tcp[0]});
  EXPECT_FALSE(mismatch.in_hand);
  EXPECT_NE(mismatch.reason.find("3 observations but 1"), std::string::npos);
}

TEST(InHandTest, FromSimulatedReadsDuringALift) {
  testing::SimCell cell(sim::RfChannelConfig::defaults());
  const hw::Epc epc = epcOf(77);
  for (bool held : {true, false}) {
    Tracker tracker;
    std::vector<Pose> tcp;
    for (int i = 0; i < 3; ++i) {
      const Pose T = tcpAt({0.55, -0.15, 0.04 + 0.07 * i});
      const Vec3 p = held ? Vec3(T * Vec3(0.0, 0.01, 0.01)) : Vec3(0.60, -0.15, 0.03);
      auto e = cell.localizer->localize(cell.readTag(epc, p, 3.0));
      ASSERT_TRUE(e.has_value());
      tracker.update(std::vector{*e});
      tcp.push_back(T);
    }
    const TagTrack* track = tracker.find(epc);
    ASSERT_NE(track, nullptr);
    std::vector<TrackPoint> obs(track->history().begin(), track->history().end());
    const auto r = inHand(obs, tcp);
    EXPECT_EQ(r.in_hand, held) << r.reason;
    EXPECT_EQ(track->moves(), held ? 2 : 0);
  }
}

}  // namespace
}  // namespace rfgrasp::rf
