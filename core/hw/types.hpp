#pragma once
// Values that cross the hardware interfaces. Plain data: no driver, transport or thread here.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::hw {

/// Seconds on the cell's monotonic clock (the driver's, or simulated time).
using Timestamp = double;

struct JointState {
  JointVector q = JointVector::Zero();   ///< positions, rad
  JointVector qd = JointVector::Zero();  ///< velocities, rad/s
  Timestamp stamp_s = 0.0;
};

/// One waypoint of a joint trajectory; the arm interpolates between waypoints.
struct TrajectoryPoint {
  JointVector q = JointVector::Zero();
  double time_from_start_s = 0.0;
};

/// A time-parameterised joint path; the first point is where the arm is expected to start.
struct JointTrajectory {
  std::vector<TrajectoryPoint> points;
};

/// Why a device stopped serving; set until an explicit reset.
enum class FaultKind {
  kNone,
  kProtectiveStop,  ///< the arm hit something or exceeded a force limit
  kEmergencyStop,   ///< e-stop pressed or commanded
  kLimitViolation,  ///< a command outside joint, velocity or acceleration limits reached the driver
  kCommunication,   ///< the device stopped answering
  kDevice,          ///< the device reported an internal error
};

struct Fault {
  FaultKind kind = FaultKind::kNone;
  std::string message;
  [[nodiscard]] bool active() const { return kind != FaultKind::kNone; }
};

const char* toString(FaultKind kind);

/// How a trajectory execution ended. A fault or cancel is an outcome, not an error.
struct ExecutionResult {
  enum class Status { kCompleted, kCanceled, kFaulted };
  Status status = Status::kCompleted;
  JointState final_state;
  Fault fault;  ///< set when status == kFaulted
};

struct GripperState {
  double width_m = 0.0;          ///< current finger opening
  bool object_detected = false;  ///< fingers stopped before closing fully (an object is held)
  Fault fault;
};

/// Pinhole intrinsics of a colour-aligned depth stream.
struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 615.0;
  double fy_px = 615.0;
  double cx_px = 320.0;
  double cy_px = 240.0;
  double depth_min_m = 0.16;  ///< D415 minimum range at 640x480
  double depth_max_m = 3.0;
};

/// An RGB-D frame, colour and depth registered pixel for pixel.
struct RgbdFrame {
  CameraIntrinsics intrinsics;
  std::vector<std::uint8_t> rgb;  ///< width*height*3, row-major, R G B
  std::vector<float> depth_m;     ///< width*height, 0 where invalid
  Timestamp stamp_s = 0.0;
  /// Pose of the optical frame (z forward, x right, y down) in the world at capture time, when
  /// the driver knows it; the engine otherwise computes it from the joint state.
  geometry::Pose T_W_C = geometry::Pose::Identity();
};

/// A 96-bit EPC, most significant byte first.
using Epc = std::array<std::uint8_t, 12>;

/// One tag read as an Impinj-class reader reports it over LLRP.
struct TagRead {
  Epc epc{};
  int antenna = 0;            ///< antenna port, 1-based as readers number them
  double frequency_hz = 0.0;  ///< channel frequency of this read
  double phase_rad = 0.0;     ///< reported phase in [0, 2*pi)
  double rssi_dbm = 0.0;
  Timestamp stamp_s = 0.0;
};

/// A fixed antenna of the reader and where it is.
struct AntennaInfo {
  int port = 0;
  geometry::Pose T_W_A = geometry::Pose::Identity();  ///< boresight along the antenna's +z
};

}  // namespace rfgrasp::hw
