#include "sim/render/charuco_print.hpp"

namespace rfgrasp::sim {

namespace {

Pose placed(const Pose& T_W_T, const Vec3& center_T) {
  Pose T_T_P = Pose::Identity();
  T_T_P.translation() = center_T;
  return T_W_T * T_T_P;
}

}  // namespace

Expected<std::vector<RenderPrimitive>> charucoBoardPrimitives(
    const calibration::CharucoBoardSpec& spec, const Pose& T_W_T, std::int32_t first_label) {
  auto inks = calibration::boardInk(spec);
  if (!inks) return std::unexpected(inks.error());

  const double margin_m = 0.5 * spec.square_m;
  std::vector<RenderPrimitive> prims;
  RenderPrimitive plate;
  const Vec3 size_T(spec.squares_x * spec.square_m, spec.squares_y * spec.square_m, 0.0);
  plate.shape =
      Box{Vec3(size_T.x() + 2 * margin_m, size_T.y() + 2 * margin_m, kCharucoPlateThickness_m)};
  plate.T_W_P = placed(T_W_T, Vec3(0.5 * size_T.x(), 0.5 * size_T.y(),
                                   kCharucoPlateGap_m + 0.5 * kCharucoPlateThickness_m));
  plate.color = {0.85, 0.85, 0.85};
  plate.label = first_label;
  prims.push_back(plate);
  for (const calibration::BoardInk& r : *inks) {
    RenderPrimitive ink;
    ink.shape = Box{Vec3(r.x1_m - r.x0_m, r.y1_m - r.y0_m, kCharucoInkThickness_m)};
    ink.T_W_P = placed(T_W_T, Vec3(0.5 * (r.x0_m + r.x1_m), 0.5 * (r.y0_m + r.y1_m),
                                   0.5 * kCharucoInkThickness_m));
    ink.color = {0.03, 0.03, 0.03};
    ink.label = first_label + static_cast<std::int32_t>(prims.size());
    prims.push_back(ink);
  }
  return prims;
}

}  // namespace rfgrasp::sim
