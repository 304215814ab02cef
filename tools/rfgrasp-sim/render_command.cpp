#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/robot/robot_model.hpp"
#include "sim/render/renderer.hpp"
#include "sim/scene/scenario_yaml.hpp"
#include "tools/rfgrasp-sim/commands.hpp"

namespace rfgrasp::tools {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Expected<void> writeColor(const hw::RgbdFrame& f, const std::string& path) {
  cv::Mat rgb(f.intrinsics.height_px, f.intrinsics.width_px, CV_8UC3,
              const_cast<std::uint8_t*>(f.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(path, bgr))
    return fail(ErrorCode::kIo, fmt::format("{}: cannot write PNG", path));
  return {};
}

// 16-bit PNG in millimetres, 0 where invalid (the RealSense convention).
Expected<void> writeDepth(const hw::RgbdFrame& f, const std::string& path) {
  cv::Mat mm(f.intrinsics.height_px, f.intrinsics.width_px, CV_16UC1);
  for (int v = 0; v < mm.rows; ++v) {
    auto* row = mm.ptr<std::uint16_t>(v);
    for (int u = 0; u < mm.cols; ++u) {
      const float z = f.depth_m[static_cast<std::size_t>(v) * mm.cols + u];
      row[u] = static_cast<std::uint16_t>(std::clamp(std::lround(z * 1000.0f), 0L, 65535L));
    }
  }
  if (!cv::imwrite(path, mm))
    return fail(ErrorCode::kIo, fmt::format("{}: cannot write PNG", path));
  return {};
}

nlohmann::json poseJson(const geometry::Pose& T) {
  const geometry::Vec3 t = T.translation();
  const geometry::Vec3 rpy = geometry::rpyFromRotation(T.linear());
  return {{"xyz", {t.x(), t.y(), t.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
}

}  // namespace

int runRender(const RenderArgs& args) {
  nlohmann::json timing;
  auto t0 = Clock::now();
  auto scene = sim::loadScenarioFile(args.scenario_path);
  if (!scene) {
    std::fprintf(stderr, "rfgrasp-sim: %s\n", scene.error().message.c_str());
    return 2;
  }
  timing["load_scenario_ms"] = msSince(t0);

  t0 = Clock::now();
  geometry::Pose T_W_C;
  std::string camera_source;
  if (args.camera_xyz_rpy) {
    const auto& c = *args.camera_xyz_rpy;
    T_W_C = geometry::poseFromXyzRpy(geometry::Vec3(c[0], c[1], c[2]),
                                     geometry::Vec3(c[3], c[4], c[5]));
    camera_source = "--camera-xyz-rpy";
  } else {
    auto robot = robot::RobotModel::loadFile(args.robot_urdf);
    if (!robot) {
      std::fprintf(stderr, "rfgrasp-sim: %s (or pass --camera-xyz-rpy)\n",
                   robot.error().message.c_str());
      return 2;
    }
    if (auto within = robot->checkLimits(scene->initial_q); !within) {
      std::fprintf(stderr, "rfgrasp-sim: %s: initial_q: %s\n", args.scenario_path.c_str(),
                   within.error().message.c_str());
      return 2;
    }
    T_W_C = robot->cameraPose(scene->initial_q);
    camera_source = args.robot_urdf;
  }
  timing["camera_pose_ms"] = msSince(t0);

  t0 = Clock::now();
  auto renderer = sim::Renderer::create();
  if (!renderer) {
    std::fprintf(stderr, "rfgrasp-sim: %s\n", renderer.error().message.c_str());
    return 1;
  }
  const auto prims = sim::scenePrimitives(*scene);
  const sim::UpdateStats built = renderer->setScene(prims);
  timing["build_scene_ms"] = msSince(t0);

  sim::RenderOptions options;
  options.depth_noise = args.noise;
  options.invalidate_edges = args.noise;
  options.color_noise_levels = args.noise ? options.color_noise_levels : 0.0;
  options.lighting_variation = args.lighting_variation;
  options.shadows = args.shadows;
  std::mt19937_64 rng(args.seed);
  const hw::CameraIntrinsics K;  // D415 640x480
  std::vector<std::int32_t> labels;
  sim::Lighting lighting;
  // The first frame commits the Embree scene; time it and a second, steady-state frame.
  t0 = Clock::now();
  hw::RgbdFrame frame = renderer->render(T_W_C, K, options, rng, &labels, &lighting);
  timing["first_frame_ms"] = msSince(t0);
  t0 = Clock::now();
  std::mt19937_64 rng_again(args.seed);
  frame = renderer->render(T_W_C, K, options, rng_again, &labels, &lighting);
  timing["frame_ms"] = msSince(t0);

  t0 = Clock::now();
  const sim::View top = sim::topDownView(scene->table, args.topdown_width_px);
  sim::RenderOptions top_options = options;
  top_options.lighting_variation = false;
  std::mt19937_64 top_rng(args.seed);
  const hw::RgbdFrame topdown = renderer->render(top.T_W_C, top.K, top_options, top_rng);
  timing["topdown_ms"] = msSince(t0);

  t0 = Clock::now();
  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "rfgrasp-sim: %s: cannot create directory: %s\n", args.out_dir.c_str(),
                 ec.message().c_str());
    return 1;
  }
  const std::filesystem::path out(args.out_dir);
  for (const auto& written : {writeColor(frame, (out / "color.png").string()),
                              writeDepth(frame, (out / "depth.png").string()),
                              writeColor(topdown, (out / "topdown.png").string())}) {
    if (!written) {
      std::fprintf(stderr, "rfgrasp-sim: %s\n", written.error().message.c_str());
      return 1;
    }
  }
  timing["write_png_ms"] = msSince(t0);

  std::size_t valid = 0;
  for (float z : frame.depth_m) valid += z > 0.0f;
  nlohmann::json targets = nlohmann::json::array();
  for (const std::string& name : scene->targets) {
    for (std::size_t i = 0; i < scene->objects.size(); ++i) {
      if (scene->objects[i].name != name) continue;
      targets.push_back(
          {{"name", name}, {"visible_px", sim::countLabel(labels, static_cast<std::int32_t>(i))}});
    }
  }
  nlohmann::json report = {
      {"scenario", args.scenario_path},
      {"seed", args.seed},
      {"camera_source", camera_source},
      {"T_W_C", poseJson(T_W_C)},
      {"image",
       {{"width_px", K.width_px},
        {"height_px", K.height_px},
        {"fx_px", K.fx_px},
        {"fy_px", K.fy_px},
        {"cx_px", K.cx_px},
        {"cy_px", K.cy_px}}},
      {"topdown",
       {{"width_px", top.K.width_px},
        {"height_px", top.K.height_px},
        {"T_W_C", poseJson(top.T_W_C)}}},
      {"instances", renderer->instanceCount()},
      {"geometries_built", built.geometries_built},
      {"valid_depth_fraction",
       static_cast<double>(valid) / static_cast<double>(frame.depth_m.size())},
      {"lighting",
       {{"to_light", {lighting.to_light_W.x(), lighting.to_light_W.y(), lighting.to_light_W.z()}},
        {"intensity", lighting.intensity},
        {"ambient", lighting.ambient},
        {"tint", {lighting.tint.r, lighting.tint.g, lighting.tint.b}}}},
      {"targets", targets},
      {"timing", timing},
  };
  std::ofstream json_file(out / "timing.json");
  json_file << report.dump(2) << "\n";
  if (!json_file) {
    std::fprintf(stderr, "rfgrasp-sim: %s: cannot write\n", (out / "timing.json").string().c_str());
    return 1;
  }
  std::printf("rendered %s: frame %.1f ms, top-down %.1f ms -> %s\n", scene->name.c_str(),
              timing["frame_ms"].get<double>(), timing["topdown_ms"].get<double>(),
              args.out_dir.c_str());
  return 0;
}

}  // namespace rfgrasp::tools
