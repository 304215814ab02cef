#pragma once
// The newest camera frame as an encoded image, for GET /v1/camera/latest.jpg. The daemon
// implements this (it keeps the last colour frame any capture produced and encodes it); the API
// sees bytes only, so no image library reaches api/.

#include <cstdint>
#include <optional>
#include <string>

namespace rfgrasp::api {

struct EncodedImage {
  std::string bytes;  ///< the encoded file
  std::string content_type = "image/jpeg";
  std::int64_t sequence = 0;  ///< counts frames from 1: a new frame has a greater one
  double stamp_s = 0.0;       ///< the frame's capture time (the camera's clock)
  int width_px = 0;
  int height_px = 0;
};

class CameraImages {
 public:
  virtual ~CameraImages() = default;
  /// The newest frame as JPEG; empty while no capture has produced one.
  virtual std::optional<EncodedImage> latestJpeg() = 0;
};

}  // namespace rfgrasp::api
