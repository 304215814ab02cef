#include "core/robot/robot_model.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include "core/robot/ur_kinematics.hpp"

namespace rfgrasp::robot {

using geometry::Pose;
using geometry::Vec3;

namespace {

// inverseKinematicsNearest: how much the last joint's distance from the seed counts.
constexpr double kLastJointWeight = 0.1;

Pose toPose(const urdf::Pose& p) {
  Pose T = Pose::Identity();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

// urdfdom reports why it refuses a file through console_bridge; collect those messages so the
// error we return says what is wrong instead of printing to stderr.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& parserMutex() {
  static std::mutex m;  // console_bridge's handler is process-global
  return m;
}

// Sphere cover of one primitive collision shape, in the shape's own frame.
Expected<std::vector<std::pair<Vec3, double>>> coverShape(const urdf::Geometry& g) {
  std::vector<std::pair<Vec3, double>> out;
  switch (g.type) {
    case urdf::Geometry::SPHERE: {
      out.emplace_back(Vec3::Zero(), static_cast<const urdf::Sphere&>(g).radius);
      return out;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      // n spheres along z, each covering a slab of height s of the cylinder of radius r.
      const int n = std::max(1, static_cast<int>(std::ceil(c.length / c.radius)));
      const double s = c.length / n;
      const double radius = std::sqrt(c.radius * c.radius + 0.25 * s * s);
      for (int k = 0; k < n; ++k) {
        out.emplace_back(Vec3(0, 0, -0.5 * c.length + s * (k + 0.5)), radius);
      }
      return out;
    }
    case urdf::Geometry::BOX: {
      // A grid of equal cells, each covered by the sphere through its corners. The cell edge is
      // half the smallest side (tight at the faces) but at least a sixth of the longest side
      // (bounded count).
      const auto& b = static_cast<const urdf::Box&>(g);
      const Vec3 dim(b.dim.x, b.dim.y, b.dim.z);
      const double cell = std::max(0.5 * dim.minCoeff(), dim.maxCoeff() / 6.0);
      Eigen::Vector3i n;
      Vec3 step;
      for (int a = 0; a < 3; ++a) {
        n[a] = std::max(1, static_cast<int>(std::ceil(dim[a] / cell - 1e-9)));
        step[a] = dim[a] / n[a];
      }
      const double radius = 0.5 * step.norm();
      for (int i = 0; i < n.x(); ++i) {
        for (int j = 0; j < n.y(); ++j) {
          for (int k = 0; k < n.z(); ++k) {
            const Vec3 c =
                -0.5 * dim + Vec3((i + 0.5) * step.x(), (j + 0.5) * step.y(), (k + 0.5) * step.z());
            out.emplace_back(c, radius);
          }
        }
      }
      return out;
    }
    case urdf::Geometry::MESH:
      return fail(ErrorCode::kInvalidArgument,
                  "mesh collision geometry is not supported; describe collisions with spheres, "
                  "cylinders or boxes");
  }
  return fail(ErrorCode::kInvalidArgument, "unknown collision geometry type");
}

}  // namespace

struct RobotModel::Impl {
  std::string source;
  ChainSpec spec;
  std::vector<std::string> joint_names;
  // Chain joint k (0-based): T_{k-1}_k(q) = origin[k] * Rot(axis[k], q_k); frame -1 is the base.
  std::array<Pose, kArmDof> origin;
  std::array<Vec3, kArmDof> axis;
  // Fixed transform from the last chain joint's frame to the flange (fixed joints folded in).
  Pose T_6_F = Pose::Identity();
  JointLimits limits;
  // Every link reachable without crossing a chain joint: which chain frame it hangs from
  // (0 = base, k = after joint k) and the fixed transform from it.
  struct LinkPlacement {
    int chain_index = 0;
    Pose T_chain_link = Pose::Identity();
  };
  std::map<std::string, LinkPlacement> links;
  Pose T_W_B = Pose::Identity();
  Pose T_F_E = Pose::Identity();
  Pose T_F_C = Pose::Identity();
  std::optional<UrDh> dh;
  std::vector<CollisionSphere> spheres;
  std::vector<CollisionShape> shapes;

