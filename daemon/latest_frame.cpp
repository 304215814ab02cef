#include "daemon/latest_frame.hpp"

#include <spdlog/spdlog.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rfgrasp::daemon {

void LatestFrameCamera::setListener(std::function<void(const hw::RgbdFrame&)> listener) {
  std::lock_guard lock(listener_mutex_);
  listener_ = std::move(listener);
}

Expected<hw::RgbdFrame> LatestFrameCamera::capture() {
  auto frame = camera_.capture();
  if (!frame) return frame;
  {
    std::lock_guard lock(listener_mutex_);
    if (listener_) listener_(*frame);
  }
  const int w = frame->intrinsics.width_px;
  const int h = frame->intrinsics.height_px;
  // A frame whose colour does not fill its size (a depth-only driver) is passed on, not kept.
  if (w <= 0 || h <= 0 || frame->rgb.size() != static_cast<std::size_t>(w) * h * 3) return frame;
  std::lock_guard lock(mutex_);
  rgb_.bytes = frame->rgb;
  rgb_.width_px = w;
  rgb_.height_px = h;
  rgb_.stamp_s = frame->stamp_s;
  ++sequence_;
  return frame;
}

std::int64_t LatestFrameCamera::frames() const {
  std::lock_guard lock(mutex_);
  return sequence_;
}

std::optional<api::EncodedImage> LatestFrameCamera::latestJpeg() {
  Rgb rgb;
  std::int64_t sequence = 0;
  {
    std::lock_guard lock(mutex_);
    if (sequence_ == 0) return std::nullopt;
    if (encoded_ && encoded_->sequence == sequence_) return encoded_;
    rgb = rgb_;  // encode outside the lock: the engine's captures never wait on it
    sequence = sequence_;
  }
  const cv::Mat view(rgb.height_px, rgb.width_px, CV_8UC3, rgb.bytes.data());
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> jpeg;
  if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality_})) {
    spdlog::error("camera frame {}: JPEG encoding failed", sequence);
    return std::nullopt;
  }
  api::EncodedImage image;
  image.bytes.assign(jpeg.begin(), jpeg.end());
  image.sequence = sequence;
  image.stamp_s = rgb.stamp_s;
  image.width_px = rgb.width_px;
  image.height_px = rgb.height_px;
  std::lock_guard lock(mutex_);
  // Two requests may encode at once; keep the newer frame's.
  if (!encoded_ || encoded_->sequence < sequence) encoded_ = image;
  return image;
}

}  // namespace rfgrasp::daemon
