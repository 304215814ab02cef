#pragma once
// Which grasps would lift the container the target lies in. A grasp on the wall of an open box
// that holds the target lifts the target with it, and the engine then carries both away to set
// the box aside: the target leaves the place where it was to be picked. Seen from above, such a
// wall is a raised ring around the target: from the target, one cannot reach the edge of the
// heightmap without climbing to the wall's height, and the wall itself touches both the inside
// and the outside.

#include <cstdint>
#include <vector>

#include "core/vision/heightmap.hpp"

namespace rfgrasp::dqn {

struct ContainerCheckOptions {
  /// The target: cells within this of the seed pixel count as inside, whatever their height.
  double seed_radius_m = 0.01;
  /// What rises this far above the target's top (the seed's cell) can hold it ...
  double surface_tolerance_m = 0.01;
  /// ... and at least this high above the table (the table and flat items hold nothing).
  double min_level_m = 0.04;
  /// Gaps in a ring up to this wide are bridged (depth noise drops cells of a thin wall's top;
  /// no item passes through a gap this narrow either).
  double bridged_gap_m = 0.008;
  /// A grasp whose top is within this of a ring's highest cell grips its rim; lower down it
  /// grips what leans on the wall.
  double rim_band_m = 0.05;
};

/// Clears, in `clear` ([rotations x rows x cols] of `crop`, as clearGrasps returns it), every
/// grasp that grips the rim of a ring around `seed_W` (the target) in `maps` (the heightmaps the
/// crop was cut from, so that a box the crop cuts off is still whole). A ring is a connected
/// region raised above the target's top that touches both the cells reachable from the target
/// and those reachable from the maps' border, where the target's cells do not reach the border;
/// a grasp grips its rim when its 3 x 3 neighbourhood holds ring cells and its top is within
/// rim_band_m of the ring's highest cell. A wall the maps do not show (out of view) opens the
/// ring: the check then keeps the box's grasps (treating unseen cells as walls dropped the rim
/// grasps that uncover targets beside boxes, and lost more than it saved on the training
/// seeds). Returns how many pixels were cleared.
int dropContainerGrasps(const vision::Heightmaps& maps, const vision::Heightmaps& crop,
                        const geometry::Vec3& seed_W, std::vector<std::uint8_t>& clear,
                        const ContainerCheckOptions& options = {});

}  // namespace rfgrasp::dqn
