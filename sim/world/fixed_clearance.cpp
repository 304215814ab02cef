#include "sim/world/fixed_clearance.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>

#include "sim/world/bullet_shapes.hpp"

namespace rfgrasp::sim {

namespace {

using bullet::makeShape;
using bullet::toBt;

struct Placed {
  std::string name;
  std::unique_ptr<btConvexShape> shape;
  btTransform T;
  btVector3 lo, hi;  // world AABB
};

}  // namespace

struct FixedClearance::Impl {
  const robot::RobotModel& robot;
  std::vector<Placed> fixed;
  struct Link {
    std::string name;
    Pose T_L_S;
    std::unique_ptr<btConvexShape> shape;
  };
  std::vector<Link> links;
  mutable std::string nearest_link, nearest_body;

  explicit Impl(const robot::RobotModel& r) : robot(r) {}

  void addBody(const std::string& name, const Occluder& o) {
    for (const BoxPart& part : occluderParts(o)) {
      Placed p;
      p.name = name;
      p.shape = makeShape(Box{part.size_m});
      p.T = toBt(o.T_W_O * part.T_O_P);
      p.shape->getAabb(p.T, p.lo, p.hi);
      fixed.push_back(std::move(p));
    }
  }
};

FixedClearance::FixedClearance(const Scene& scene, const robot::RobotModel& robot)
    : impl_(std::make_unique<Impl>(robot)) {
  for (const Occluder& o : scene.occluders) {
    if (o.fixed) impl_->addBody(o.name, o);
  }
  for (const Occluder& b : scene.place_bins) impl_->addBody(b.name, b);
  for (const robot::CollisionShape& s : robot.collisionShapes()) {
    Impl::Link l;
    l.name = s.link;
    l.T_L_S = s.T_L_S;
    l.shape = makeShape(bullet::armShape(s));
    impl_->links.push_back(std::move(l));
  }
}

FixedClearance::~FixedClearance() = default;

double FixedClearance::distance(const JointVector& q, double beyond_m) const {
  Impl& m = *impl_;
  m.nearest_link.clear();
  m.nearest_body.clear();
  double best = beyond_m;
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  for (const Impl::Link& l : m.links) {
    auto T_W_L = m.robot.linkPose(q, l.name);
    if (!T_W_L) continue;
    const btTransform T = toBt(*T_W_L * l.T_L_S);
    btVector3 lo, hi;
    l.shape->getAabb(T, lo, hi);
    for (const Placed& f : m.fixed) {
      // Boxes further apart than the best so far cannot come nearer.
      bool apart = false;
      for (int a = 0; a < 3 && !apart; ++a) {
        apart = lo[a] - f.hi[a] > best || f.lo[a] - hi[a] > best;
      }
      if (apart) continue;
      btGjkPairDetector gjk(l.shape.get(), f.shape.get(), &simplex, &epa);
      btGjkPairDetector::ClosestPointInput in;
      in.m_transformA = T;
      in.m_transformB = f.T;
      btPointCollector out;
      gjk.getClosestPoints(in, out, nullptr);
      if (out.m_hasResult && out.m_distance < best) {
        best = out.m_distance;
        m.nearest_link = l.name;
        m.nearest_body = f.name;
      }
    }
  }
  return best;
}

const std::string& FixedClearance::nearestLink() const { return impl_->nearest_link; }
const std::string& FixedClearance::nearestBody() const { return impl_->nearest_body; }

}  // namespace rfgrasp::sim
