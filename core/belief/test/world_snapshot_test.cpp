#include "core/belief/world_snapshot.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::belief {
namespace {

class NoClearance final : public ClearanceQuery {
 public:
  double distance(const geometry::Vec3&, geometry::Vec3* g) const override {
    if (g) g->setZero();
    return 1.0;
  }
  double maxDistance() const override { return 1.0; }
};
class NoOcclusion final : public OcclusionQuery {
 public:
  double firstOccupiedRange(const geometry::Vec3&, const geometry::Vec3&, double) const override {
    return kNoHit;
  }
};

WorldSnapshot validSnapshot() {
  WorldSnapshot s;
  s.clearance = std::make_shared<NoClearance>();
  s.occlusion = std::make_shared<NoOcclusion>();
  s.tag.seen = true;
  s.tag.p_W = geometry::Vec3(0.6, 0.0, 0.05);
  s.tag.Sigma_p = geometry::Mat3::Identity() * 1e-4;
  GaussianRegion r1;
  r1.mean_W = s.tag.p_W;
  r1.Sigma = s.tag.Sigma_p;
  r1.source = RegionSource::kTagPrior;
  r1.contains_tag = true;
  s.regions.push_back(r1);
  return s;
}

TEST(WorldSnapshotTest, ValidSnapshotPasses) {
  const auto s = validSnapshot();
  EXPECT_TRUE(s.validate().has_value());
  ASSERT_NE(s.tagRegion(), nullptr);
  EXPECT_EQ(s.tagRegion()->source, RegionSource::kTagPrior);
}

TEST(WorldSnapshotTest, ErrorsNameTheProblem) {
  auto s = validSnapshot();
  s.clearance.reset();
  auto r = s.validate();
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("clearance"), std::string::npos);

  s = validSnapshot();
  s.regions.front().contains_tag = false;
  r = s.validate();
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("regions[0]"), std::string::npos) << r.error().message;

  s = validSnapshot();
  s.regions.front().Sigma(0, 1) = 1.0;  // not symmetric
  r = s.validate();
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("region 1"), std::string::npos) << r.error().message;

  s = validSnapshot();
  s.tag_visible_fraction = 1.5;
  EXPECT_FALSE(s.validate().has_value());

  s = validSnapshot();
  s.tag.seen = false;  // without a tag, region order is free and tagRegion() is null
  s.regions.front().contains_tag = false;
  EXPECT_TRUE(s.validate().has_value());
  EXPECT_EQ(s.tagRegion(), nullptr);
}

}  // namespace
}  // namespace rfgrasp::belief