  // Frames of the chain: result[0] = T_B_0 (identity), result[k] = T_B_k.
  std::array<Pose, kArmDof + 1> chainFrames(const JointVector& q) const {
    std::array<Pose, kArmDof + 1> f;
    f[0] = Pose::Identity();
    for (int k = 0; k < kArmDof; ++k) {
      f[k + 1] = f[k] * origin[k] * Eigen::AngleAxisd(q[k], axis[k]);
    }
    return f;
  }

  Pose placeLink(const std::array<Pose, kArmDof + 1>& frames, const LinkPlacement& lp) const {
    return T_W_B * frames[lp.chain_index] * lp.T_chain_link;
  }
};

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::RobotModel(const RobotModel& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
RobotModel& RobotModel::operator=(const RobotModel& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
RobotModel::~RobotModel() = default;

Expected<RobotModel> RobotModel::loadFile(const std::string& urdf_path, const ChainSpec& spec) {
  std::ifstream in(urdf_path);
  if (!in) {
    return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open the URDF file", urdf_path));
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return loadString(ss.str(), urdf_path, spec);
}

Expected<RobotModel> RobotModel::loadString(const std::string& urdf_xml,
                                            const std::string& source_name, const ChainSpec& spec) {
  auto err = [&](ErrorCode code, const std::string& what) {
    return fail(code, fmt::format("{}: {}", source_name, what));
  };

  urdf::ModelInterfaceSharedPtr model;
  {
    std::lock_guard lock(parserMutex());
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model = urdf::parseURDF(urdf_xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model) {
      std::string why = handler.messages.empty() ? "no details given" : handler.messages.front();
      for (std::size_t i = 1; i < handler.messages.size(); ++i) why += "; " + handler.messages[i];
      return err(ErrorCode::kParse, "malformed URDF: " + why);
    }
  }

  auto impl = std::make_unique<Impl>();
  impl->source = source_name;
  impl->spec = spec;

  for (const std::string& name : {spec.base_link, spec.flange_link}) {
    if (!model->getLink(name)) {
      return err(ErrorCode::kNotFound, fmt::format("the chain needs link '{}', which the URDF "
                                                   "does not define",
                                                   name));
    }
  }

  // Walk up from the flange to the base, collecting the joints in between.
  std::vector<urdf::JointConstSharedPtr> path;
  for (auto link = model->getLink(spec.flange_link); link->name != spec.base_link;) {
    auto joint = link->parent_joint;
    if (!joint) {
      return err(ErrorCode::kNotFound,
                 fmt::format("no chain from '{}' to '{}': '{}' is not below '{}'", spec.base_link,
                             spec.flange_link, spec.flange_link, spec.base_link));
    }
    path.push_back(joint);
    link = model->getLink(joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());

  Pose pending = Pose::Identity();  // fixed joints accumulated before the next movable one
  int k = 0;
  std::vector<std::string> found;
  for (const auto& joint : path) {
    const Pose T = toPose(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) {
      pending = pending * T;
      continue;
    }
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
      return err(ErrorCode::kInvalidArgument,
                 fmt::format("joint '{}' between '{}' and '{}' is neither revolute nor fixed; "
                             "the arm chain must be 6 revolute joints",
                             joint->name, spec.base_link, spec.flange_link));
    }
    found.push_back(joint->name);
    if (k >= kArmDof) continue;  // counted below for the error message
    impl->origin[k] = pending * T;
    pending = Pose::Identity();
    impl->axis[k] = Vec3(joint->axis.x, joint->axis.y, joint->axis.z).normalized();
    impl->joint_names.push_back(joint->name);
    if (joint->type == urdf::Joint::REVOLUTE) {
      if (!joint->limits) {
        return err(ErrorCode::kInvalidArgument,
                   fmt::format("revolute joint '{}' has no <limit>", joint->name));
      }
      impl->limits.lower_rad[k] = joint->limits->lower;
      impl->limits.upper_rad[k] = joint->limits->upper;
      if (!(joint->limits->lower < joint->limits->upper)) {
        return err(ErrorCode::kInvalidArgument,
                   fmt::format("joint '{}' has lower limit {} not below upper limit {}",
                               joint->name, joint->limits->lower, joint->limits->upper));
      }
    } else {
      impl->limits.lower_rad[k] = -4.0 * geometry::kPi;
      impl->limits.upper_rad[k] = 4.0 * geometry::kPi;
    }
    if (!joint->limits || !(joint->limits->velocity > 0.0)) {
      return err(ErrorCode::kInvalidArgument,
                 fmt::format("joint '{}' needs a positive velocity limit", joint->name));
    }
    impl->limits.velocity_rad_s[k] = joint->limits->velocity;
    ++k;
  }
  if (found.size() != static_cast<std::size_t>(kArmDof)) {
    std::string names;
    for (const auto& n : found) names += (names.empty() ? "" : ", ") + n;
    return err(ErrorCode::kInvalidArgument,
               fmt::format("expected {} revolute joints between '{}' and '{}', found {} ({}); "
                           "is a joint missing?",
                           kArmDof, spec.base_link, spec.flange_link, found.size(),
                           names.empty() ? "none" : names));
  }
  impl->T_6_F = pending;

  // Place every link: chain links at their chain index, the rest through fixed (or, for
  // off-chain movable joints such as fingers, zero-position) transforms from their parent.
  std::map<std::string, int> chain_child_index;
  chain_child_index[spec.base_link] = 0;
  {
    int idx = 0;
    for (const auto& joint : path) {
      if (joint->type != urdf::Joint::FIXED) ++idx;
      chain_child_index[joint->child_link_name] = idx;
    }
  }
  std::function<void(const urdf::LinkConstSharedPtr&, Impl::LinkPlacement)> place =
      [&](const urdf::LinkConstSharedPtr& link, Impl::LinkPlacement lp) {
        impl->links[link->name] = lp;
        for (const auto& joint : link->child_joints) {
          auto child = model->getLink(joint->child_link_name);
          Impl::LinkPlacement next;
          if (auto it = chain_child_index.find(child->name); it != chain_child_index.end()) {
            // A chain link: its frame is the chain frame after the joints up to it, plus the
            // fixed joints folded in after the last movable one.
            next.chain_index = it->second;
            next.T_chain_link = Pose::Identity();
            if (joint->type == urdf::Joint::FIXED) {
              next.chain_index = lp.chain_index;
              next.T_chain_link = lp.T_chain_link * toPose(joint->parent_to_joint_origin_transform);
            }
          } else {
            next.chain_index = lp.chain_index;
            next.T_chain_link = lp.T_chain_link * toPose(joint->parent_to_joint_origin_transform);
          }
          place(child, next);
        }
      };
  place(model->getLink(spec.base_link), Impl::LinkPlacement{});

  for (const std::string& name : {spec.tcp_link, spec.camera_link}) {
    if (!impl->links.contains(name)) {
      return err(ErrorCode::kNotFound,
                 fmt::format("the cell needs link '{}' below '{}', which the URDF does not "
                             "define",
                             name, spec.base_link));
    }
  }
  const Pose T_6_F = impl->T_6_F;
  auto fromFlange = [&](const std::string& name) {
    const auto& lp = impl->links.at(name);
    RFGRASP_CHECK(lp.chain_index == kArmDof, "tool frames must hang below the last joint");
    return T_6_F.inverse() * lp.T_chain_link;
  };
  if (impl->links.at(spec.tcp_link).chain_index != kArmDof ||
      impl->links.at(spec.camera_link).chain_index != kArmDof) {
    return err(ErrorCode::kInvalidArgument,
               fmt::format("'{}' and '{}' must be fixed to the flange '{}'", spec.tcp_link,
                           spec.camera_link, spec.flange_link));
  }
  impl->T_F_E = fromFlange(spec.tcp_link);
  impl->T_F_C = fromFlange(spec.camera_link);

  // Collision spheres from each link's primitive collision shapes.
  for (const auto& [name, lp] : impl->links) {
    auto link = model->getLink(name);
    for (const auto& collision : link->collision_array) {
      if (!collision || !collision->geometry) continue;
      auto cover = coverShape(*collision->geometry);
      if (!cover)
        return std::unexpected(cover.error().withContext(source_name + ": link '" + name + "'"));
      const Pose T_L_S = toPose(collision->origin);
      CollisionShape shape{name, CollisionShape::Kind::kSphere, T_L_S, Vec3::Zero()};
      const urdf::Geometry& g = *collision->geometry;
      if (g.type == urdf::Geometry::BOX) {
        const auto& b = static_cast<const urdf::Box&>(g);
        shape.kind = CollisionShape::Kind::kBox;
        shape.size_m = Vec3(b.dim.x, b.dim.y, b.dim.z);
      } else if (g.type == urdf::Geometry::CYLINDER) {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        shape.kind = CollisionShape::Kind::kCylinder;
        shape.size_m = Vec3(c.radius, c.radius, c.length);
      } else {
        shape.size_m = Vec3::Constant(static_cast<const urdf::Sphere&>(g).radius);
      }
      impl->shapes.push_back(shape);
      for (const auto& [c, r] : *cover) {
        impl->spheres.push_back({name, lp.chain_index, lp.T_chain_link * (T_L_S * c), r});
      }
    }
  }

  impl->dh = detectUrDh(impl->origin, impl->axis, impl->T_6_F);
  return RobotModel(std::move(impl));
}

void RobotModel::setBasePose(const Pose& T_W_B) { impl_->T_W_B = T_W_B; }
const Pose& RobotModel::basePose() const { return impl_->T_W_B; }
void RobotModel::setHandEye(const Pose& T_F_C) { impl_->T_F_C = T_F_C; }
const std::vector<std::string>& RobotModel::jointNames() const { return impl_->joint_names; }
const JointLimits& RobotModel::limits() const { return impl_->limits; }
void RobotModel::setAccelerationLimits(const JointVector& a) {
  impl_->limits.acceleration_rad_s2 = a;
}
const std::optional<UrDh>& RobotModel::urDh() const { return impl_->dh; }
const Pose& RobotModel::flangeToTcp() const { return impl_->T_F_E; }
const Pose& RobotModel::flangeToCamera() const { return impl_->T_F_C; }
const std::vector<CollisionSphere>& RobotModel::collisionSpheres() const { return impl_->spheres; }
const std::vector<CollisionShape>& RobotModel::collisionShapes() const { return impl_->shapes; }

Expected<void> RobotModel::checkLimits(const JointVector& q) const {
  for (int j = 0; j < kArmDof; ++j) {
    if (!std::isfinite(q[j]) || q[j] < impl_->limits.lower_rad[j] ||
        q[j] > impl_->limits.upper_rad[j]) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("joint {} ('{}') at {:.4f} rad is outside [{:.4f}, {:.4f}] rad",
                              j + 1, impl_->joint_names[j], q[j], impl_->limits.lower_rad[j],
                              impl_->limits.upper_rad[j]));
    }
  }
  return {};
}

Expected<Pose> RobotModel::linkPose(const JointVector& q, const std::string& link) const {
  auto it = impl_->links.find(link);
  if (it == impl_->links.end()) {
    return fail(ErrorCode::kNotFound, fmt::format("{}: no link '{}' below '{}'", impl_->source,
                                                  link, impl_->spec.base_link));
  }
  return impl_->placeLink(impl_->chainFrames(q), it->second);
}

Pose RobotModel::flangePose(const JointVector& q) const {
  return impl_->T_W_B * impl_->chainFrames(q)[kArmDof] * impl_->T_6_F;
}
Pose RobotModel::tcpPose(const JointVector& q) const { return flangePose(q) * impl_->T_F_E; }
Pose RobotModel::cameraPose(const JointVector& q) const { return flangePose(q) * impl_->T_F_C; }

Eigen::Matrix<double, 6, kArmDof> RobotModel::jacobianAt(const JointVector& q,
                                                         const Vec3& p_F) const {
  const auto frames = impl_->chainFrames(q);
  const Pose T_W_F = impl_->T_W_B * frames[kArmDof] * impl_->T_6_F;
  const Vec3 p_W = T_W_F * p_F;
  Eigen::Matrix<double, 6, kArmDof> J;
  for (int k = 0; k < kArmDof; ++k) {
    // Joint k rotates about its axis through the origin of its joint frame.
    const Pose T_W_Jk = impl_->T_W_B * frames[k] * impl_->origin[k];
    const Vec3 z = T_W_Jk.linear() * impl_->axis[k];
    J.block<3, 1>(0, k) = z.cross(p_W - T_W_Jk.translation());
    J.block<3, 1>(3, k) = z;
  }
  return J;
}

Eigen::Matrix<double, 6, kArmDof> RobotModel::jacobian(const JointVector& q) const {
  return jacobianAt(q, impl_->T_F_E.translation());
}

std::vector<PlacedSphere> RobotModel::placedSpheres(const JointVector& q) const {
  const auto frames = impl_->chainFrames(q);
  std::vector<PlacedSphere> out;
  out.reserve(impl_->spheres.size());
  for (const auto& s : impl_->spheres) {
    out.push_back({s.link, impl_->T_W_B * (frames[s.chain_index] * s.center_J), s.radius_m});
  }
  return out;
}

Expected<std::vector<JointVector>> RobotModel::inverseKinematicsFlange(const Pose& T_W_F) const {
  if (!impl_->dh) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("{}: analytic IK needs a UR-family chain (DH structure of UR arms); "
                            "this one is not",
                            impl_->source));
  }
  const Pose T_B_F = impl_->T_W_B.inverse() * T_W_F;
  auto raw = solveUrIk(*impl_->dh, T_B_F * impl_->T_6_F.inverse(), 0.0);
  if (!raw) return std::unexpected(raw.error());
  std::vector<JointVector> out;
  int outside = 0;
  for (const JointVector& s : *raw) {
    auto q = representativeWithinLimits(s, impl_->limits, JointVector::Zero());
    if (q) {
      out.push_back(*q);
    } else {
      ++outside;
    }
  }
  if (out.empty()) {
    return fail(ErrorCode::kUnreachable,
                fmt::format("pose is within reach but all {} IK solutions are outside the joint "
                            "limits",
                            outside));
  }
  return out;
}

