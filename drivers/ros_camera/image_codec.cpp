#include "drivers/ros_camera/image_codec.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstring>

namespace rfgrasp::drivers::ros_camera {

namespace {

// Checks the declared shape against the bytes: rows of `step` bytes, each at least
// width * bytes_per_pixel. Limits the size so that a hostile header cannot ask for gigabytes.
Expected<void> checkShape(const ImageView& im, std::size_t bytes_per_pixel) {
  constexpr std::uint32_t kMaxSide = 8192;
  if (im.width == 0 || im.height == 0 || im.width > kMaxSide || im.height > kMaxSide) {
    return fail(ErrorCode::kParse, fmt::format("image of {}x{} pixels: expected 1..{} a side",
                                               im.width, im.height, kMaxSide));
  }
  const std::size_t row = static_cast<std::size_t>(im.width) * bytes_per_pixel;
  if (im.step < row) {
    return fail(ErrorCode::kParse,
                fmt::format("{} image: step {} is shorter than a row of {} pixels ({} bytes)",
                            im.encoding, im.step, im.width, row));
  }
  const std::size_t need = static_cast<std::size_t>(im.step) * im.height;
  if (im.data.size() < need) {
    return fail(ErrorCode::kParse,
                fmt::format("{} image of {}x{}: {} bytes of data, its shape needs {}", im.encoding,
                            im.width, im.height, im.data.size(), need));
  }
  return {};
}

}  // namespace

Expected<std::vector<std::uint8_t>> colorToRgb(const ImageView& im) {
  int channels = 0;
  bool bgr = false;
  if (im.encoding == "rgb8") {
    channels = 3;
  } else if (im.encoding == "bgr8") {
    channels = 3;
    bgr = true;
  } else if (im.encoding == "rgba8") {
    channels = 4;
  } else if (im.encoding == "bgra8") {
    channels = 4;
    bgr = true;
  } else {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("colour image encoding '{}' is not one of rgb8, bgr8, rgba8, bgra8; "
                            "set the camera node's colour format",
                            im.encoding));
  }
  if (auto ok = checkShape(im, static_cast<std::size_t>(channels)); !ok) {
    return std::unexpected(ok.error());
  }
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(im.width) * im.height * 3);
  for (std::uint32_t y = 0; y < im.height; ++y) {
    const std::uint8_t* src = im.data.data() + static_cast<std::size_t>(y) * im.step;
    std::uint8_t* dst = rgb.data() + static_cast<std::size_t>(y) * im.width * 3;
    for (std::uint32_t x = 0; x < im.width; ++x, src += channels, dst += 3) {
      dst[0] = bgr ? src[2] : src[0];
      dst[1] = src[1];
      dst[2] = bgr ? src[0] : src[2];
    }
  }
  return rgb;
}

Expected<std::vector<float>> depthToMeters(const ImageView& im, double depth_unit_m) {
  const bool mm = im.encoding == "16UC1" || im.encoding == "mono16";
  const bool metres = im.encoding == "32FC1";
  if (!mm && !metres) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth image encoding '{}' is not 16UC1 or 32FC1; subscribe to the "
                            "aligned depth topic",
                            im.encoding));
  }
  if (auto ok = checkShape(im, mm ? 2 : 4); !ok) return std::unexpected(ok.error());
  std::vector<float> depth(static_cast<std::size_t>(im.width) * im.height);
  for (std::uint32_t y = 0; y < im.height; ++y) {
    const std::uint8_t* row = im.data.data() + static_cast<std::size_t>(y) * im.step;
    for (std::uint32_t x = 0; x < im.width; ++x) {
      float d = 0.0f;
      if (mm) {
        const std::uint8_t* p = row + 2 * x;
        const std::uint16_t v = im.big_endian ? static_cast<std::uint16_t>(p[0] << 8 | p[1])
                                              : static_cast<std::uint16_t>(p[1] << 8 | p[0]);
        d = static_cast<float>(v * depth_unit_m);
      } else {
        std::uint32_t bits = 0;
        const std::uint8_t* p = row + 4 * x;
        for (int i = 0; i < 4; ++i) {
          bits |= static_cast<std::uint32_t>(p[im.big_endian ? 3 - i : i]) << (8 * i);
        }
        std::memcpy(&d, &bits, sizeof d);
        if (!std::isfinite(d) || d < 0.0f) d = 0.0f;
      }
      depth[static_cast<std::size_t>(y) * im.width + x] = d;
    }
  }
  return depth;
}

Expected<hw::CameraIntrinsics> intrinsicsFromK(std::uint32_t width, std::uint32_t height,
                                               const std::array<double, 9>& k, double depth_min_m,
                                               double depth_max_m) {
  const bool pinhole = k[0] > 0 && k[4] > 0 && k[1] == 0 && k[3] == 0 && k[6] == 0 && k[7] == 0 &&
                       k[8] == 1 && std::isfinite(k[2]) && std::isfinite(k[5]);
  if (!pinhole || width == 0 || height == 0) {
    return fail(ErrorCode::kParse,
                fmt::format("camera info of {}x{} with K [{}]: expected a pinhole matrix (fx 0 "
                            "cx; 0 fy cy; 0 0 1)",
                            width, height, fmt::join(k, ", ")));
  }
  hw::CameraIntrinsics in;
  in.width_px = static_cast<int>(width);
  in.height_px = static_cast<int>(height);
  in.fx_px = k[0];
  in.fy_px = k[4];
  in.cx_px = k[2];
  in.cy_px = k[5];
  in.depth_min_m = depth_min_m;
  in.depth_max_m = depth_max_m;
  return in;
}

}  // namespace rfgrasp::drivers::ros_camera
