#include "tools/rfgrasp-calibrate/hand_eye_command.hpp"

#include <fmt/format.h>

#include "core/calibration/board_detection.hpp"
#include "core/config/calibration_file.hpp"
#include "core/engine/engine_config.hpp"
#include "core/hw/trajectory.hpp"
#include "daemon/cell.hpp"
#include "sim/render/charuco_print.hpp"
#include "tools/rfgrasp-calibrate/calibration_target.hpp"

namespace rfgrasp::tools {

namespace {

using geometry::Pose;
using geometry::Vec3;

Expected<void> moveTo(hw::Arm& arm, const robot::RobotModel& model, const JointVector& q,
                      double velocity_fraction) {
  auto now = arm.jointState();
  if (!now) return std::unexpected(now.error());
  const auto trajectory = hw::timeParameterize(now->q, q, model.limits(), velocity_fraction);
  auto done = arm.execute(trajectory, nullptr);
  if (!done) return std::unexpected(done.error());
  if (done->status != hw::ExecutionResult::Status::kCompleted) {
    return fail(
        ErrorCode::kFailedPrecondition,
        fmt::format("the arm stopped: {} (clear its cause and run again)", done->fault.message));
  }
  return {};
}

}  // namespace

Expected<std::vector<sim::RenderPrimitive>> handEyeBoard(const config::CellConfig& cfg,
                                                         const HandEyeOptions& options) {
  return sim::charucoBoardPrimitives(options.board, boardPose(cfg, options),
                                     sim::labels::kExtraBase + 1000);
}

Expected<sim::Scene> calibrationTable(const config::CellConfig& cfg,
                                      const robot::RobotModel& robot) {
  auto scene = daemon::simScene(cfg, robot);
  if (!scene) return std::unexpected(scene.error());
  // A scene names a tagged target; the first one stays, in the set-aside corner.
  std::erase_if(scene->objects, [&](const sim::Object& o) {
    return scene->targets.empty() || o.name != scene->targets.front();
  });
  if (scene->objects.empty()) return fail(ErrorCode::kInternal, "the cell's scene has no target");
  scene->targets.resize(1);
  const Vec3 corner = engine::setAsidePlace(cfg);
  scene->objects.front().T_W_O.translation().head<2>() = corner.head<2>();
  scene->occluders.clear();
  scene->covers.clear();
  return scene;
}

Pose boardPose(const config::CellConfig& cfg, const HandEyeOptions& o) {
  const double c = std::cos(o.board_yaw_rad), s = std::sin(o.board_yaw_rad);
  Pose T_W_T = Pose::Identity();
  // Face up: the board's z (into it) points down, its x along the yaw.
  T_W_T.linear().col(0) = Vec3(c, s, 0.0);
  T_W_T.linear().col(1) = Vec3(s, -c, 0.0);
  T_W_T.linear().col(2) = Vec3(0.0, 0.0, -1.0);
  const Vec3 centre_W(o.board_center_W[0], o.board_center_W[1],
                      cfg.workspace.table_height_m + sim::kCharucoPrintDepth_m);
  T_W_T.translation() = centre_W - T_W_T.linear() * calibration::boardCenter_T(o.board);
  return T_W_T;
}

Expected<HandEyeRun> collectAndSolveHandEye(const robot::RobotModel& model, hw::Arm& arm,
                                            hw::Camera& camera, const Pose& T_W_T,
                                            const HandEyeOptions& options) {
  auto start = arm.jointState();
  if (!start) return std::unexpected(start.error().withContext("hand-eye: the arm's state"));
  auto plan = calibration::handEyeViews(model, options.board, T_W_T, start->q, options.views);
  if (!plan) return std::unexpected(plan.error());
  HandEyeRun run;
  run.views_planned = static_cast<int>(plan->views.size());
  std::vector<calibration::HandEyeSample> samples;
  for (std::size_t i = 0; i < plan->views.size(); ++i) {
    if (auto ok = moveTo(arm, model, plan->views[i].q, options.velocity_fraction); !ok) {
      return std::unexpected(ok.error().withContext(fmt::format("hand-eye: moving to view {}", i)));
    }
    auto frame = camera.capture();  // a frame newer than the motion
    if (!frame) return std::unexpected(frame.error().withContext("hand-eye: camera"));
    auto js = arm.jointState();
    if (!js) return std::unexpected(js.error());
    auto seen = calibration::detectBoard(*frame, camera.intrinsics(), options.board);
    if (!seen) {
      run.skipped.push_back(fmt::format("view {}: {}", i, seen.error().message));
      continue;
    }
    // The flange in the world frame: the base is fixed, so the mount comes out the same.
    samples.push_back({model.flangePose(js->q), seen->T_C_T});
  }
  run.views_seen = static_cast<int>(samples.size());
  if (auto ok = moveTo(arm, model, start->q, options.velocity_fraction); !ok) {
    return std::unexpected(ok.error().withContext("hand-eye: moving back"));
  }
  auto solved = calibration::solveHandEye(samples);
  if (!solved) {
    return std::unexpected(solved.error().withContext(
        fmt::format("hand-eye: {} of {} views saw the board", run.views_seen, run.views_planned)));
  }
  run.result = std::move(*solved);
  return run;
}

void addHandEyeOptions(CLI::App& cmd, HandEyeOptions& o) {
  cmd.add_option("--squares-x", o.board.squares_x, "board squares along x")->capture_default_str();
  cmd.add_option("--squares-y", o.board.squares_y, "board squares along y")->capture_default_str();
  cmd.add_option("--square-m", o.board.square_m, "square side, m")->capture_default_str();
  cmd.add_option("--marker-m", o.board.marker_m, "marker side, m")->capture_default_str();
  cmd.add_option("--dictionary", o.board.dictionary, "ArUco dictionary")->capture_default_str();
  cmd.add_option("--board-at", o.board_center_W, "board centre on the table: x y (m, world)")
      ->expected(2)
      ->capture_default_str();
  cmd.add_option("--board-yaw", o.board_yaw_rad, "board turn about the vertical, rad")
      ->capture_default_str();
  cmd.add_option("--views", o.views.count, "views to visit")
      ->capture_default_str()
      ->check(CLI::Range(3, 60));
  cmd.add_option("--distance-m", o.views.distance_m, "camera to board centre")
      ->capture_default_str();
  cmd.add_option("--out", o.out_path, "calibration file (default: the config's)");
}

Expected<void> runHandEye(const config::CellConfig& cfg,
                          std::shared_ptr<const robot::RobotModel> robot,
                          const HandEyeOptions& options, std::ostream& out) {
  if (auto ok = calibration::validateBoardSpec(options.board); !ok) return ok;
  auto path = calibrationTarget(cfg, options.out_path);
  if (!path) return std::unexpected(path.error());
  const Pose T_W_T = boardPose(cfg, options);
  daemon::CellOverrides overrides;
  if (cfg.hardware == config::HardwareKind::kSimulated || cfg.devices.emulator) {
    auto scene = calibrationTable(cfg, *robot);
    if (!scene) return std::unexpected(scene.error());
    overrides.scene = std::move(*scene);
    auto board = handEyeBoard(cfg, options);
    if (!board) return std::unexpected(board.error());
    overrides.decals = std::move(*board);
  }
  auto cell = daemon::openDevices(cfg, robot, overrides);
  if (!cell) return std::unexpected(cell.error());
  auto run = collectAndSolveHandEye(*robot, (*cell)->arm(), (*cell)->camera(), T_W_T, options);
  if (!run) return std::unexpected(run.error());
  for (const auto& s : run->skipped) out << "skipped " << s << "\n";
  const auto& r = run->result;
  config::HandEyeCalibration he{r.T_F_C, r.residual_m, r.residual_rad, run->views_seen,
                                config::utcNowIso8601()};
  config::CalibrationFile update;
  update.hand_eye = he;
  if (auto ok = config::updateCalibrationFile(*path, update); !ok) return ok;
  const Vec3 t = r.T_F_C.translation();
  const Vec3 rpy = geometry::rpyFromRotation(r.T_F_C.rotation());
  out << fmt::format(
      "hand-eye from {} of {} views: xyz [{:.4f}, {:.4f}, {:.4f}] m, rpy [{:.4f}, {:.4f}, "
      "{:.4f}] rad\nresidual: {:.2f} mm, {:.3f} deg (the board's spread in the base frame)\n",
      run->views_seen, run->views_planned, t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z(),
      1e3 * r.residual_m, geometry::radToDeg(r.residual_rad));
  const Vec3 moved = r.T_F_C.translation() - robot->flangeToCamera().translation();
  out << fmt::format("{:.1f} mm from the mount the cell used so far\n", 1e3 * moved.norm());
  printWrittenTo(cfg, *path, out);
  return {};
}

}  // namespace rfgrasp::tools
