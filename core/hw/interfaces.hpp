#pragma once
// Abstract hardware interfaces. The real drivers and the simulated cell implement these; nothing
// above core/hw knows which one it has. Calls block until done (the engine owns the threads);
// bad commands return an Error, device faults are reported as data.

#include <atomic>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::hw {

class Arm {
 public:
  virtual ~Arm() = default;
  virtual Expected<JointState> jointState() = 0;
  /// Executes a trajectory whose first point is the current state. Returns an error (and does
  /// not move) when the trajectory is malformed or outside limits; returns kFaulted when the
  /// arm stops on a fault during motion, kCanceled when *cancel became true (the arm stops
  /// with a controlled deceleration).
  virtual Expected<ExecutionResult> execute(const JointTrajectory& trajectory,
                                            const std::atomic<bool>* cancel) = 0;
  /// Stops any motion at once.
  virtual void stop() = 0;
  [[nodiscard]] virtual Fault fault() const = 0;
  /// Clears a fault; fails if its cause persists (e.g. e-stop still engaged).
  virtual Expected<void> resetFault() = 0;
};

class Gripper {
 public:
  virtual ~Gripper() = default;
  virtual Expected<GripperState> open(double speed_m_s) = 0;
  /// Closes until the fingers meet or stall on an object at the given force.
  virtual Expected<GripperState> close(double force_n, double speed_m_s) = 0;
  virtual Expected<GripperState> state() = 0;
  [[nodiscard]] virtual double maxWidth_m() const = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  [[nodiscard]] virtual CameraIntrinsics intrinsics() const = 0;
  /// Captures one registered RGB-D frame; kUnavailable when the camera delivers none in time.
  virtual Expected<RgbdFrame> capture() = 0;
};

class RfReader {
 public:
  virtual ~RfReader() = default;
  [[nodiscard]] virtual std::vector<AntennaInfo> antennas() const = 0;
  /// Runs one inventory cycle of `duration_s` over all antennas and hopped channels.
  virtual Expected<std::vector<TagRead>> readCycle(double duration_s) = 0;
};

}  // namespace rfgrasp::hw
