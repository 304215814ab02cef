// The policy around the network: attention, crop, choice of the action and the grasp it
// stands for, configuration errors.
#include "plugins/dqn_core/dqn_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace rfgrasp::dqn {
namespace {

using geometry::Mat3;
using geometry::Vec3;

// Configures `policy` with freshly initialised weights (seed 1; the file is removed once loaded)
// at a 112 px crop on one thread.
::testing::AssertionResult configureFresh(DqnGraspPolicy& policy, const std::string& file,
                                          const std::string& more_params = "") {
  auto net = QNetwork::create(1);
  if (!net) return ::testing::AssertionFailure() << net.error().message;
  const std::string path = std::filesystem::temp_directory_path().string() + "/" + file;
  if (auto saved = net->save(path); !saved) {
    return ::testing::AssertionFailure() << saved.error().message;
  }
  auto ok = policy.configure({}, "weights: " + path + "\ncrop_px: 112\nthreads: 1\n" + more_params);
  std::filesystem::remove(path);
  if (!ok) return ::testing::AssertionFailure() << ok.error().message;
  return ::testing::AssertionSuccess();
}

// A request for cannedBlockMaps' block at (0.6, 0, 0.02): the tag at its centre, 1 cm spread.
plugin::GraspRequest blockRequest(const vision::Heightmaps& maps) {
  plugin::GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = Vec3(0.6, 0.0, 0.02);
  req.tag.Sigma_p = Mat3::Identity() * 1e-4;
  return req;
}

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
  q.q[(5 * 64 + 0) * 64 + 0] = 9.0f;    // outside the mask: ignored
  q.q[(7 * 64 + 30) * 64 + 34] = 0.5f;  // inside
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
  DqnGraspPolicy policy(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(configureFresh(policy, "rfgrasp_fresh.pt"));
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  auto d = policy.decide(blockRequest(maps));
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_LE(std::abs(d->p_W.x() - 0.6), 0.056);
  EXPECT_LE(std::abs(d->p_W.y() - 0.0), 0.056);
}

TEST(DqnPolicyTest, ATagOutsideWhatTheCameraSawIsARefusalNotAnError) {
  // An RF fix 2 m off the heightmaps: the engine is to look again, so the policy refuses.
  DqnGraspPolicy policy(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(configureFresh(policy, "rfgrasp_fresh_off.pt"));
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  plugin::GraspRequest req = blockRequest(maps);
  req.tag.p_W = Vec3(2.6, 2.0, 0.02);
  auto d = policy.decide(req);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::kUnreachable) << d.error().message;
  EXPECT_NE(d.error().message.find("outside what the camera has seen"), std::string::npos)
      << d.error().message;
}

TEST(DqnPolicyTest, WhereNothingNearTheTargetClearsANeighbourInTheWayIsGrasped) {
  // cannedBlockMaps' 4 cm block between four movable walls 20 cm tall, 3 cm thick and 10 cm
  // long whose inner faces stand 6 cm from its centre: outside the 11 cm attention square, and
  // apart at the corners (no box that holds the target). Straight down on the block the wrist
  // camera (12.25 cm above the fingertips, reaching 13.25 cm out along the closing direction)
  // meets a wall at every rotation; with no leans (leans_rad: []), nothing near the target
  // clears. A grasp on a wall, within the 22 cm square, does.
  auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const Vec3 q = maps.pixelCenter_W(r, c) - Vec3(0.6, 0.0, 0.0);
      const double ring = std::max(std::abs(q.x()), std::abs(q.y()));
      const bool walls = std::min(std::abs(q.x()), std::abs(q.y())) < 0.05;
      if (ring >= 0.06 && ring < 0.09 && walls) maps.height_m[maps.index(r, c)] = 0.2f;
    }
  }
  DqnGraspPolicy policy(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(configureFresh(policy, "rfgrasp_fresh_ring.pt", "leans_rad: []\n"));
  auto d = policy.decide(blockRequest(maps));
  ASSERT_TRUE(d) << d.error().message;
  // On a wall: its top 2 cm below the wall's (the pixel's 3 x 3 neighbourhood on it).
  const double ring = std::max(std::abs(d->p_W.x() - 0.6), std::abs(d->p_W.y()));
  EXPECT_GT(ring, 0.055) << d->p_W.transpose();
  EXPECT_LT(ring, 0.095) << d->p_W.transpose();
  EXPECT_NEAR(d->p_W.z(), 0.18, 0.005) << d->p_W.transpose();
  // Without the wider square, the policy refuses and says why.
  DqnGraspPolicy near_only(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(configureFresh(near_only, "rfgrasp_fresh_ring2.pt",
                             "leans_rad: []\ndeclutter_mask_side_m: 0\n"));
  auto refused = near_only.decide(blockRequest(maps));
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(refused.error().message.find("no grasp near the target clears"), std::string::npos)
      << refused.error().message;
}

TEST(DqnPolicyTest, TriedGraspsAreExcludedWhileTheSurfaceStaysPut) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  Focus focus;
  focus.center_W = Vec3(0.6, 0.0, 0.0);
  PolicyParams p;
  p.crop_px = 64;
  p.mask_side_m = 0.1;  // 50 x 50 px
  auto s = prepareState(maps, focus, p);
  ASSERT_TRUE(s);
  const auto open = [](const PreparedState& st) {
    int n = 0;
    for (auto m : st.mask) n += m;
    return n;
  };
  const int before = open(*s);
  ASSERT_EQ(before, 50 * 50);
  // A grasp on the block's top that lifted nothing; the block is still there: excluded, a disc
  // of 2 cm radius (10 px) around it, pixel centres within the radius.
  const Vec3 g(0.601, 0.001, 0.04 - p.grasp_depth_m);
  PreparedState moved = *s;
  EXPECT_EQ(excludeTried(*s, {{g, 0.0}}, p), 1);
  int disc = 0;
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) {
      const Vec3 d = s->crop.pixelCenter_W(r, c) - g;
      const bool near = std::hypot(d.x(), d.y()) <= p.tried_radius_m;
      if (near && moved.mask[s->crop.index(r, c)]) ++disc;
      if (near) {
        EXPECT_EQ(s->mask[s->crop.index(r, c)], 0) << r << " " << c;
      }
    }
  }
  EXPECT_GT(disc, 300);  // pi * 10^2 = 314 pixels
  EXPECT_EQ(open(*s), before - disc);
  // The same place recorded 3 cm lower: the surface has moved since, nothing is excluded.
  const Vec3 low = g - Vec3(0, 0, 0.03);
  EXPECT_EQ(excludeTried(moved, {{low, 0.0}}, p), 0);
  EXPECT_EQ(open(moved), before);
  // Outside the crop: ignored.
  EXPECT_EQ(excludeTried(moved, {{Vec3(2.0, 2.0, 0.02), 0.0}}, p), 0);
}

