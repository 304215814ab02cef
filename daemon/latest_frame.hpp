#pragma once
// A camera that remembers: wraps the hw::Camera the cell gives the engine, passes every capture
// through unchanged and keeps a copy of the newest colour frame, which GET
// /v1/camera/latest.jpg serves (api::CameraImages). The JPEG is encoded when first asked for
// after a new frame (OpenCV stays inside latest_frame.cpp), so a capture costs one copy of the
// colour bytes and nothing more.
//
// Thread-safe: the engine captures on its thread while the HTTP handlers read.

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "api/camera_image.hpp"
#include "core/hw/interfaces.hpp"

namespace rfgrasp::daemon {

class LatestFrameCamera final : public hw::Camera, public api::CameraImages {
 public:
  /// `camera` is not owned and outlives this; `jpeg_quality` is OpenCV's 0..100.
  explicit LatestFrameCamera(hw::Camera& camera, int jpeg_quality = 85)
      : camera_(camera), jpeg_quality_(jpeg_quality) {}

  [[nodiscard]] hw::CameraIntrinsics intrinsics() const override { return camera_.intrinsics(); }
  /// The wrapped camera's capture; a frame with colour is kept as the newest.
  Expected<hw::RgbdFrame> capture() override;

  std::optional<api::EncodedImage> latestJpeg() override;

  /// Frames kept so far (0: none yet).
  [[nodiscard]] std::int64_t frames() const;

  /// Called with every captured frame on the capturing thread (keep it short: copy and hand
  /// on); empty to stop. The DDS bridge publishes the frames on the camera topics this way.
  void setListener(std::function<void(const hw::RgbdFrame&)> listener);

 private:
  struct Rgb {
    std::vector<std::uint8_t> bytes;  // width*height*3, R G B
    int width_px = 0;
    int height_px = 0;
    double stamp_s = 0.0;
  };
  hw::Camera& camera_;
  int jpeg_quality_;
  mutable std::mutex mutex_;
  std::int64_t sequence_ = 0;  // of the newest frame in rgb_
  Rgb rgb_;
  std::optional<api::EncodedImage> encoded_;  // of some frame, maybe an older one
  std::mutex listener_mutex_;
  std::function<void(const hw::RgbdFrame&)> listener_;
};

}  // namespace rfgrasp::daemon
