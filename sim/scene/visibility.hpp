#pragma once
// A cheap, renderer-free estimate of how much of an object a pinhole camera sees: points
// sampled over the object's surface that face the camera and project into the image count as
// candidates; a candidate is visible when the segment to the camera centre hits nothing else in
// the scene (other objects, occluder and bin walls, draped cover cells). The generator uses it
// to place targets that are partly or fully hidden; tests cross-check it with the renderer.

#include <cstddef>

#include "core/hw/types.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

struct VisibilityEstimate {
  int candidates = 0;  ///< samples that face the camera and lie in its image and range
  int visible = 0;     ///< of those, samples with a clear line of sight
  [[nodiscard]] double fraction() const {
    return candidates == 0 ? 0.0 : static_cast<double>(visible) / candidates;
  }
};

/// Estimate for scene.objects[object_index] seen from T_W_C with intrinsics K.
VisibilityEstimate estimateVisibility(const Scene& scene, std::size_t object_index,
                                      const Pose& T_W_C, const hw::CameraIntrinsics& K);

}  // namespace rfgrasp::sim
