#pragma once
// What the wrist camera has seen of the table over a task: a coarse 2.5-D elevation map (as a
// mobile robot keeps of the terrain it drives over) holding each cell's height above the table
// at its latest observation. A frame overwrites the cells it sees, so something taken away is
// gone once the camera looks there again; cells it does not see keep what was seen before. A
// frame that sees a cell lower than before lowers it only where its rays pass through where
// the old top was: a frame whose edge cuts across a wall sees the wall's foot, not its top, and
// that is no evidence that the top is gone.
//
// The engine carries and sets aside what the gripper holds by it: a grasp decision's heightmaps
// show only what the latest few views saw, and a bin or a wall out of those views is still there.
//
// A cell no frame saw is not wholly unknown where rays passed over it to a surface beyond: what
// stands there is lower than they passed (else they would have met it). Each frame's rays bound
// the unseen cells under them that way (free-space carving, in 2.5-D), so a cell in a wall's
// shadow counts as no taller than the ray grazing the wall's top, not as tall as anything seen.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "core/vision/heightmap.hpp"
#include "core/vision/projection.hpp"

namespace rfgrasp::mapping {

class ElevationMemory {
 public:
  /// The grid of `spec` (its fill settings are not used: unseen cells stay unseen).
  /// kInvalidArgument for a bad spec.
  static Expected<ElevationMemory> create(const vision::HeightmapSpec& spec);

  /// A disc of the table: x, y of its centre and its radius.
  struct Disc {
    geometry::Vec3 center_W = geometry::Vec3::Zero();
    double radius_m = 0.0;
  };

  /// Overwrites every cell that a point of `frame` falls into with that frame's highest point
  /// there, except the cells within `hidden` (where what the gripper holds hangs in view: the
  /// frame shows it, not what stands under it) and seen cells it sees lower where its rays do
  /// not pass through the old top (freeAt). A frame that sees none of the grid changes
  /// nothing. Every kRayStride-th pixel's ray also bounds the cells it passes over, up to
  /// kRayStop_m short of its surface. kInvalidArgument for a frame whose buffers do not match
  /// its intrinsics.
  Expected<void> observe(const hw::RgbdFrame& frame, std::optional<Disc> hidden = std::nullopt);

  /// Records that something up to `height_m` tall now stands within `radius_m` of `center_W`
  /// (what the gripper just put down there, before the camera has seen it). Such cells count as
  /// known to along(), at that height, until a frame sees them; they are not seen (maxHeight).
  void markOccupied(const geometry::Vec3& center_W, double radius_m, float height_m);

  struct Area {
    float max_height_m = 0.0f;  ///< over the seen cells; 0 when none was seen
    int cells = 0;              ///< cells of the grid within the area
    int unseen = 0;             ///< of those, never seen
    int marked = 0;             ///< of those, known only by markOccupied's guess
    /// Over the unseen cells: the most that what stands in one may rise above the table, as
    /// the rays passing over it bound it; +inf where a ray never passed over one of them, 0
    /// with none unseen.
    float unseen_bound_m = 0.0f;
  };
  /// The cells whose centres lie within `radius_m` (in x, y) of the segment from `a_W` to
  /// `b_W` (a = b: a disc). Parts of the area off the grid count for nothing.
  [[nodiscard]] Area along(const geometry::Vec3& a_W, const geometry::Vec3& b_W,
                           double radius_m) const;

  /// The highest cell's height above the table that a frame saw (0 when nothing was seen):
  /// marked cells' guesses do not count.
  [[nodiscard]] float maxHeight() const;

  /// Forgets everything seen.
  void clear();

  /// The grid: height_m per cell and `known` kUnseen, kSeen or kMarked.
  [[nodiscard]] const vision::Heightmaps& map() const { return map_; }

  static constexpr std::uint8_t kUnseen = 0;
  static constexpr std::uint8_t kSeen = 1;    ///< height from the latest frame that saw it
  static constexpr std::uint8_t kMarked = 2;  ///< height guessed by markOccupied
  static constexpr int kRayStride = 4;
  static constexpr double kRayStop_m = 0.02;  ///< for depth noise at the surface
  /// A seen cell comes down only where the frame's rays pass at least this far beyond where its
  /// old top was (freeAt); seen lower with no such evidence, it keeps that top.
  static constexpr double kLowerEvidence_m = 0.01;

 private:
  explicit ElevationMemory(const vision::HeightmapSpec& spec);

  void carve(const hw::RgbdFrame& frame);
  // Whether the frame's rays to the cell's centre and near its corners, at `height_m` above
  // the table, all reach kLowerEvidence_m beyond it: nothing stands there that high any more.
  // False where one of those points lies out of the image or its pixel has no depth.
  [[nodiscard]] bool freeAt(const hw::RgbdFrame& frame, int row, int col, float height_m) const;

  vision::HeightmapSpec spec_;
  vision::Heightmaps map_;      // height_m and known only
  std::vector<float> bound_m_;  // per cell: below what the rays passed over it (+inf: none)
};

}  // namespace rfgrasp::mapping
