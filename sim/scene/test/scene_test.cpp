#include "sim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rfgrasp::sim {
namespace {

Pose at(double x, double y, double z, double yaw = 0.0) {
  return geometry::poseFromXyzRpy(Vec3(x, y, z), Vec3(0, 0, yaw));
}

TEST(IntersectTest, BoxFaceFromAbove) {
  const Shape box = Box{Vec3(0.1, 0.2, 0.3)};
  const auto hit = intersectLocal(box, Vec3(0.01, 0.02, 2.0), Vec3(0, 0, -1), 0.0, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2.0 - 0.15, 1e-12);
  EXPECT_TRUE(hit->n_S.isApprox(Vec3::UnitZ()));
  EXPECT_FALSE(intersectLocal(box, Vec3(0.2, 0.0, 2.0), Vec3(0, 0, -1), 0.0, 10.0));
  // t_max cuts it off.
  EXPECT_FALSE(intersectLocal(box, Vec3(0.0, 0.0, 2.0), Vec3(0, 0, -1), 0.0, 1.8));
}

TEST(IntersectTest, UnnormalisedDirectionScalesT) {
  const Shape box = Box{Vec3(0.1, 0.1, 0.1)};
  const auto hit = intersectLocal(box, Vec3(0, 0, 1.05), Vec3(0, 0, -2), 0.0, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 0.5, 1e-12);
}

TEST(IntersectTest, SphereCylinderCapsule) {
  const auto s = intersectLocal(Sphere{0.5}, Vec3(-2, 0, 0), Vec3(1, 0, 0), 0.0, 10.0);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->t, 1.5, 1e-12);
  EXPECT_TRUE(s->n_S.isApprox(-Vec3::UnitX()));

  const Shape cyl = Cylinder{0.2, 1.0};
  const auto side = intersectLocal(cyl, Vec3(0, -3, 0.3), Vec3(0, 1, 0), 0.0, 10.0);
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->t, 2.8, 1e-12);
  const auto cap = intersectLocal(cyl, Vec3(0.1, 0, 3), Vec3(0, 0, -1), 0.0, 10.0);
  ASSERT_TRUE(cap);
  EXPECT_NEAR(cap->t, 2.5, 1e-12);
  EXPECT_TRUE(cap->n_S.isApprox(Vec3::UnitZ()));
  // Beyond the cap's height the side is not hit.
  EXPECT_FALSE(intersectLocal(cyl, Vec3(0, -3, 0.6), Vec3(0, 1, 0), 0.0, 10.0));

  const Shape cap_shape = Capsule{0.1, 0.4};
  const auto top = intersectLocal(cap_shape, Vec3(0, 0, 2), Vec3(0, 0, -1), 0.0, 10.0);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->t, 2.0 - 0.3, 1e-12);
}

TEST(IntersectTest, WorldRayOnRotatedBox) {
  const Pose T = at(1.0, 0.0, 0.0, geometry::kPi / 4);
  const auto t = intersectRay(Box{Vec3(0.2, 0.2, 0.2)}, T, Vec3(0, 0, 0), Vec3(1, 0, 0), 5.0);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 1.0 - 0.1 * std::sqrt(2.0), 1e-12);
}

