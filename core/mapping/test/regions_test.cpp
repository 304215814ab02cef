#include <gtest/gtest.h>

#include "core/belief/observation_model.hpp"
#include "core/mapping/test/scenes.hpp"
#include "core/mapping/world_map.hpp"
#include "core/mapping/world_snapshot.hpp"

namespace rfgrasp::mapping {
namespace {

using geometry::Mat3;
using geometry::Vec3;

class BoxShadowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = WorldMap::create(MapConfig{});
    ASSERT_TRUE(m.has_value()) << m.error().message;
    map_.emplace(std::move(*m));
    ASSERT_TRUE(map_->integrate(testing::renderDepth(scene_, intrinsics_, test::frontPose())));
  }
  void integrateSideView() {
    ASSERT_TRUE(map_->integrate(testing::renderDepth(scene_, intrinsics_, test::sidePose())));
  }

  testing::SyntheticScene scene_ = test::boxScene();
  hw::CameraIntrinsics intrinsics_;
  std::optional<WorldMap> map_;
  const Mat3 tag_Sigma_ = Mat3::Identity() * 1e-4;
};

TEST_F(BoxShadowTest, RegionOneIsTheShadowHoldingTheTag) {
  const RegionSet rs = map_->extractRegions({}, test::kTag, tag_Sigma_);
  ASSERT_FALSE(rs.regions.empty());
  const auto& r1 = rs.regions.front();
  EXPECT_TRUE(r1.contains_tag);
  EXPECT_EQ(r1.source, belief::RegionSource::kCluster);
  EXPECT_GT(r1.voxel_count, 1000);
  EXPECT_NEAR(r1.volume_m3, r1.voxel_count * 1e-6, 1e-12);
  // The mean lies in the shadow: behind the box from the camera, inside the workspace, and
  // the map has it unknown.
  EXPECT_FALSE(scene_.visibleFrom(test::kFrontEye, r1.mean_W)) << r1.mean_W.transpose();
  EXPECT_GT(r1.mean_W.x(), scene_.boxes[0].max.x() - 0.05);
  EXPECT_TRUE(map_->config().workspace_W.contains(r1.mean_W));
  EXPECT_EQ(map_->state(r1.mean_W), VoxelState::kUnknown);
  // Symmetric scene about y = 0 (up to the box's 2 mm offset): the mean is near y = 0.
  EXPECT_NEAR(r1.mean_W.y(), 0.0, 0.02);
  // A proper covariance.
  Eigen::SelfAdjointEigenSolver<Mat3> eig(r1.Sigma);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_GT(rs.occluded_voxels, r1.voxel_count - 1);
  EXPECT_FALSE(rs.frontiers_W.empty());
}

TEST_F(BoxShadowTest, EveryOccludedVoxelIsReallyHidden) {
  // Sample the map: occluded voxels (unknown + shadowed) must not be visible from the camera.
  const GridInfo& g = map_->grid();
  int checked = 0, hidden = 0;
  for (int k = 0; k < g.size.z(); k += 2)
    for (int j = 0; j < g.size.y(); j += 2)
      for (int i = 0; i < g.size.x(); i += 2) {
        const Vec3 c = g.center(i, j, k);
        if (!map_->config().workspace_W.contains(c)) continue;
        if (map_->state(c) != VoxelState::kUnknown || !map_->shadowed(c)) continue;
        ++checked;
        hidden += !scene_.visibleFrom(test::kFrontEye, c) || scene_.insideSolid(c);
      }
  ASSERT_GT(checked, 500);
  EXPECT_GT(static_cast<double>(hidden) / checked, 0.99) << hidden << " / " << checked;
}

TEST_F(BoxShadowTest, SideViewShrinksTheRegion) {
  const RegionSet before = map_->extractRegions({}, test::kTag, tag_Sigma_);
  integrateSideView();
  const RegionSet after = map_->extractRegions({}, test::kTag, tag_Sigma_);
  ASSERT_FALSE(after.regions.empty());
  EXPECT_LT(after.occluded_voxels, before.occluded_voxels);
  // The tag is now seen from the side: either no cluster holds it (region 1 is the RF prior)
  // or the one left is much smaller.
  const auto& r1 = after.regions.front();
  EXPECT_TRUE(r1.contains_tag);
  if (r1.source == belief::RegionSource::kCluster) {
    EXPECT_LT(r1.voxel_count, before.regions.front().voxel_count / 2);
  } else {
    EXPECT_EQ(r1.voxel_count, 0);
    EXPECT_EQ(r1.mean_W, test::kTag);
    EXPECT_EQ(r1.Sigma, tag_Sigma_);
  }
}

TEST_F(BoxShadowTest, VisibleFractionAroundTheTag) {
  EXPECT_EQ(map_->visibleFraction(test::kTag), 0.0);
  integrateSideView();
  EXPECT_GT(map_->visibleFraction(test::kTag), 0.1);
  // A box with no voxel centre inside it, and one outside the map: fraction 0.
  EXPECT_EQ(map_->visibleFraction(test::kTag, Vec3(0.001, 0.001, 0.001)), 0.0);
  EXPECT_EQ(map_->visibleFraction(Vec3(5.0, 5.0, 5.0)), 0.0);
}

