// The engine's motions: executing a trajectory (travel accounting, protective stops backed out
// of), joint moves, straight tcp paths by IK on the home elbow, and joint moves to a pose. No
// other file of the engine calls hw::Arm::execute.
#include <fmt/format.h>

#include <cmath>

#include "core/engine/run.hpp"

namespace rfgrasp::engine {

namespace {
// The shortest time between two waypoints of the engine's own motions.
constexpr double kMinStep_s = 0.04;

Halt unreachable(const Vec3& p, const Error& why) {
  return failure(
      fmt::format("cannot reach [{:.3f} {:.3f} {:.3f}]: {}", p.x(), p.y(), p.z(), why.message));
}
}  // namespace

Expected<JointVector> Run::currentQ() {
  auto s = e.dev_.arm.jointState();
  if (!s) return std::unexpected(s.error());
  return s->q;
}

Halt Run::noJointState(const Error& err) const {
  return faultHalt("arm did not report its joint state", err);
}

double Run::pathLength(const hw::JointTrajectory& traj) const {
  double len = 0.0;
  Vec3 prev = e.robot_->tcpPose(traj.points.front().q).translation();
  for (std::size_t i = 1; i < traj.points.size(); ++i) {
    for (int k = 1; k <= 4; ++k) {
      const JointVector q =
          traj.points[i - 1].q + (traj.points[i].q - traj.points[i - 1].q) * (k / 4.0);
      const Vec3 p = e.robot_->tcpPose(q).translation();
      len += (p - prev).norm();
      prev = p;
    }
  }
  return len;
}

std::optional<Halt> Run::execute(const hw::JointTrajectory& traj, bool tolerate_contact,
                                 bool* contact) {
  if (auto h = checkCancel()) return h;
  auto r = e.dev_.arm.execute(traj, &cancel);
  if (!r) return faultHalt("arm refused a motion", r.error());
  // Distance actually travelled: up to where the arm stopped.
  hw::JointTrajectory done = traj;
  std::size_t passed = traj.points.size();  // waypoints behind the arm where it stopped
  if (r->status != hw::ExecutionResult::Status::kCompleted) {
    // Truncate to the final state (approximation: the path to the nearest waypoint).
    std::size_t best = 0;
    double best_d = 1e9;
    for (std::size_t i = 0; i < traj.points.size(); ++i) {
      const double d = (traj.points[i].q - r->final_state.q).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    done.points.resize(best + 1);
    done.points.push_back({r->final_state.q, done.points.back().time_from_start_s + 1.0});
    passed = std::max<std::size_t>(best, 1);  // the nearest may lie just ahead
  }
  if (done.points.size() >= 2) {
    const double len = pathLength(done);
    report.traveled_m += len;
    // Servoing (its Leg is current) counts to exploration_m over the whole task.
    if (counting == &report.until_grasp.exploring_m) report.exploration_m += len;
    if (!target_grasped) {
      report.traveled_until_grasp_m = report.traveled_m;
      if (counting != nullptr) *counting += len;
    }
  }
  switch (r->status) {
    case hw::ExecutionResult::Status::kCompleted:
      return std::nullopt;
    case hw::ExecutionResult::Status::kCanceled:
      return Halt{TaskState::kCanceled, "canceled by request; the arm stopped", false};
    case hw::ExecutionResult::Status::kFaulted:
      if (tolerate_contact && r->fault.kind == hw::FaultKind::kProtectiveStop) {
        if (auto reset = e.dev_.arm.resetFault(); !reset) {
          return faultHalt("arm fault could not be cleared", reset.error());
        }
        if (contact != nullptr) *contact = true;
        last_contact = r->fault.message;
        return std::nullopt;
      }
      if (r->fault.kind == hw::FaultKind::kProtectiveStop && contacts_left > 0) {
        std::vector<JointVector> back{r->final_state.q};
        for (std::size_t i = passed; i-- > 0;) back.push_back(traj.points[i].q);
        return backOut(back, r->fault.message);
      }
      {
        const Vec3 at = e.robot_->tcpPose(r->final_state.q).translation();
        return Halt{TaskState::kFailed,
                    fmt::format("arm fault: {} (the tcp stopped at [{:.3f} {:.3f} {:.3f}])",
                                r->fault.message, at.x(), at.y(), at.z()),
                    true};
      }
  }
  return std::nullopt;
}

// After a protective stop the task may go on from: resets the fault and takes the arm back
// along `way` (from where it stopped through the waypoints it had passed, to where the motion
// began), tolerating the contact it was stopped in, which a force-limited arm may withdraw
// from. Reported as a task.contact event. A halt without a fault, marked `contact`, for the
// caller to take as a motion that did not get there (a fault on the way back: a cell fault).
std::optional<Halt> Run::backOut(const std::vector<JointVector>& way, const std::string& why) {
  --contacts_left;
  if (auto reset = e.dev_.arm.resetFault(); !reset) {
    return faultHalt("arm fault could not be cleared", reset.error());
  }
  const Vec3 at = e.robot_->tcpPose(way.front()).translation();
  event(events::Contact{why, at, contacts_left});
  hw::JointTrajectory traj;
  double t = 0.0;
  for (const JointVector& q : way) {
    if (!traj.points.empty()) {
      t += hw::segmentDuration(traj.points.back().q, q, e.robot_->limits(),
                               e.config_.velocity_fraction, kMinStep_s);
    }
    traj.points.push_back({q, t});
  }
  if (traj.points.size() >= 2) {
    if (auto h = execute(traj, true)) return h;
  }
  return Halt{TaskState::kFailed,
              fmt::format("{}{} (the tcp stopped at [{:.3f} {:.3f} {:.3f}])", kBackedOut, why,
                          at.x(), at.y(), at.z()),
              false, true};
}

std::optional<Halt> Run::moveJoints(const JointVector& goal) {
  auto q = currentQ();
  if (!q) return noJointState(q.error());
  if ((goal - *q).cwiseAbs().maxCoeff() < 1e-6) return std::nullopt;
  return execute(
      hw::timeParameterize(*q, goal, e.robot_->limits(), e.config_.velocity_fraction, 30));
}

// The arm keeps the way its elbow bends at home (the side every IK solution of the engine's
// motions is taken from; crossing.hpp's CrossingSpec::elbow).
robot::RobotModel::ElbowSide Run::elbowSide() const {
  return e.config_.home_q[2] < 0.0 ? robot::RobotModel::ElbowSide::kNegative
                                   : robot::RobotModel::ElbowSide::kPositive;
}

Expected<JointVector> Run::ik(const Pose& T, const JointVector& seed) const {
  return e.robot_->inverseKinematicsNearest(T, seed, elbowSide());
}

std::optional<Halt> Run::moveLinear(const Pose& target, bool tolerate_contact, bool* contact,
                                    int steps) {
  return movePath(std::span(&target, 1), tolerate_contact, contact, steps);
}

std::optional<Halt> Run::movePath(std::span<const Pose> targets, bool tolerate_contact,
                                  bool* contact, int steps) {
  auto q = currentQ();
  if (!q) return noJointState(q.error());
  Pose start = e.robot_->tcpPose(*q);
  hw::JointTrajectory traj;
  traj.points.push_back({*q, 0.0});
  JointVector prev = *q;
  double t = 0.0;
  for (const Pose& target : targets) {
    // Turns of the tool are split finely enough to follow.
    const double turn = geometry::rotationDistance(start.linear(), target.linear());
    const int n = std::max(steps, static_cast<int>(std::ceil(turn / kMaxTurnStep_rad)));
    for (int k = 1; k <= n; ++k) {
      const Pose T = geometry::interpolatePose(start, target, static_cast<double>(k) / n);
      auto next = ik(T, prev);
      if (!next) return unreachable(T.translation(), next.error());
      // Between two waypoints the joints move in a straight line: a jump of the arm's joints
      // there is another IK branch, and the arm would sweep far off the tcp's line.
      const double jump = (*next - prev).head<5>().cwiseAbs().maxCoeff();
      if (jump > kMaxArmJointStep_rad) {
        return failure(fmt::format(
            "cannot follow a straight line to [{:.3f} {:.3f} {:.3f}]: the arm would have to "
            "change its configuration on the way (a joint turns {:.2f} rad between two "
            "waypoints {:.3f} m apart)",
            target.translation().x(), target.translation().y(), target.translation().z(), jump,
            (T.translation() - e.robot_->tcpPose(prev).translation()).norm()));
      }
      t += hw::segmentDuration(prev, *next, e.robot_->limits(), e.config_.velocity_fraction,
                               kMinStep_s);
      traj.points.push_back({*next, t});
      prev = *next;
    }
    start = target;
  }
  return execute(traj, tolerate_contact, contact);
}

std::optional<Halt> Run::moveTo(const Pose& target) {
  auto q = currentQ();
  if (!q) return noJointState(q.error());
  auto goal = ik(target, *q);
  if (!goal) return unreachable(target.translation(), goal.error());
  return moveJoints(*goal);
}

}  // namespace rfgrasp::engine
