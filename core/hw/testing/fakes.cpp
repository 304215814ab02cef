#include "core/hw/testing/fakes.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/hw/trajectory.hpp"

namespace rfgrasp::hw::testing {

FakeArm::FakeArm(JointLimits limits, JointVector q0) : limits_(std::move(limits)) { state_.q = q0; }

Expected<JointState> FakeArm::jointState() { return state_; }

Expected<ExecutionResult> FakeArm::execute(const JointTrajectory& trajectory,
                                           const std::atomic<bool>* cancel) {
  if (fault_.active()) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("arm is in fault ({}: {}); reset it before moving",
                            toString(fault_.kind), fault_.message));
  }
  if (auto ok = checkTrajectory(trajectory, limits_); !ok) return std::unexpected(ok.error());
  if ((trajectory.points.front().q - state_.q).cwiseAbs().maxCoeff() > 1e-3) {
    return fail(ErrorCode::kInvalidArgument,
                "trajectory does not start at the arm's current joint state");
  }
  executed_.push_back(trajectory);
  ExecutionResult result;
  const double duration = trajectoryDuration(trajectory);
  if (pending_fault_) {
    state_.q = sampleTrajectory(trajectory, duration / 2.0);
    state_.stamp_s += duration / 2.0;
    fault_ = *pending_fault_;
    pending_fault_.reset();
    result.status = ExecutionResult::Status::kFaulted;
    result.fault = fault_;
  } else if (cancel != nullptr && cancel->load()) {
    result.status = ExecutionResult::Status::kCanceled;
  } else {
    state_.q = trajectory.points.back().q;
    state_.stamp_s += duration;
  }
  result.final_state = state_;
  return result;
}

Expected<void> FakeArm::resetFault() {
  if (latched_) {
    return fail(
        ErrorCode::kFailedPrecondition,
        fmt::format("cannot reset: the cause of the fault is still present ({})", fault_.message));
  }
  fault_ = Fault{};
  return {};
}

Expected<GripperState> FakeGripper::open(double /*speed_m_s*/) {
  if (state_.fault.active()) {
    return fail(ErrorCode::kFailedPrecondition, "gripper fault: " + state_.fault.message);
  }
  state_.width_m = max_width_m_;
  state_.object_detected = false;
  return state_;
}

Expected<GripperState> FakeGripper::close(double force_n, double /*speed_m_s*/) {
  if (state_.fault.active()) {
    return fail(ErrorCode::kFailedPrecondition, "gripper fault: " + state_.fault.message);
  }
  if (force_n <= 0.0) {
    return fail(ErrorCode::kInvalidArgument, "grip force must be positive");
  }
  state_.object_detected = object_width_m_.has_value() && *object_width_m_ < max_width_m_;
  state_.width_m = state_.object_detected ? *object_width_m_ : 0.0;
  return state_;
}

Expected<RgbdFrame> FakeCamera::capture() {
  if (frames_.empty()) return fail(ErrorCode::kUnavailable, "camera delivered no frame");
  RgbdFrame frame = frames_.front();
  if (frames_.size() > 1) frames_.pop_front();
  return frame;
}

Expected<std::vector<TagRead>> FakeRfReader::readCycle(double duration_s) {
  if (unavailable_) return fail(ErrorCode::kUnavailable, "RF reader did not answer");
  if (duration_s <= 0.0) {
    return fail(ErrorCode::kInvalidArgument, "read cycle duration must be positive");
  }
  if (cycles_.empty()) return std::vector<TagRead>{};
  auto cycle = std::move(cycles_.front());
  cycles_.pop_front();
  return cycle;
}

}  // namespace rfgrasp::hw::testing