TEST(DqnPolicyTest, DecideNeverRepeatsAGraspThatLiftedNothing) {
  DqnGraspPolicy policy(AttentionKind::kRf, "unused.pt");
  ASSERT_TRUE(configureFresh(policy, "rfgrasp_tried.pt"));
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  plugin::GraspRequest req = blockRequest(maps);
  auto first = policy.decide(req);
  ASSERT_TRUE(first) << first.error().message;
  // Deterministic: the same request gives the same grasp; with it recorded as failed, the next
  // one lies farther than the exclusion radius.
  auto again = policy.decide(req);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->p_W.isApprox(first->p_W));
  for (int k = 0; k < 5; ++k) {
    req.failed.push_back({again->p_W, again->yaw_rad});
    again = policy.decide(req);
    ASSERT_TRUE(again) << again.error().message;
    for (const auto& t : req.failed) {
      EXPECT_GT(std::hypot(again->p_W.x() - t.p_W.x(), again->p_W.y() - t.p_W.y()),
                policy.params().tried_radius_m);
    }
  }
  // Tried grasps all over the mask (11 cm square): the policy refuses and says why.
  req.failed.clear();
  for (double x = 0.545; x <= 0.656; x += 0.02) {
    for (double y = -0.055; y <= 0.056; y += 0.02) {
      const bool on_block = std::abs(x - 0.6) < 0.02 && std::abs(y) < 0.02;
      req.failed.push_back({Vec3(x, y, on_block ? 0.02 : policy.params().min_tcp_z_m), 0.0});
    }
  }
  auto none = policy.decide(req);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(none.error().message.find("tried"), std::string::npos) << none.error().message;
}