TEST_F(BoxShadowTest, RegionOneFallsBackToTheTagPrior) {
  // A tag in plain view (in front of the box, on the table): no occluded cluster holds it.
  const Vec3 p(0.505, 0.005, 0.025);
  ASSERT_NE(map_->state(p), VoxelState::kUnknown);
  const Mat3 Sigma = Vec3(4e-4, 1e-4, 9e-4).asDiagonal();
  const RegionSet rs = map_->extractRegions({}, p, Sigma);
  ASSERT_FALSE(rs.regions.empty());
  EXPECT_EQ(rs.regions.front().source, belief::RegionSource::kTagPrior);
  EXPECT_EQ(rs.regions.front().mean_W, p);
  EXPECT_EQ(rs.regions.front().Sigma, Sigma);
  // The shadow is still there, as region 2.
  ASSERT_GE(rs.regions.size(), 2u);
  EXPECT_FALSE(rs.regions[1].contains_tag);
  EXPECT_GT(rs.regions[1].voxel_count, 1000);
}

TEST_F(BoxShadowTest, PclAndVoxelGridClusteringAgree) {
  integrateSideView();  // two views: a less regular occluded set
  RegionOptions grid, pcl;
  pcl.method = ClusterMethod::kPclEuclidean;
  const RegionSet a = map_->extractRegions(grid, test::kTag, tag_Sigma_);
  const RegionSet b = map_->extractRegions(pcl, test::kTag, tag_Sigma_);
  EXPECT_EQ(a.clusters, b.clusters);
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (std::size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_EQ(a.regions[i].voxel_count, b.regions[i].voxel_count);
    EXPECT_LT((a.regions[i].mean_W - b.regions[i].mean_W).norm(), 1e-9);
  }
}

TEST_F(BoxShadowTest, WithoutATagRegionsAreSortedBySize) {
  const RegionSet rs = map_->extractRegions({});
  ASSERT_FALSE(rs.regions.empty());
  for (std::size_t i = 1; i < rs.regions.size(); ++i)
    EXPECT_GE(rs.regions[i - 1].voxel_count, rs.regions[i].voxel_count);
  for (const auto& r : rs.regions) {
    EXPECT_FALSE(r.contains_tag);
    EXPECT_GE(r.voxel_count, RegionOptions{}.min_region_voxels);
  }
}

TEST_F(BoxShadowTest, OcclusionQueryHitsTheBoxFace) {
  const auto occ = map_->occlusion();
  const Vec3 dir = (test::kTag - test::kFrontEye).normalized();
  const double r = occ->firstOccupiedRange(test::kFrontEye, dir, 2.0);
  const auto truth = scene_.raycast(test::kFrontEye, dir);
  ASSERT_TRUE(truth.has_value());
  EXPECT_NEAR(r, *truth, 0.02);
  // Looking up into empty space: no hit.
  EXPECT_EQ(occ->firstOccupiedRange(test::kFrontEye, Vec3::UnitZ(), 2.0),
            belief::OcclusionQuery::kNoHit);
  // Frozen: later integrations do not change it.
  integrateSideView();
  EXPECT_EQ(occ->firstOccupiedRange(test::kFrontEye, dir, 2.0), r);
}

TEST_F(BoxShadowTest, EkfShrinksRegionOneOnlyWhenInView) {
  const RegionSet rs = map_->extractRegions({}, test::kTag, tag_Sigma_);
  const auto& r1 = rs.regions.front();
  const auto occ = map_->occlusion();
  auto frustum = belief::Frustum::fromIntrinsics(intrinsics_, 1.5);
  ASSERT_TRUE(frustum.has_value());
  const belief::ObservationModel model;

  // From the front, the box hides it: the frustum holds it but the occluder truncates it.
  const auto front = belief::observeRegion(r1, test::frontPose(), *frustum, model, occ.get());
  EXPECT_LT(belief::frustumSignedDistance<double>(*frustum,
                                                  belief::toCamera(test::frontPose(), r1.mean_W)),
            0.0);
  EXPECT_GT(front.signed_distance_m, 0.03);
  EXPECT_GT(front.Sigma.trace(), 0.95 * r1.trace());

  // From the side it is in plain view.
  const auto side = belief::observeRegion(r1, test::sidePose(), *frustum, model, occ.get());
  EXPECT_LT(side.signed_distance_m, 0.0);
  EXPECT_LT(side.Sigma.trace(), 0.8 * r1.trace());
}

TEST_F(BoxShadowTest, SnapshotCarriesEverything) {
  SnapshotInputs in;
  in.T_W_C = test::frontPose();
  in.tag.seen = true;
  in.tag.p_W = test::kTag;
  in.tag.Sigma_p = tag_Sigma_;
  auto s = makeWorldSnapshot(*map_, in);
  ASSERT_TRUE(s.has_value()) << s.error().message;
  EXPECT_TRUE(s->validate().has_value()) << s->validate().error().message;
  ASSERT_NE(s->tagRegion(), nullptr);
  EXPECT_EQ(s->tagRegion()->source, belief::RegionSource::kCluster);
  EXPECT_EQ(s->tag_visible_fraction, 0.0);
  EXPECT_FALSE(s->frontiers_W.empty());
  ASSERT_TRUE(s->clearance && s->occlusion);
  EXPECT_DOUBLE_EQ(s->camera_far_m, 1.5);

  in.q(0) = std::numeric_limits<double>::quiet_NaN();
  auto bad = makeWorldSnapshot(*map_, in);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("q is not finite"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::mapping