TEST(OccluderTest, OpenBoxHasFloorAndFourWallsWithoutLid) {
  Occluder box;
  box.kind = OccluderKind::kOpenBox;
  box.size_m = Vec3(0.3, 0.2, 0.25);
  box.wall_thickness_m = 0.01;
  const auto parts = occluderParts(box);
  ASSERT_EQ(parts.size(), 5u);
  geometry::Aabb all{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
  for (const BoxPart& p : parts) {
    const auto b = worldBounds(Box{p.size_m}, p.T_O_P);
    all.min = all.min.cwiseMin(b.min);
    all.max = all.max.cwiseMax(b.max);
  }
  EXPECT_TRUE(all.min.isApprox(Vec3(-0.15, -0.1, 0.0), 1e-12));
  EXPECT_TRUE(all.max.isApprox(Vec3(0.15, 0.1, 0.25), 1e-12));
  // No lid: a ray straight down the middle reaches the floor's top.
  double nearest = 1e9;
  for (const BoxPart& p : parts) {
    if (auto t = intersectRay(Box{p.size_m}, p.T_O_P, Vec3(0, 0, 1), Vec3(0, 0, -1), 5.0)) {
      nearest = std::min(nearest, *t);
    }
  }
  EXPECT_NEAR(nearest, 1.0 - 0.01, 1e-12);
  const auto in = occluderInterior(box);
  EXPECT_NEAR(in.min.z(), 0.01, 1e-12);
  EXPECT_NEAR(in.max.x(), 0.14, 1e-12);
}

TEST(CoverTest, DrapesOverWhatIsBeneath) {
  Scene s;
  Object o;
  o.name = "block";
  o.shape = Box{Vec3(0.06, 0.06, 0.08)};
  o.T_W_O = at(0.65, 0.0, 0.04);
  s.objects.push_back(o);
  Cover c;
  c.name = "sheet";
  c.center_x_m = 0.65;
  c.center_y_m = 0.0;
  c.size_x_m = 0.3;
  c.size_y_m = 0.3;
  c.cells_x = 10;
  c.cells_y = 10;
  s.covers.push_back(c);
  drapeCovers(s);
  const auto& z = s.covers[0].cell_bottom_z_m;
  ASSERT_EQ(z.size(), 100u);
  // Cells 4 and 5 (of 0..9) span x in [0.62, 0.68]: over the block.
  EXPECT_NEAR(z[5 * 10 + 5], 0.08, 1e-12);
  EXPECT_NEAR(z[4 * 10 + 4], 0.08, 1e-12);
  EXPECT_NEAR(z[0], 0.0, 1e-12);
  EXPECT_NEAR(z[9 * 10 + 9], 0.0, 1e-12);
  const auto cells = coverCells(s.covers[0]);
  EXPECT_NEAR(cells[55].T_W_P.translation().z(), 0.08 + 0.5 * c.thickness_m, 1e-12);
}

TEST(EpcTest, AcceptsOnly24HexDigits) {
  EXPECT_TRUE(isValidEpcHex("3074257BF7194E4000001A85"));
  EXPECT_TRUE(isValidEpcHex("3074257bf7194e4000001a85"));
  EXPECT_FALSE(isValidEpcHex("3074257BF7194E4000001A8"));
  EXPECT_FALSE(isValidEpcHex("3074257BF7194E4000001A85F"));
  EXPECT_FALSE(isValidEpcHex("3074257BF7194E4000001A8G"));
}

Scene validScene() {
  Scene s;
  s.name = "t";
  Object o;
  o.name = "target";
  o.shape = Box{Vec3(0.05, 0.05, 0.05)};
  o.T_W_O = at(0.6, 0.0, 0.025);
  o.tag = RfidTag{"3074257BF7194E4000001A85", Vec3::Zero()};
  s.objects.push_back(o);
  s.targets = {"target"};
  return s;
}

TEST(ValidateTest, AcceptsAValidScene) { EXPECT_TRUE(validateScene(validScene())); }

TEST(ValidateTest, NamesTheEntryAndWhatIsWrong) {
  Scene s = validScene();
  Object big = s.objects[0];
  big.name = "big";
  big.tag.reset();
  big.shape = Box{Vec3(0.05, 0.2, 0.05)};
  s.objects.push_back(big);
  auto r = validateScene(s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("objects[1].size"), std::string::npos) << r.error().message;

  s = validScene();
  s.objects[0].T_W_O = at(0.6, 0.0, 0.0);  // half below the table top
  r = validateScene(s);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("objects[0].pose"), std::string::npos) << r.error().message;

  s = validScene();
  s.targets = {"nobody"};
  r = validateScene(s);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("targets[0]: no object named 'nobody'"), std::string::npos)
      << r.error().message;

  s = validScene();
  s.objects[0].tag->epc_hex = "123";
  r = validateScene(s);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("objects[0].tag.epc"), std::string::npos) << r.error().message;

  s = validScene();
  Occluder low;
  low.name = "low";
  low.size_m = Vec3(0.3, 0.3, 0.1);
  s.occluders.push_back(low);
  r = validateScene(s);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("occluders[0].size: height"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace rfgrasp::sim
