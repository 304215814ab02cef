#include "core/robot/robot_model.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "core/robot/test/robot_test_support.hpp"
#include "core/robot/ur_kinematics.hpp"

namespace rfgrasp::robot {
namespace {

using geometry::kPi;
using geometry::Pose;
using geometry::Vec3;

class RobotModelTest : public ::testing::Test {
 protected:
  RobotModel model_ = test::loadCellModel();
};

TEST_F(RobotModelTest, LoadsSixJointsWithUr5eLimits) {
  ASSERT_EQ(model_.jointNames().size(), 6u);
  EXPECT_EQ(model_.jointNames().front(), "shoulder_pan_joint");
  EXPECT_EQ(model_.jointNames().back(), "wrist_3_joint");
  EXPECT_NEAR(model_.limits().upper_rad[0], 2 * kPi, 1e-12);
  EXPECT_NEAR(model_.limits().upper_rad[2], kPi, 1e-12);  // elbow limited to +-180 deg
  EXPECT_NEAR(model_.limits().velocity_rad_s[3], kPi, 1e-12);
  ASSERT_TRUE(model_.urDh().has_value());
  EXPECT_NEAR(model_.urDh()->d1, 0.1625, 1e-12);
  EXPECT_NEAR(model_.urDh()->a2, -0.425, 1e-12);
  EXPECT_NEAR(model_.urDh()->a3, -0.3922, 1e-12);
  EXPECT_NEAR(model_.urDh()->d4, 0.1333, 1e-12);
  EXPECT_NEAR(model_.urDh()->d5, 0.0997, 1e-12);
  EXPECT_NEAR(model_.urDh()->d6, 0.0996, 1e-12);
}

// UR5e at zero: the arm stretched along -x, flange at (a2 + a3, -(d4 + d6), d1 - d5) facing -y.
TEST_F(RobotModelTest, ForwardKinematicsAtZeroPose) {
  const Pose T = model_.flangePose(JointVector::Zero());
  EXPECT_TRUE(T.translation().isApprox(Vec3(-0.8172, -0.2329, 0.0628), 1e-12))
      << T.translation().transpose();
  EXPECT_TRUE((T.linear().col(2)).isApprox(Vec3(0, -1, 0), 1e-12));
}

// Upright pose (0, -90, 0, -90, 0, 0 deg): arm straight up, flange at d1 - a2 - a3 + d5 high.
TEST_F(RobotModelTest, ForwardKinematicsAtUprightPose) {
  JointVector q;
  q << 0, -kPi / 2, 0, -kPi / 2, 0, 0;
  const Pose T = model_.flangePose(q);
  EXPECT_TRUE(T.translation().isApprox(Vec3(0.0, -0.2329, 1.0794), 1e-12))
      << T.translation().transpose();
  EXPECT_TRUE((T.linear().col(2)).isApprox(Vec3(0, -1, 0), 1e-12));
}

TEST_F(RobotModelTest, UrdfChainMatchesDhProduct) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    JointVector q;
    for (auto& v : q) v = u(rng);
    const Pose a = model_.flangePose(q);
    const Pose b = urForward(*model_.urDh(), q);
    EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_F(RobotModelTest, ToolFramesHangFromFlange) {
  EXPECT_TRUE(model_.flangeToTcp().translation().isApprox(Vec3(0, 0, 0.155), 1e-12));
  // The camera looks along the tool's approach direction.
  EXPECT_TRUE(model_.flangeToCamera().linear().col(2).isApprox(Vec3::UnitZ(), 1e-12));
  const JointVector q = JointVector::Constant(0.3);
  const Pose T_W_C = model_.cameraPose(q);
  auto viaLink = model_.linkPose(q, "camera_color_optical_frame");
  ASSERT_TRUE(viaLink);
  EXPECT_TRUE(T_W_C.isApprox(*viaLink, 1e-12));
  // Base pose moves everything.
  Pose T_W_B = geometry::poseFromXyzRpy({0.1, 0.2, 0.3}, {0, 0, kPi / 2});
  model_.setBasePose(T_W_B);
  EXPECT_TRUE(model_.cameraPose(q).isApprox(T_W_B * T_W_C, 1e-12));
}

TEST_F(RobotModelTest, HandEyeOverridesUrdfCamera) {
  const Pose T_F_C = geometry::poseFromXyzRpy({0.01, -0.07, 0.04}, {0.02, -0.01, 0.0});
  model_.setHandEye(T_F_C);
  const JointVector q = JointVector::Constant(-0.2);
  EXPECT_TRUE(model_.cameraPose(q).isApprox(model_.flangePose(q) * T_F_C, 1e-12));
}

TEST_F(RobotModelTest, UnknownLinkIsAnError) {
  auto r = model_.linkPose(JointVector::Zero(), "no_such_link");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("no_such_link"), std::string::npos);
}

TEST_F(RobotModelTest, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    JointVector q;
    for (auto& v : q) v = u(rng);
    const auto J = model_.jacobian(q);
    const Pose T0 = model_.tcpPose(q);
    for (int k = 0; k < kArmDof; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Pose Tp = model_.tcpPose(qp), Tm = model_.tcpPose(qm);
      const Vec3 dv = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::AngleAxisd dr(Tp.linear() * Tm.linear().transpose());
      const Vec3 dw = dr.angle() * dr.axis() / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, k) - dv).norm(), 1e-7) << "joint " << k;
      EXPECT_LT((J.block<3, 1>(3, k) - dw).norm(), 1e-7) << "joint " << k;
    }
    (void)T0;
  }
}

