#pragma once
// `rfgrasp-calibrate hand-eye`: the wrist camera's mount from a ChArUco board lying on the
// table. The arm visits views of the board planned with the model's current mount (so they
// need only be roughly right), the camera's frame at each is detected, cv::calibrateHandEye
// solves the mount, and the result goes to the calibration file with its residual. The arm
// moves joint-linearly between views: clear the table but for the board, and stand by the
// e-stop. On a simulated (or emulated) cell, the board is put on an empty table.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

#include "core/calibration/charuco_board.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/calibration/view_poses.hpp"
#include "core/config/cell_config.hpp"
#include "core/hw/interfaces.hpp"
#include "core/robot/robot_model.hpp"
#include "sim/render/renderer.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::tools {

struct HandEyeOptions {
  calibration::CharucoBoardSpec board;
  /// The board's centre on the table (world frame) and its turn about the vertical; its
  /// squares' x along the world x at yaw 0.
  std::vector<double> board_center_W = {0.65, 0.0};
  double board_yaw_rad = 0.0;
  calibration::ViewPoseOptions views;
  double velocity_fraction = 0.2;  ///< of the joint velocity limits, between views
  std::string out_path;            ///< empty: the config's `calibration` file
};

/// The board lying face up on the table, centred at `options.board_center_W`.
geometry::Pose boardPose(const config::CellConfig& cfg, const HandEyeOptions& options);

/// A simulated cell's table for the calibration: empty but for the scene's first target, moved
/// to the set-aside corner (a scene names one).
Expected<sim::Scene> calibrationTable(const config::CellConfig& cfg,
                                      const robot::RobotModel& robot);

/// The board at boardPose as a print on the simulated table (sim::SimCellOptions::decals).
Expected<std::vector<sim::RenderPrimitive>> handEyeBoard(const config::CellConfig& cfg,
                                                         const HandEyeOptions& options);

struct HandEyeRun {
  calibration::HandEyeResult result;
  int views_planned = 0, views_seen = 0;
  std::vector<std::string> skipped;  ///< why a view gave no sample
};

/// Visits the views planned with `planning_model`, collects samples (the flange from the arm's
/// joint state, the board from the frame), solves the mount and brings the arm back where it
/// started. Fails naming the view or the step.
Expected<HandEyeRun> collectAndSolveHandEye(const robot::RobotModel& planning_model, hw::Arm& arm,
                                            hw::Camera& camera, const geometry::Pose& T_W_T,
                                            const HandEyeOptions& options);

void addHandEyeOptions(CLI::App& cmd, HandEyeOptions& options);

/// The whole command: opens the cell's devices (a simulated cell gets the board on an empty
/// table), runs collectAndSolveHandEye, writes the hand_eye section and prints the result.
Expected<void> runHandEye(const config::CellConfig& cfg,
                          std::shared_ptr<const robot::RobotModel> robot,
                          const HandEyeOptions& options, std::ostream& out);

}  // namespace rfgrasp::tools
