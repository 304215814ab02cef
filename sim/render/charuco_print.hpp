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

// The print: black ink 0.1 mm thick whose face is the board plane (z = 0), and a 3 mm white
// plate 0.15 mm behind it (+z). The gap is below the renderer's 0.2 mm shadow-ray offset, so the
// ink casts no shadow fringe on the plate that would shift the corners.
inline constexpr double kCharucoInkThickness_m = 1e-4;
inline constexpr double kCharucoPlateGap_m = 1.5e-4;
inline constexpr double kCharucoPlateThickness_m = 0.003;
/// How far the board plane stands above what the print lies on.
inline constexpr double kCharucoPrintDepth_m = kCharucoPlateGap_m + kCharucoPlateThickness_m;

/// The board at T_W_T (its frame: OpenCV's, origin at the squares' top-left corner, z into the
/// board); labels count up from `first_label`.
Expected<std::vector<RenderPrimitive>> charucoBoardPrimitives(
    const calibration::CharucoBoardSpec& spec, const Pose& T_W_T, std::int32_t first_label = 0);

}  // namespace rfgrasp::sim