TEST_F(RobotModelTest, JointLimitCheckNamesTheJoint) {
  EXPECT_TRUE(model_.checkLimits(JointVector::Zero()));
  JointVector q = JointVector::Zero();
  q[2] = 3.5;
  auto r = model_.checkLimits(q);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("joint 3 ('elbow_joint')"), std::string::npos)
      << r.error().message;
}

TEST_F(RobotModelTest, CollisionSpheresCoverEveryLinkShape) {
  const auto& spheres = model_.collisionSpheres();
  std::set<std::string> links;
  for (const auto& s : spheres) {
    links.insert(s.link);
    EXPECT_GT(s.radius_m, 0.0);
  }
  for (const char* name : {"base_link", "shoulder_link", "upper_arm_link", "forearm_link",
                           "wrist_1_link", "wrist_2_link", "wrist_3_link", "gripper_base",
                           "camera_link", "finger_left", "finger_right"}) {
    EXPECT_TRUE(links.contains(name)) << name;
  }
  // The upper arm's spheres run from the shoulder to the elbow: the elbow's position at
  // zero lies inside one of them.
  const auto placed = model_.placedSpheres(JointVector::Zero());
  ASSERT_EQ(placed.size(), spheres.size());
  auto elbow = model_.linkPose(JointVector::Zero(), "forearm_link");
  ASSERT_TRUE(elbow);
  const Vec3 elbow_axis_point = *elbow * Vec3(0, 0, 0.138);
  bool covered = false;
  for (const auto& s : placed) {
    if (s.link == "upper_arm_link" && (s.center_W - elbow_axis_point).norm() < s.radius_m) {
      covered = true;
    }
  }
  EXPECT_TRUE(covered);
}