Expected<std::vector<JointVector>> RobotModel::inverseKinematics(const Pose& T_W_E) const {
  return inverseKinematicsFlange(T_W_E * impl_->T_F_E.inverse());
}

Expected<JointVector> RobotModel::inverseKinematicsNearest(const Pose& T_W_E,
                                                           const JointVector& seed) const {
  return nearestSolution(T_W_E, seed, std::nullopt);
}

Expected<JointVector> RobotModel::inverseKinematicsNearest(const Pose& T_W_E,
                                                           const JointVector& seed,
                                                           ElbowSide elbow) const {
  return nearestSolution(T_W_E, seed, elbow);
}

Expected<JointVector> RobotModel::nearestSolution(const Pose& T_W_E, const JointVector& seed,
                                                  std::optional<ElbowSide> elbow) const {
  if (!impl_->dh) return std::unexpected(inverseKinematics(T_W_E).error());
  const Pose T_B_F = impl_->T_W_B.inverse() * T_W_E * impl_->T_F_E.inverse();
  auto raw = solveUrIk(*impl_->dh, T_B_F * impl_->T_6_F.inverse(), seed[5]);
  if (!raw) return std::unexpected(raw.error());
  std::optional<JointVector> best;
  double best_d = 0.0;
  bool other_side = false;
  for (const JointVector& s : *raw) {
    auto q = representativeWithinLimits(s, impl_->limits, seed);
    if (!q) continue;
    if (elbow && ((*elbow == ElbowSide::kPositive && (*q)[2] < 0.0) ||
                  (*elbow == ElbowSide::kNegative && (*q)[2] > 0.0))) {
      other_side = true;
      continue;
    }
    JointVector w = *q - seed;
    w[5] *= kLastJointWeight;
    const double d = w.squaredNorm();
    if (!best || d < best_d) {
      best = q;
      best_d = d;
    }
  }
  if (!best) {
    return fail(ErrorCode::kUnreachable,
                other_side ? "pose is within reach only with the elbow bent the other way"
                           : "pose is within reach but every IK solution is outside the joint "
                             "limits");
  }
  return *best;
}

}  // namespace rfgrasp::robot
