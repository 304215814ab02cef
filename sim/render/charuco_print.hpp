#pragma once
// A printed ChArUco board as renderer geometry: a white plate with a margin, as a print has,
// and one thin black box per black rectangle of the board (calibration::boardInk), their faces
// on the board's z = 0 plane; for the hand-eye tests and the simulated cell's calibration.

#include <cstdint>
#include <vector>

#include "core/calibration/charuco_board.hpp"
#include "core/common/error.hpp"
#include "sim/render/renderer.hpp"

namespace rfgrasp::sim {

/// The board at T_W_T (its frame: OpenCV's, origin at the squares' top-left corner, z into the
/// board); labels count up from `first_label`.
Expected<std::vector<RenderPrimitive>> charucoBoardPrimitives(
    const calibration::CharucoBoardSpec& spec, const Pose& T_W_T, std::int32_t first_label = 0);

}  // namespace rfgrasp::sim
