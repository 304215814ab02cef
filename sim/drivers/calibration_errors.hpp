#pragma once
// How the simulated cell's installation really differs from its config (sim.sensors:
// independent): the camera's mount on the flange, the arm's joint zeros and the antennas'
// poses, each off by an error drawn once per cell from the sim seed. The system above core/hw
// still believes the config; only the simulated devices know the truth.
//
// Sizes (CalibrationErrorSigmas), each the RMS magnitude of the 3-D error (per axis:
// magnitude / sqrt(3)):
//  - hand-eye: 2 mm and 0.3 deg, the residual of a good hand-eye calibration (the bound that
//    rfgrasp-calibrate's own hand-eye test holds its solution to);
//  - joint encoders: 0.0025 rad (0.14 deg) per joint, an offset between each joint's reported
//    and true zero that stands for a UR5e's uncalibrated kinematics: it puts the tcp about
//    3 mm RMS off at the cell's home pose (calibration_errors_test measures it), the few
//    millimetres of absolute error an arm has before a kinematic calibration;
//  - antennas: 1 cm and 2 deg, an installation measured with a tape and a level.
// These are modelling choices of that size, not measurements of one cell.

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::sim {

struct CalibrationErrorSigmas {
  double hand_eye_m = 0.002;
  double hand_eye_rad = geometry::degToRad(0.3);
  double encoder_rad = 0.0025;  ///< per joint
  double antenna_m = 0.01;
  double antenna_rad = geometry::degToRad(2.0);
};

/// One antenna's true pose in its configured frame: T_W_A(true) = T_W_A(config) * T_Ac_At.
struct AntennaPoseError {
  int port = 0;
  geometry::Pose T_Ac_At = geometry::Pose::Identity();
};

struct CalibrationErrors {
  /// The true optical frame in the configured one: T_W_C(true) = T_W_C(configured) * T_Cc_Ct,
  /// i.e. the true hand-eye is the configured T_F_C * T_Cc_Ct.
  geometry::Pose T_Cc_Ct = geometry::Pose::Identity();
  /// What each joint reports over where it stands: q_reported = q_true + encoder_offset_rad,
  /// so an arm commanded to q stands at q - encoder_offset_rad and reports q.
  JointVector encoder_offset_rad = JointVector::Zero();
  /// By antenna port; a port not listed is where the config says.
  std::vector<AntennaPoseError> antennas;
};

/// Draws the errors of a cell from `seed` (deterministic): a Gaussian rotation vector and
/// translation per rigid error, a Gaussian offset per joint, one pose error per port listed.
CalibrationErrors drawCalibrationErrors(std::uint64_t seed, const std::vector<int>& antenna_ports,
                                        const CalibrationErrorSigmas& sigmas = {});

/// Moves each antenna of a channel's config (anything with `port` and `T_W_A`) to its true
/// pose and returns them as configured (what the reader reports).
template <class Antenna>
std::vector<hw::AntennaInfo> moveToTruePoses(const CalibrationErrors& errors,
                                             std::vector<Antenna>& antennas) {
  std::vector<hw::AntennaInfo> configured;
  for (Antenna& a : antennas) {
    configured.push_back({a.port, a.T_W_A});
    for (const AntennaPoseError& e : errors.antennas) {
      if (e.port == a.port) a.T_W_A = a.T_W_A * e.T_Ac_At;
    }
  }
  return configured;
}

/// One line for a log: the hand-eye offset (mm, deg), the encoder offsets (mrad) and each
/// antenna's offset (mm, deg).
std::string describe(const CalibrationErrors& errors);

/// The translation norm (m) and rotation angle (rad) of a rigid error.
double translationError_m(const geometry::Pose& T);
double rotationError_rad(const geometry::Pose& T);

}  // namespace rfgrasp::sim
