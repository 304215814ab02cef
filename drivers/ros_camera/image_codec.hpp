#pragma once
// sensor_msgs/Image and CameraInfo contents to the hardware interface's RGB-D frame: pure
// checks and conversions, no DDS. Every size is checked against the image's declared shape,
// so a malformed message is an error naming what is wrong, never an out-of-bounds read.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::drivers::ros_camera {

/// The fields of a sensor_msgs/Image that matter here, viewing its data.
struct ImageView {
  std::uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  bool big_endian = false;
  std::span<const std::uint8_t> data;
};

/// Colour as R G B bytes, row-major without padding: rgb8, bgr8, rgba8, bgra8.
Expected<std::vector<std::uint8_t>> colorToRgb(const ImageView& image);

/// Depth in metres, 0 where invalid: 16UC1 (the RealSense node's: millimetres, scaled by
/// `depth_unit_m`) or 32FC1 (metres; NaN and infinities invalid).
Expected<std::vector<float>> depthToMeters(const ImageView& image, double depth_unit_m = 0.001);

/// Pinhole intrinsics from a CameraInfo's size and row-major K; the depth range is the
/// camera's (not in CameraInfo). An error for a K that is not a pinhole matrix.
Expected<hw::CameraIntrinsics> intrinsicsFromK(std::uint32_t width, std::uint32_t height,
                                               const std::array<double, 9>& k, double depth_min_m,
                                               double depth_max_m);

}  // namespace rfgrasp::drivers::ros_camera
