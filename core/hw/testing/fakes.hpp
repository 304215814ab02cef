#pragma once
// Scripted test doubles of the hardware interfaces, for tests of the layers above core/hw.
// Single-threaded: a test drives them from one thread.

#include <deque>
#include <optional>
#include <vector>

#include "core/hw/interfaces.hpp"

namespace rfgrasp::hw::testing {

/// An arm that jumps to the end of every valid trajectory and records what it was given.
class FakeArm final : public Arm {
 public:
  explicit FakeArm(JointLimits limits, JointVector q0 = JointVector::Zero());

  Expected<JointState> jointState() override;
  Expected<ExecutionResult> execute(const JointTrajectory& trajectory,
                                    const std::atomic<bool>* cancel) override;
  void stop() override { ++stop_count_; }
  [[nodiscard]] Fault fault() const override { return fault_; }
  Expected<void> resetFault() override;

  /// The next execute() stops halfway with this fault.
  void injectFaultOnNextMotion(Fault fault) { pending_fault_ = std::move(fault); }
  /// Holds the fault: resetFault() fails until releaseFault() (like a pressed e-stop).
  void latchFault(Fault fault) {
    fault_ = std::move(fault);
    latched_ = true;
  }
  void releaseFault() { latched_ = false; }

  [[nodiscard]] const std::vector<JointTrajectory>& executed() const { return executed_; }
  [[nodiscard]] int stopCount() const { return stop_count_; }

 private:
  JointLimits limits_;
  JointState state_;
  Fault fault_;
  std::optional<Fault> pending_fault_;
  bool latched_ = false;
  std::vector<JointTrajectory> executed_;
  int stop_count_ = 0;
};

/// A gripper that closes to a scripted object width (or fully when there is none).
class FakeGripper final : public Gripper {
 public:
  explicit FakeGripper(double max_width_m = 0.085) : max_width_m_(max_width_m) {
    state_.width_m = max_width_m;
  }
  Expected<GripperState> open(double speed_m_s) override;
  Expected<GripperState> close(double force_n, double speed_m_s) override;
  Expected<GripperState> state() override { return state_; }
  [[nodiscard]] double maxWidth_m() const override { return max_width_m_; }

  /// The next close() stalls at this width (an object between the fingers).
  void setObjectWidth(std::optional<double> width_m) { object_width_m_ = width_m; }
  void setFault(Fault fault) { state_.fault = std::move(fault); }

 private:
  double max_width_m_;
  GripperState state_;
  std::optional<double> object_width_m_;
};

/// A camera that returns queued frames, then repeats the last one; none queued = unavailable.
class FakeCamera final : public Camera {
 public:
  explicit FakeCamera(CameraIntrinsics intrinsics) : intrinsics_(intrinsics) {}
  [[nodiscard]] CameraIntrinsics intrinsics() const override { return intrinsics_; }
  Expected<RgbdFrame> capture() override;
  void push(RgbdFrame frame) { frames_.push_back(std::move(frame)); }
  void clear() { frames_.clear(); }

 private:
  CameraIntrinsics intrinsics_;
  std::deque<RgbdFrame> frames_;
};

/// A reader that returns scripted read cycles, then empty cycles.
class FakeRfReader final : public RfReader {
 public:
  explicit FakeRfReader(std::vector<AntennaInfo> antennas) : antennas_(std::move(antennas)) {}
  [[nodiscard]] std::vector<AntennaInfo> antennas() const override { return antennas_; }
  Expected<std::vector<TagRead>> readCycle(double duration_s) override;
  void push(std::vector<TagRead> cycle) { cycles_.push_back(std::move(cycle)); }
  void setUnavailable(bool unavailable) { unavailable_ = unavailable; }

 private:
  std::vector<AntennaInfo> antennas_;
  std::deque<std::vector<TagRead>> cycles_;
  bool unavailable_ = false;
};

}  // namespace rfgrasp::hw::testing
