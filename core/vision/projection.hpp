#pragma once
// Orthographic colour and depth heightmaps from RGB-D frames (paper §V, footnote 4; VPG):
// every valid depth pixel becomes a point p_C = ((u - cx) d / fx, (v - cy) d / fy, d) in the
// optical frame (the renderer's and RealSense's convention: pixel u's centre is at u), is moved
// to the world by the frame's T_W_C, and falls into the heightmap cell below it. A cell keeps
// the highest point's height above the table and that point's colour.
//
// Cells that no point fell into (occlusion shadows, invalid depth) are filled from their nearest
// filled neighbours (the mean of the 8-neighbourhood, ring by ring outwards), so a shadow takes
// the height and colour of what surrounds it; `known` stays 0 there. Cells still unreached after
// `max_fill_passes` rings take height 0 and `fill_rgb` (bare table).

#include <array>
#include <cstdint>
#include <span>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "core/vision/heightmap.hpp"

namespace rfgrasp::vision {

/// Which part of the table plane the heightmap covers.
struct HeightmapSpec {
  geometry::Vec3 origin_W = geometry::Vec3(0.25, -0.6, 0.0);  ///< pixel (0, 0) corner; z = table
  double resolution_m = 0.002;
  int width_px = 400;   ///< along +x (0.8 m at 2 mm: the table's depth)
  int height_px = 600;  ///< along +y (1.2 m: the table's width)
  /// Points higher than this above the table are dropped (what hangs in the view above the
  /// workspace). The top of the cell's workspace: above the tallest occluder a scene may hold
  /// (35 cm), whose walls the grasp clearance check must see. (The gripper's own fingers lie
  /// nearer the camera than its minimum depth.)
  double max_height_m = 0.4;
  int max_fill_passes = 64;
  std::array<std::uint8_t, 3> fill_rgb{128, 128, 128};

  /// The default table workspace: x in [0.25, 1.05], y in [-0.6, 0.6] at 2 mm.
  static HeightmapSpec tableWorkspace(double resolution_m = 0.002);
  /// A square of `size_px` pixels centred (to the nearest pixel corner) at `center_W`.
  static HeightmapSpec square(const geometry::Vec3& center_W, int size_px,
                              double resolution_m = 0.002, double table_z_m = 0.0);
};

/// kInvalidArgument, saying what to fix, for a spec without a positive resolution, with a side
/// outside 1..20000 pixels or a non-finite origin.
Expected<void> checkHeightmapSpec(const HeightmapSpec& spec);

/// kInvalidArgument for a frame (number `index` in the messages) whose intrinsics lack a
/// positive size or focal lengths, or whose buffers do not match them.
Expected<void> checkRgbdFrame(const hw::RgbdFrame& frame, std::size_t index = 0);

/// Projects the frames onto the spec's grid. kInvalidArgument for a bad spec, a frame whose
/// buffers do not match its intrinsics, or frames of which no valid point lands in the grid.
Expected<Heightmaps> buildHeightmaps(std::span<const hw::RgbdFrame> frames,
                                     const HeightmapSpec& spec);

/// Fills the cells with known == 0 in place (see the file comment); returns how many remained
/// unreached and were set to bare table.
int fillMissing(Heightmaps& maps, int max_passes, const std::array<std::uint8_t, 3>& fill_rgb);

/// How far (in x, y) from `p_W` reaches the surface that the highest cell within 1 cm of it
/// belongs to: the cells connected to that cell (8-neighbourhood) that stand at least as high as
/// it less `drop_m`, searched out to `max_radius_m`. What a gripper closing at p_W may lift with
/// it spans about this far (an open box's rim: the whole box; an item on a pile: the item and
/// what is as high next to it). 0 where p_W lies off the map.
double connectedReach(const Heightmaps& maps, const geometry::Vec3& p_W, double drop_m,
                      double max_radius_m);

/// A size_px x size_px window of `maps` centred (to the nearest pixel corner) at center_W.
/// Pixels outside `maps` are bare table: height 0, rgb 0, known 0.
Heightmaps cropHeightmaps(const Heightmaps& maps, const geometry::Vec3& center_W, int size_px);

}  // namespace rfgrasp::vision
