// The policy around the network: attention, crop, choice of the action and the grasp it
// stands for, configuration errors.
#include "plugins/grasp_rf_dqn/dqn_core/dqn_policy.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace rfgrasp::dqn {
namespace {

using geometry::Mat3;
using geometry::Vec3;

TEST(DqnPolicyTest, RfFocusNeedsASeenTag) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  plugin::GraspRequest req;
  req.maps = &maps;
  auto f = focusFor(AttentionKind::kRf, req, {});
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(f.error().message.find("RF location"), std::string::npos);
  req.tag.seen = true;
  req.tag.p_W = Vec3(0.61, 0.01, 0.02);
  f = focusFor(AttentionKind::kRf, req, {});
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->attend);
  EXPECT_TRUE(f->center_W.isApprox(req.tag.p_W));
  plugin::GraspRequest none;
  EXPECT_FALSE(focusFor(AttentionKind::kRf, none, {}));
}

TEST(DqnPolicyTest, ColourFocusFollowsTheTargetColour) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.05, 0.02), Vec3(0.04, 0.04, 0.04));
  plugin::GraspRequest req;
  req.maps = &maps;
  EXPECT_FALSE(focusFor(AttentionKind::kColor, req, {}));  // no colour given
  req.target_color = Vec3(0.1, 0.6, 0.15);
  auto f = focusFor(AttentionKind::kColor, req, {});
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->attend);
  EXPECT_NEAR(f->center_W.x(), 0.6, 0.002);
  EXPECT_NEAR(f->center_W.y(), 0.05, 0.002);
  req.target_color = Vec3(0.7, 0.1, 0.1);  // nothing red: no attention
  f = focusFor(AttentionKind::kColor, req, {});
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->attend);
}

TEST(DqnPolicyTest, PreparedStateMasksTheElevenCentimetreSquare) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  Focus focus;
  focus.center_W = Vec3(0.6, 0.0, 0.0);
  focus.Sigma = Mat3::Identity() * 1e-4;
  PolicyParams p;
  auto s = prepareState(maps, focus, p);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->crop.width_px, 224);
  EXPECT_TRUE(s->input.valid());
  int inside = 0;
  for (auto m : s->mask) inside += m;
  // The focus lies on a pixel corner: 28 centres each side within 5.5 cm (55 px when the focus
  // is on a pixel centre, see attention_test).
  EXPECT_EQ(inside, 56 * 56);
  // Outside the mask the input is the normalised mean (0); inside it shows the block.
  EXPECT_EQ(s->input.depth[s->crop.index(0, 0)], 0.0f);
  EXPECT_NEAR(s->input.depth[s->crop.index(112, 112)], (0.04 - 0.01) / 0.03, 1e-5);
  EXPECT_NEAR(s->input.kernel[s->crop.index(112, 112)], 1.0, 0.01);
  p.crop_px = 100;
  EXPECT_FALSE(prepareState(maps, focus, p));
}

TEST(DqnPolicyTest, BestActionStaysInTheMaskAndMapsToAGrasp) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  Focus focus;
  focus.center_W = Vec3(0.6, 0.0, 0.0);
  PolicyParams p;
  p.crop_px = 64;
  p.mask_side_m = 0.05;
  auto s = prepareState(maps, focus, p);
  ASSERT_TRUE(s);
  QMaps q;
  q.size_px = 64;
  q.q.assign(kRotations * 64 * 64, 0.0f);
  q.q[(5 * 64 + 0) * 64 + 0] = 9.0f;       // outside the mask: ignored
  q.q[(7 * 64 + 30) * 64 + 34] = 0.5f;     // inside
  const Action a = bestAction(q, s->mask);
  EXPECT_EQ(a.rotation, 7);
  EXPECT_EQ(a.row, 30);
  EXPECT_EQ(a.col, 34);
  EXPECT_FLOAT_EQ(maxQ(q, *s), 0.5f);
  const auto d = toDecision(*s, a, p);
  EXPECT_TRUE(d.p_W.head<2>().isApprox(s->crop.pixelCenter_W(30, 34).head<2>()));
  EXPECT_NEAR(d.p_W.z(), 0.04 - p.grasp_depth_m, 1e-6);  // on the block
  EXPECT_NEAR(d.yaw_rad, graspYaw(7), 1e-12);
  EXPECT_NEAR(d.yaw_rad, rotationAngle(7) - M_PI / 2, 1e-12);  // tcp yaw, fingers along its y
  // On bare table the tcp stays min_tcp_z_m up.
  const auto d2 = toDecision(*s, Action{0, 2, 2, 0.0f}, p);
  EXPECT_NEAR(d2.p_W.z(), p.min_tcp_z_m, 1e-9);
}

TEST(DqnPolicyTest, ConfigureReportsBadParamsAndMissingWeights) {
  DqnGraspPolicy policy(AttentionKind::kRf, "grasp_rf_dqn.pt");
  plugin::GraspContext ctx;
  ctx.data_dir = std::filesystem::temp_directory_path().string() + "/rfgrasp_no_such_dir";
  auto r = policy.configure(ctx, "crop_px: 100\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("crop_px"), std::string::npos) << r.error().message;
  r = policy.configure(ctx, "bogus: 1\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("bogus"), std::string::npos) << r.error().message;
  r = policy.configure(ctx, "");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("grasp_rf_dqn.pt"), std::string::npos) << r.error().message;
  EXPECT_FALSE(policy.selfTest());
  plugin::GraspRequest req;
  EXPECT_EQ(policy.decide(req).error().code, ErrorCode::kFailedPrecondition);
}

TEST(DqnPolicyTest, DecideWithFreshWeightsLandsInTheMask) {
  auto net = QNetwork::create(1);
  ASSERT_TRUE(net);
  const std::string path = std::filesystem::temp_directory_path().string() + "/rfgrasp_fresh.pt";
  ASSERT_TRUE(net->save(path));
  DqnGraspPolicy policy(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(policy.configure({}, "weights: " + path + "\ncrop_px: 112\nthreads: 1\n"));
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  plugin::GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = Vec3(0.6, 0.0, 0.02);
  req.tag.Sigma_p = Mat3::Identity() * 1e-4;
  auto d = policy.decide(req);
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_LE(std::abs(d->p_W.x() - 0.6), 0.056);
  EXPECT_LE(std::abs(d->p_W.y() - 0.0), 0.056);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rfgrasp::dqn