// Sphere covers are conservative: every point of a cylinder lies in some sphere.
TEST(CollisionSphereCoverTest, CylinderIsCovered) {
  const std::string urdf = R"(<robot name="r">
    <link name="base_link"/>
    <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <link name="l1"><collision><geometry><cylinder radius="0.05" length="0.4"/></geometry>
      </collision></link>
    <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
      </joint><link name="l2"/>
    <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
      </joint><link name="l3"/>
    <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
      </joint><link name="l4"/>
    <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
      </joint><link name="l5"/>
    <joint name="j6" type="revolute"><parent link="l5"/><child link="tool0"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <link name="tool0"/>
    <joint name="t" type="fixed"><parent link="tool0"/><child link="tcp"/></joint><link name="tcp"/>
    <joint name="c" type="fixed"><parent link="tool0"/><child link="cam"/></joint><link name="cam"/>
  </robot>)";
  ChainSpec spec;
  spec.camera_link = "cam";
  auto model = RobotModel::loadString(urdf, "six-joint", spec);
  ASSERT_TRUE(model) << model.error().message;
  EXPECT_FALSE(model->urDh().has_value());  // not a UR arm: no analytic IK
  EXPECT_FALSE(model->inverseKinematics(Pose::Identity()));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ang(0, 2 * kPi), rad(0, 0.05), z(-0.2, 0.2);
  for (int i = 0; i < 2000; ++i) {
    const double a = ang(rng), r = rad(rng);
    const Vec3 p(r * std::cos(a), r * std::sin(a), z(rng));
    bool inside = false;
    for (const auto& s : model->collisionSpheres()) {
      inside = inside || (s.center_J - p).norm() <= s.radius_m + 1e-12;
    }
    EXPECT_TRUE(inside) << p.transpose();
  }
}

// Box covers too: every point of the gripper body's box lies in one of its spheres, and no
// sphere reaches more than 1.5 cm beyond the box (the fingers must still reach past it).
TEST_F(RobotModelTest, BoxIsCoveredTightly) {
  const Vec3 half(0.045, 0.0375, 0.045);  // gripper_base collision box, centred 4.5 cm below F
  const Vec3 centre(0, 0, 0.045);
  std::vector<CollisionSphere> spheres;
  for (const auto& s : model_.collisionSpheres()) {
    if (s.link == "gripper_base") spheres.push_back(s);
  }
  ASSERT_FALSE(spheres.empty());
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p_F = centre + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(half);
    bool inside = false;
    for (const auto& s : spheres) inside = inside || (s.center_J - p_F).norm() <= s.radius_m;
    EXPECT_TRUE(inside) << p_F.transpose();
  }
  for (const auto& s : spheres) {
    const Vec3 reach = (s.center_J - centre).cwiseAbs() + Vec3::Constant(s.radius_m) - half;
    EXPECT_LT(reach.maxCoeff(), 0.015);
  }
}

TEST(RobotModelErrorsTest, MalformedUrdfSaysWhy) {
  auto r = RobotModel::loadString("<robot name='x'><link name='a'></robot", "broken.urdf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  EXPECT_NE(r.error().message.find("broken.urdf: malformed URDF"), std::string::npos)
      << r.error().message;
}

TEST(RobotModelErrorsTest, MissingFileIsNotFound) {
  auto r = RobotModel::loadFile("does/not/exist.urdf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("does/not/exist.urdf"), std::string::npos);
}

// Remove one joint from the cell URDF (re-parenting its child) and check the message.
TEST(RobotModelErrorsTest, UrdfMissingAJointNamesTheChain) {
  std::ifstream in(test::cellUrdfPath());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::string start = "<joint name=\"wrist_2_joint\"";
  const auto b = xml.find(start);
  ASSERT_NE(b, std::string::npos);
  const auto e = xml.find("</joint>", b) + std::string("</joint>").size();
  xml.replace(b, e - b,
              "<joint name=\"wrist_2_fixed\" type=\"fixed\"><parent link=\"wrist_1_link\"/>"
              "<child link=\"wrist_2_link\"/></joint>");
  auto r = RobotModel::loadString(xml, "five.urdf");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("expected 6 revolute joints between 'base_link' and 'tool0', "
                                   "found 5"),
            std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("five.urdf"), std::string::npos);
}

TEST(RobotModelErrorsTest, MissingTcpLinkIsNamed) {
  std::ifstream in(test::cellUrdfPath());
  std::stringstream ss;
  ss << in.rdbuf();
  ChainSpec spec;
  spec.tcp_link = "gripper_tip";
  auto r = RobotModel::loadString(ss.str(), "cell.urdf", spec);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'gripper_tip'"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace rfgrasp::robot
