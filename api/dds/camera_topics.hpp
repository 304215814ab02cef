#pragma once
// The camera as the daemon sees it, with the types and topic layout of ROS 2's realsense2_camera
// node under rfgrasp's namespace (a real cell's camera node keeps its own topics), so that RViz
// or Foxglove show what the engine decided from:
//   rt/rfgrasp/camera/color/image_raw         sensor_msgs/Image (rgb8)
//   rt/rfgrasp/camera/color/camera_info       sensor_msgs/CameraInfo (plumb_bob, no distortion)
//   rt/rfgrasp/camera/aligned_depth_to_color/image_raw  sensor_msgs/Image (32FC1, m, 0 = none)
// all best effort, volatile, keep last 1 (the sensor data QoS of ROS 2: a slow reader drops
// frames, it never holds the writer back). Plain structs here; Fast DDS in camera_topics.cpp.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "api/dds/bus.hpp"
#include "api/dds/messages.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api::dds {

inline constexpr const char* kColorImageTopic = "rt/rfgrasp/camera/color/image_raw";
inline constexpr const char* kColorInfoTopic = "rt/rfgrasp/camera/color/camera_info";
inline constexpr const char* kDepthImageTopic =
    "rt/rfgrasp/camera/aligned_depth_to_color/image_raw";

/// sensor_msgs/msg/Image.
struct ImageMsg {
  RosTime stamp;
  std::string frame_id;
  std::uint32_t height = 0, width = 0;
  std::string encoding;  ///< rgb8 or 32FC1
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;  ///< bytes per row
  std::vector<std::uint8_t> data;
  bool operator==(const ImageMsg&) const = default;
};

/// sensor_msgs/msg/CameraInfo (no binning, full-frame region of interest).
struct CameraInfoMsg {
  RosTime stamp;
  std::string frame_id;
  std::uint32_t height = 0, width = 0;
  std::string distortion_model = "plumb_bob";
  std::vector<double> d;
  std::array<double, 9> k{};
  std::array<double, 9> r{};
  std::array<double, 12> p{};
  bool operator==(const CameraInfoMsg&) const = default;
};

class CameraPublisher {
 public:
  static Expected<std::unique_ptr<CameraPublisher>> create(const BusOptions& options);
  ~CameraPublisher();
  CameraPublisher(const CameraPublisher&) = delete;
  CameraPublisher& operator=(const CameraPublisher&) = delete;
  /// One frame: colour, its camera info and (when not empty) the depth image.
  Expected<void> publish(const ImageMsg& color, const CameraInfoMsg& info, const ImageMsg& depth);
  [[nodiscard]] int matchedReaders(const char* topic) const;

 private:
  class Impl;
  explicit CameraPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct CameraCallbacks {
  std::function<void(const ImageMsg&)> on_color;
  std::function<void(const CameraInfoMsg&)> on_info;
  std::function<void(const ImageMsg&)> on_depth;
};

/// Reads the camera topics (tests, tools); best effort like the writers.
class CameraSubscriber {
 public:
  static Expected<std::unique_ptr<CameraSubscriber>> create(const BusOptions& options,
                                                            CameraCallbacks callbacks);
  ~CameraSubscriber();
  CameraSubscriber(const CameraSubscriber&) = delete;
  CameraSubscriber& operator=(const CameraSubscriber&) = delete;
  [[nodiscard]] int matchedWriters(const char* topic) const;

 private:
  class Impl;
  explicit CameraSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api::dds
