#pragma once
// The simulated cell's scene description: what is on the table at the start of a trial.
//
// Frames and units: world W = the arm's base at the origin, z up; the table top is the plane
// z = 0 and its area (default x in [0.25, 1.05] m, y in [-0.6, 0.6] m) lies in front of the arm.
// Lengths are metres, angles radians, masses kilograms, colours linear RGB in [0, 1].
//
// A Scene is plain data. Loading (scenario_yaml.hpp) and generation (generator.hpp) produce it;
// the physics world and the renderer consume it. Shapes are centred on their own frame, so an
// object's pose T_W_O places the shape's centre (a box's centre, a cylinder's mid-axis point).

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::sim {

using geometry::Pose;
using geometry::Vec3;

/// Linear RGB reflectance (albedo), each channel in [0, 1].
struct Rgb {
  double r = 0.5;
  double g = 0.5;
  double b = 0.5;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// A box with full extents along its local x, y, z axes.
struct Box {
  Vec3 size_m = Vec3::Constant(0.05);
  friend bool operator==(const Box&, const Box&) = default;
};
/// A solid cylinder whose axis is its local z; centred halfway along the axis.
struct Cylinder {
  double radius_m = 0.025;
  double height_m = 0.05;
  friend bool operator==(const Cylinder&, const Cylinder&) = default;
};
struct Sphere {
  double radius_m = 0.025;
  friend bool operator==(const Sphere&, const Sphere&) = default;
};
/// A capsule: the segment from z = -length/2 to z = +length/2 swept by a sphere of radius_m.
/// Scenario objects are boxes, cylinders and spheres; capsules serve the arm's bodies.
struct Capsule {
  double radius_m = 0.03;
  double length_m = 0.1;
  friend bool operator==(const Capsule&, const Capsule&) = default;
};

using Shape = std::variant<Box, Cylinder, Sphere, Capsule>;

/// Half extents of the shape's bounding box in its own frame.
Vec3 localHalfExtents(const Shape& shape);
/// Volume in m^3.
double shapeVolume(const Shape& shape);
/// Axis-aligned bounds in W of a shape placed at T_W_S.
geometry::Aabb worldBounds(const Shape& shape, const Pose& T_W_S);
/// The lower-case name used in scenario files: "box", "cylinder", "sphere", "capsule".
const char* shapeName(const Shape& shape);

/// A ray's hit on a shape, in the shape's own frame.
struct LocalHit {
  double t = 0.0;
  Vec3 n_S = Vec3::UnitZ();  ///< outward unit normal at the hit, shape frame
};

/// First intersection with t in (t_min, t_max) of the ray o_S + t d_S, both given in the
/// shape's frame, with the shape's surface; empty when there is none. `d_S` need not be unit
/// length: t is in units of |d_S|, so a ray with d_C.z = 1 yields z-depth directly.
std::optional<LocalHit> intersectLocal(const Shape& shape, const Vec3& o_S, const Vec3& d_S,
                                       double t_min, double t_max);

/// Same for a shape placed at T_W_S and a ray given in W; returns t.
std::optional<double> intersectRay(const Shape& shape, const Pose& T_W_S, const Vec3& o_W,
                                   const Vec3& d_W, double t_max);

/// Materials matter to the RF channel (metal blocks, cardboard and paper barely attenuate) and
/// to the physics (friction).
enum class Material { kCardboard, kMetal, kPlastic, kPaper, kCloth };
const char* toString(Material material);
std::optional<Material> materialFromString(const std::string& name);

/// A passive UHF RFID tag fixed to an object.
struct RfidTag {
  /// The 96-bit EPC as 24 hexadecimal digits, most significant first (decoded by core/rf).
  std::string epc_hex;
  Vec3 p_O = Vec3::Zero();  ///< tag position in the object's frame
};

/// True when `epc_hex` is exactly 24 hexadecimal digits (either case).
bool isValidEpcHex(const std::string& epc_hex);

/// A graspable item: one rigid primitive.
struct Object {
  std::string name;  ///< unique within the scene
  Shape shape = Box{};
  Pose T_W_O = Pose::Identity();
  Rgb color;
  double mass_kg = 0.1;
  std::optional<RfidTag> tag;
};

/// Large occluders. An open box and a bin are five thin walls (a floor and four sides, no lid);
/// a wall is one upright panel.
enum class OccluderKind { kOpenBox, kWall, kBin };
const char* toString(OccluderKind kind);
std::optional<OccluderKind> occluderKindFromString(const std::string& name);

struct Occluder {
  std::string name;
  OccluderKind kind = OccluderKind::kOpenBox;
  /// Frame at the centre of the footprint on the underside, z up (so z = 0 rests on the table).
  Pose T_W_O = Pose::Identity();
  /// Outer extents along x, y, z. A wall's panel spans x (length) and z (height); y is its
  /// thickness and wall_thickness_m is ignored.
  Vec3 size_m = Vec3(0.3, 0.3, 0.2);
  double wall_thickness_m = 0.006;
  Material material = Material::kCardboard;
  Rgb color{0.6, 0.45, 0.3};
  double mass_kg = 0.5;
  /// Fixed occluders do not move in the physics world (walls, heavy bins); others can be pushed.
  bool fixed = true;
};

/// One box of a composite body, placed in the body's frame.
struct BoxPart {
  Pose T_O_P = Pose::Identity();
  Vec3 size_m = Vec3::Zero();
};

/// The thin boxes that make up an occluder or bin, in its frame O: for an open box or bin the
/// floor first, then the walls at -x, +x, -y, +y; for a wall, the one panel.
std::vector<BoxPart> occluderParts(const Occluder& occluder);

/// The interior of an open box or bin as an axis-aligned box in its frame O (floor top to rim).
geometry::Aabb occluderInterior(const Occluder& occluder);

/// A soft, light sheet laid over a pile, modelled as a cells_x * cells_y grid of thin square-ish
/// boxes that each rest on whatever is beneath them (so the sheet drapes over the pile).
struct Cover {
  std::string name;
  double center_x_m = 0.65;
  double center_y_m = 0.0;
  double yaw_rad = 0.0;
  double size_x_m = 0.3;  ///< along the cover's own x (after yaw)
  double size_y_m = 0.3;
  double thickness_m = 0.004;
  double mass_kg = 0.05;  ///< of the whole sheet
  Material material = Material::kPaper;
  Rgb color{0.9, 0.9, 0.85};
  int cells_x = 8;
  int cells_y = 8;
  /// Height of each cell's underside, row-major (index = iy * cells_x + ix). Empty until
  /// drapeCovers() computes it from what lies beneath.
  std::vector<double> cell_bottom_z_m;
};

/// One cell of a cover, placed in the world.
struct CoverCell {
  Pose T_W_P = Pose::Identity();
  Vec3 size_m = Vec3::Zero();
};

/// The cells of a draped cover (cell_bottom_z_m must hold cells_x * cells_y heights).
std::vector<CoverCell> coverCells(const Cover& cover);

/// The table top (its upper surface is z = 0) and the floor below it.
struct Table {
  double x_min_m = 0.25;
  double x_max_m = 1.05;
  double y_min_m = -0.6;
  double y_max_m = 0.6;
  double thickness_m = 0.03;
  double floor_z_m = -0.74;
  Rgb color{0.78, 0.76, 0.72};
  Rgb floor_color{0.35, 0.35, 0.38};
  [[nodiscard]] double centerX() const { return 0.5 * (x_min_m + x_max_m); }
  [[nodiscard]] double centerY() const { return 0.5 * (y_min_m + y_max_m); }
};

/// What the trial asks for. retrieve: grasp the (single) target; sort: move every target into
/// a place bin.
enum class TaskKind { kRetrieve, kSort };
const char* toString(TaskKind kind);
std::optional<TaskKind> taskKindFromString(const std::string& name);

struct Scene {
  std::string name;
  std::string description;
  std::uint64_t seed = 0;  ///< generator seed; 0 for hand-written scenarios
  Table table;
  std::vector<Object> objects;
  std::vector<Occluder> occluders;
  std::vector<Cover> covers;
  std::vector<Occluder> place_bins;             ///< where sorted items go (kind kBin)
  JointVector initial_q = JointVector::Zero();  ///< the arm's joint state at the start, rad
  TaskKind task = TaskKind::kRetrieve;
  std::vector<std::string> targets;  ///< names of tagged objects the task is about

  [[nodiscard]] const Object* findObject(const std::string& object_name) const;
};

/// Limits a valid scene keeps (the paper's items are 3-12 cm; occluders 15-35 cm tall).
struct SceneLimits {
  static constexpr double kObjectMinSize_m = 0.03;
  static constexpr double kObjectMaxSize_m = 0.12;
  static constexpr double kOccluderMinHeight_m = 0.15;
  static constexpr double kOccluderMaxHeight_m = 0.35;
  static constexpr double kOccluderMaxFootprint_m = 0.7;
  static constexpr double kWallMinThickness_m = 0.002;
  static constexpr double kWallMaxThickness_m = 0.05;
};

/// Checks every entry; the error names the entry (e.g. "objects[3].size") and what is wrong.
Expected<void> validateScene(const Scene& scene);

/// How steeply a draped cover falls off the edge of what it lies on (height per horizontal
/// distance); cloth and paper sheets over a pile sag at roughly this slope.
inline constexpr double kCoverDrapeSlope = 0.8;

/// Fills every cover's cell heights. Each cell rests on the highest top (world bounds) of the
/// objects, occluders and bins under its footprint, or hangs from a nearby one at
/// kCoverDrapeSlope, or lies on the table; so cells never enter what lies beneath them and
/// neighbouring cells differ by at most about kCoverDrapeSlope times the cell size.
void drapeCovers(Scene& scene);

}  // namespace rfgrasp::sim