TEST(DqnPolicyTest, AnImmovableGraspExcludesTheWholeSurfaceItGripped) {
  // A 4 x 4 cm block and, 3 cm beside it, a fixed 1 cm x 9 cm wall, 6 cm tall.
  auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const Vec3 q = maps.pixelCenter_W(r, c);
      if (std::abs(q.x() - 0.65) < 0.005 && std::abs(q.y()) < 0.045) {
        maps.height_m[maps.index(r, c)] = 0.06f;
      }
    }
  }
  Focus focus;
  focus.center_W = Vec3(0.62, 0.0, 0.0);
  PolicyParams p;
  p.crop_px = 64;
  p.mask_side_m = 0.12;
  auto s = prepareState(maps, focus, p);
  ASSERT_TRUE(s);
  const auto is_open = [&](const Vec3& w) {
    const int col = static_cast<int>(std::floor((w.x() - s->crop.origin_W.x()) / 0.002));
    const int row = static_cast<int>(std::floor((w.y() - s->crop.origin_W.y()) / 0.002));
    return s->mask[s->crop.index(row, col)] != 0;
  };
  ASSERT_TRUE(is_open(Vec3(0.65, 0.04, 0)));
  // The lift stopped on the wall's end at y = -0.04: the wall's whole top goes, and the cells
  // beside it; the block and the table between stay.
  EXPECT_EQ(excludeTried(*s, {{Vec3(0.65, -0.04, 0.06 - p.grasp_depth_m), 0.0, true}}, p), 1);
  EXPECT_FALSE(is_open(Vec3(0.65, 0.04, 0)));
  EXPECT_FALSE(is_open(Vec3(0.65, 0.0, 0)));
  EXPECT_FALSE(is_open(Vec3(0.655, 0.0, 0)));  // the cell beside the wall
  EXPECT_TRUE(is_open(Vec3(0.6, 0.0, 0)));
  EXPECT_TRUE(is_open(Vec3(0.63, 0.0, 0)));
  // The same grasp not immovable (closed on nothing): only the 2 cm disc.
  auto t = prepareState(maps, focus, p);
  ASSERT_TRUE(t);
  *s = *t;
  EXPECT_EQ(excludeTried(*s, {{Vec3(0.65, -0.04, 0.06 - p.grasp_depth_m), 0.0, false}}, p), 1);
  EXPECT_FALSE(is_open(Vec3(0.65, -0.03, 0)));
  EXPECT_TRUE(is_open(Vec3(0.65, 0.04, 0)));
  // tried_radius_m 0: the record is ignored.
  *s = *t;
  p.tried_radius_m = 0.0;
  EXPECT_EQ(excludeTried(*s, {{Vec3(0.65, -0.04, 0.04), 0.0, true}}, p), 0);
  EXPECT_TRUE(is_open(Vec3(0.65, 0.0, 0)));
}

