#pragma once
// The RealSense ROS 2 camera node (realsense2_camera), emulated: a thread captures frames from
// any hw::Camera (the simulated cell's renders them) and publishes them as the node does, on
// its default topics with ROS 2's type names and the sensor-data QoS: colour (rgb8), depth
// aligned to colour (16UC1, millimetres) and the colour camera info, all three with the same
// header stamp. Fast DDS stays inside the .cpp.

#include <functional>
#include <memory>
#include <string>

#include "core/common/error.hpp"
#include "core/hw/interfaces.hpp"

namespace rfgrasp::sim {

struct RosCameraEmulatorOptions {
  int domain_id = 0;
  bool localhost_only = true;  ///< UDP on the loopback, the loopback as discovery peer
  std::string color_topic = "/camera/camera/color/image_raw";
  std::string depth_topic = "/camera/camera/aligned_depth_to_color/image_raw";
  std::string info_topic = "/camera/camera/color/camera_info";
  std::string frame_id = "camera_color_optical_frame";
  double rate_hz = 15.0;  ///< the D415 runs 6..90 fps; rendering costs a core's share
  /// The scene's clock (e.g. the simulated world's time): while it stands still nothing in view
  /// can have moved, and the last render is published again with a new stamp instead of
  /// rendering the same picture. Empty: every frame is rendered.
  std::function<double()> scene_time_s;
};

class RosCameraEmulator {
 public:
  /// Joins the domain, creates the three writers and starts publishing. `camera` must outlive
  /// the emulator.
  static Expected<std::unique_ptr<RosCameraEmulator>> start(hw::Camera& camera,
                                                            const RosCameraEmulatorOptions& o);
  ~RosCameraEmulator();
  RosCameraEmulator(const RosCameraEmulator&) = delete;
  RosCameraEmulator& operator=(const RosCameraEmulator&) = delete;

  // Fault injection.
  /// A camera that stops publishing (a cable pulled, the node crashed) and starts again.
  void setPublishing(bool publishing);
  /// Depth stamps this far from colour ones (frames that no longer pair).
  void setDepthStampOffset(double offset_s);

  /// Frames published (each: colour, depth and info), and of them how many were rendered.
  [[nodiscard]] std::uint64_t published() const;
  [[nodiscard]] std::uint64_t rendered() const;

  struct Impl;

 private:
  explicit RosCameraEmulator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::sim
