#pragma once
// What the engine knows, as RViz markers (visualization_msgs/MarkerArray on rt/rfgrasp/markers,
// reliable, transient local, keep last 1: each array is the whole picture and starts with a
// DELETEALL, so a late joiner gets the current one). Plain structs here; Fast DDS in markers.cpp.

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

inline constexpr const char* kMarkersTopic = "rt/rfgrasp/markers";

/// visualization_msgs/msg/Marker, the fields a marker of ours sets (the rest are left empty).
struct MarkerMsg {
  // Marker's constants (visualization_msgs/msg/Marker.msg).
  static constexpr std::int32_t kSphere = 2;
  static constexpr std::int32_t kLineStrip = 4;
  static constexpr std::int32_t kAdd = 0;
  static constexpr std::int32_t kDeleteAll = 3;

  RosTime stamp;
  std::string frame_id = "world";
  std::string ns;
  std::int32_t id = 0;
  std::int32_t type = kSphere;
  std::int32_t action = kAdd;
  std::array<double, 3> position{0.0, 0.0, 0.0};
  std::array<double, 4> orientation_xyzw{0.0, 0.0, 0.0, 1.0};
  std::array<double, 3> scale{1.0, 1.0, 1.0};
  std::array<float, 4> color_rgba{1.0f, 1.0f, 1.0f, 1.0f};
  std::vector<std::array<double, 3>> points;
  std::string text;
  bool operator==(const MarkerMsg&) const = default;
};

class MarkerPublisher {
 public:
  static Expected<std::unique_ptr<MarkerPublisher>> create(const BusOptions& options);
  ~MarkerPublisher();
  MarkerPublisher(const MarkerPublisher&) = delete;
  MarkerPublisher& operator=(const MarkerPublisher&) = delete;
  Expected<void> publish(const std::vector<MarkerMsg>& markers);
  [[nodiscard]] int matchedReaders() const;

 private:
  class Impl;
  explicit MarkerPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class MarkerSubscriber {
 public:
  static Expected<std::unique_ptr<MarkerSubscriber>> create(
      const BusOptions& options, std::function<void(const std::vector<MarkerMsg>&)> on_markers);
  ~MarkerSubscriber();
  MarkerSubscriber(const MarkerSubscriber&) = delete;
  MarkerSubscriber& operator=(const MarkerSubscriber&) = delete;

 private:
  class Impl;
  explicit MarkerSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api::dds