TEST(DqnPolicyTest, AfterAnImmovableGraspNoGraspStraddlesTheWallItClosedOn) {
  // A fixed wall 1 cm thick, 9 cm long and 6 cm tall at x = 0.65, an item 4 cm tall leaning on
  // its -x face, and a block well away from both.
  auto maps = cannedBlockMaps(Vec3(0.52, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const Vec3 q = maps.pixelCenter_W(r, c);
      if (std::abs(q.x() - 0.65) < 0.005 && std::abs(q.y()) < 0.045) {
        maps.height_m[maps.index(r, c)] = 0.06f;
      } else if (q.x() >= 0.625 && q.x() < 0.645 && std::abs(q.y()) <= 0.02) {
        maps.height_m[maps.index(r, c)] = 0.04f;
      }
    }
  }
  Focus focus;
  focus.center_W = Vec3(0.6, 0.0, 0.0);
  PolicyParams p;
  p.crop_px = 96;
  p.mask_side_m = 0.18;
  const auto fresh = prepareState(maps, focus, p);
  ASSERT_TRUE(fresh);
  const std::size_t plane = 96 * 96;
  // Rotation 0 closes the fingers along +x (across the wall), rotation 8 along +y.
  const auto bits = [&](const PreparedState& st, const Vec3& w, int rotation) {
    const int col = static_cast<int>(std::floor((w.x() - st.crop.origin_W.x()) / 0.002));
    const int row = static_cast<int>(std::floor((w.y() - st.crop.origin_W.y()) / 0.002));
    return st.clear[rotation * plane + st.crop.index(row, col)];
  };
  // Grasps that close on the item and the wall together, 3 cm apart along the wall: both clear
  // the heightmap and grip more than the rim.
  const Vec3 tried(0.64, 0.0, 0.04 - p.grasp_depth_m), other(0.64, 0.028, 0.0);
  ASSERT_NE(bits(*fresh, tried, 0), 0);
  ASSERT_NE(bits(*fresh, other, 0), 0);
  const Vec3 block(0.52, 0.0, 0.0);
  ASSERT_NE(bits(*fresh, block, 0), 0);
  ASSERT_NE(bits(*fresh, block, 8), 0);

  // The first lifted nothing and would not come up (yaw -pi/2: closing along +x). The wall was
  // the tallest thing between its fingers: the other grasp across the wall goes too, though it
  // lies beyond the tried grasp's 2 cm.
  PreparedState s = *fresh;
  EXPECT_EQ(excludeTried(s, {{tried, -M_PI / 2, true}}, p), 1);
  EXPECT_EQ(bits(s, tried, 0), 0);
  EXPECT_EQ(bits(s, other, 0), 0);
  // The block's grasps straddle nothing of the wall: kept, either way round.
  EXPECT_EQ(bits(s, block, 0), bits(*fresh, block, 0));
  EXPECT_EQ(bits(s, block, 8), bits(*fresh, block, 8));
  // Every candidate dropped closed across the wall's line: the fingers' span (8.5 cm) reaches
  // x = 0.65 from where it stands, and its closing direction is not along the wall.
  for (int k = 0; k < kRotations; ++k) {
    for (int r = 0; r < 96; ++r) {
      for (int c = 0; c < 96; ++c) {
        const std::size_t i = k * plane + s.crop.index(r, c);
        if (fresh->clear[i] == 0 || s.clear[i] != 0) continue;
        const Vec3 w = s.crop.pixelCenter_W(r, c);
        if (std::hypot(w.x() - tried.x(), w.y() - tried.y()) <= p.tried_radius_m) continue;
        const double a = rotationAngle(k);
        EXPECT_LE(std::abs(w.x() - 0.65) - 0.005,
                  0.0425 * std::abs(std::cos(a)) + 0.011 * std::abs(std::sin(a)) + 0.003)
            << k << " " << w.transpose();
      }
    }
  }

  // The same grasp not immovable (it closed on nothing): only its 2 cm disc goes.
  s = *fresh;
  EXPECT_EQ(excludeTried(s, {{tried, -M_PI / 2, false}}, p), 1);
  EXPECT_EQ(bits(s, tried, 0), 0);
  EXPECT_EQ(bits(s, other, 0), bits(*fresh, other, 0));
}

}  // namespace
}  // namespace rfgrasp::dqn
