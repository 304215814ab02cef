#include "sim/rf/independent_config.hpp"

#include <fmt/format.h>

#include <cmath>

#include "sim/rf/channel_config.hpp"

namespace rfgrasp::sim {

using geometry::Vec3;

const char* toString(SurfaceMaterial m) {
  switch (m) {
    case SurfaceMaterial::kMetal:
      return "metal";
    case SurfaceMaterial::kConcrete:
      return "concrete";
    case SurfaceMaterial::kWood:
      return "wood";
    case SurfaceMaterial::kChipboard:
      return "chipboard";
    case SurfaceMaterial::kPlasterboard:
      return "plasterboard";
    case SurfaceMaterial::kGlass:
      return "glass";
  }
  return "metal";
}

const ItuMaterial& IndependentRfConfig::itu(SurfaceMaterial m) const {
  switch (m) {
    case SurfaceMaterial::kConcrete:
      return concrete;
    case SurfaceMaterial::kWood:
      return wood;
    case SurfaceMaterial::kChipboard:
      return chipboard;
    case SurfaceMaterial::kPlasterboard:
      return plasterboard;
    case SurfaceMaterial::kGlass:
      return glass;
    case SurfaceMaterial::kMetal:
      break;
  }
  return concrete;  // not used for metal
}

std::vector<RfSurface> metalBin(const std::string& name, const geometry::Pose& T_W_bin,
                                double half_x_m, double half_y_m, double height_m) {
  auto sheet = [&](const std::string& part, const Vec3& centre, const Vec3& normal,
                   const Vec3& x_axis, double hx, double hy) {
    geometry::Pose T = geometry::Pose::Identity();
    T.linear().col(0) = x_axis;
    T.linear().col(1) = normal.cross(x_axis);
    T.linear().col(2) = normal;
    T.translation() = centre;
    RfSurface s;
    s.name = name + "." + part;
    s.T_W_S = T_W_bin * T;
    s.half_x_m = hx;
    s.half_y_m = hy;
    s.material = SurfaceMaterial::kMetal;
    s.two_sided = true;
    return s;
  };
  const double hz = height_m / 2.0;
  return {sheet("floor", Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), half_x_m, half_y_m),
          sheet("wall+x", {half_x_m, 0.0, hz}, Vec3::UnitX(), Vec3::UnitY(), half_y_m, hz),
          sheet("wall-x", {-half_x_m, 0.0, hz}, -Vec3::UnitX(), Vec3::UnitY(), half_y_m, hz),
          sheet("wall+y", {0.0, half_y_m, hz}, Vec3::UnitY(), Vec3::UnitX(), half_x_m, hz),
          sheet("wall-y", {0.0, -half_y_m, hz}, -Vec3::UnitY(), Vec3::UnitX(), half_x_m, hz)};
}

std::vector<IndependentAntenna> independentDefaultAntennas() {
  const auto poses = defaultAntennas();  // the cell's installation (sim/rf/channel_config)
  const double cable[] = {3.0, 4.0, 5.0, 6.0};
  const double port[] = {0.4, 1.9, 3.3, 5.0};
  std::vector<IndependentAntenna> out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    out.push_back({poses[i].port, poses[i].T_W_A, cable[i % 4], port[i % 4]});
  }
  return out;
}

std::vector<RfSurface> defaultFixedSurfaces() {
  RfSurface table;
  table.name = "table";
  table.T_W_S.translation() = Vec3(0.65, 0.0, 0.0);
  table.half_x_m = 0.40;
  table.half_y_m = 0.60;
  table.material = SurfaceMaterial::kChipboard;
  table.thickness_m = 0.025;
  table.two_sided = true;
  RfSurface floor;
  floor.name = "floor";
  floor.T_W_S.translation() = Vec3(0.65, 0.0, -0.76);
  floor.half_x_m = 2.0;
  floor.half_y_m = 2.0;
  floor.material = SurfaceMaterial::kConcrete;
  floor.thickness_m = 0.0;
  floor.two_sided = false;
  return {table, floor};
}

IndependentRfConfig IndependentRfConfig::defaults() {
  IndependentRfConfig c;
  c.antennas = independentDefaultAntennas();
  c.fixed_surfaces = defaultFixedSurfaces();
  return c;
}

namespace {

Expected<void> bad(std::string_view key, std::string_view what) {
  return fail(ErrorCode::kInvalidArgument, fmt::format("key '{}': {}", key, what));
}

}  // namespace

Expected<void> validate(const IndependentRfConfig& c) {
  if (c.antennas.empty()) return bad("antennas", "at least one antenna is needed");
  for (std::size_t i = 0; i < c.antennas.size(); ++i) {
    const auto& a = c.antennas[i];
    const std::string key = fmt::format("antennas[{}]", i);
    if (a.port < 1) return bad(key + ".port", "ports are 1-based integers");
    for (std::size_t j = 0; j < i; ++j) {
      if (a.port == c.antennas[j].port) {
        return bad(key + ".port", fmt::format("port {} is used twice", a.port));
      }
    }
    if (!a.T_W_A.matrix().allFinite()) return bad(key + ".T_W_A", "must be finite");
    if (!(a.cable_length_m >= 0.0)) return bad(key + ".cable_length_m", "must be >= 0");
    if (!std::isfinite(a.port_phase_rad)) return bad(key + ".port_phase_rad", "must be finite");
  }
  for (std::size_t i = 0; i < c.fixed_surfaces.size(); ++i) {
    const auto& s = c.fixed_surfaces[i];
    const std::string key = fmt::format("fixed_surfaces[{}] ('{}')", i, s.name);
    if (!s.T_W_S.matrix().allFinite()) return bad(key + ".T_W_S", "must be finite");
    if (!(s.half_x_m > 0.0) || !(s.half_y_m > 0.0)) return bad(key + ".half_x_m/half_y_m", "> 0");
    if (!(s.thickness_m >= 0.0)) return bad(key + ".thickness_m", "must be >= 0");
  }
  if (!(c.first_channel_hz > 0.0)) return bad("first_channel_hz", "must be > 0");
  if (!(c.channel_spacing_hz > 0.0)) return bad("channel_spacing_hz", "must be > 0");
  if (c.channel_count < 1) return bad("channel_count", "must be >= 1");
  if (!(c.channel_dwell_s > 0.0)) return bad("channel_dwell_s", "must be > 0");
  if (!(c.antenna_dwell_s > 0.0)) return bad("antenna_dwell_s", "must be > 0");
  const std::pair<const char*, double> finite[] = {
      {"tx_power_dbm", c.tx_power_dbm},
      {"reader_sensitivity_dbm", c.reader_sensitivity_dbm},
      {"noise_floor_dbm", c.noise_floor_dbm},
      {"antenna_gain_dbic", c.antenna_gain_dbic},
      {"phase_centre_m", c.phase_centre_m},
      {"phase_centre_slope_m_per_hz", c.phase_centre_slope_m_per_hz},
      {"tag_gain_dbi", c.tag_gain_dbi},
      {"chip_sensitivity_dbm", c.chip_sensitivity_dbm},
      {"chip_resistance_per_db", c.chip_resistance_per_db},
      {"chip_capacitance_per_db", c.chip_capacitance_per_db},
      {"backscatter_loss_db", c.backscatter_loss_db}};
  for (const auto& [key, v] : finite) {
    if (!std::isfinite(v)) return bad(key, "must be finite");
  }
  const std::pair<const char*, double> non_negative[] = {
      {"phase_jitter_rad", c.phase_jitter_rad},
      {"rssi_noise_db", c.rssi_noise_db},
      {"cable_loss_db_per_m", c.cable_loss_db_per_m},
      {"axial_ratio_db", c.axial_ratio_db},
      {"front_to_back_db", c.front_to_back_db},
      {"chip_power_span_db", c.chip_power_span_db},
      {"modulation_resistance_ohm", c.modulation_resistance_ohm},
      {"modulation_capacitance_fraction", c.modulation_capacitance_fraction},
      {"tag_resonance_spread_hz", c.tag_resonance_spread_hz},
      {"chip_capacitance_spread", c.chip_capacitance_spread},
      {"coupling_range_m", c.coupling_range_m},
      {"drift_rad_per_sqrt_s", c.drift_rad_per_sqrt_s}};
  for (const auto& [key, v] : non_negative) {
    if (!(v >= 0.0) || !std::isfinite(v)) return bad(key, "must be finite and >= 0");
  }
  const std::pair<const char*, double> positive[] = {
      {"rssi_step_db", c.rssi_step_db},
      {"antenna_return_loss_db", c.antenna_return_loss_db},
      {"reader_port_return_loss_db", c.reader_port_return_loss_db},
      {"design_frequency_hz", c.design_frequency_hz},
      {"chip_resistance_ohm", c.chip_resistance_ohm},
      {"chip_capacitance_f", c.chip_capacitance_f},
      {"tag_resonance_hz", c.tag_resonance_hz},
      {"coupling_loop_radius_m", c.coupling_loop_radius_m}};
  for (const auto& [key, v] : positive) {
    if (!(v > 0.0) || !std::isfinite(v)) return bad(key, "must be finite and > 0");
  }
  if (c.phase_steps < 1) return bad("phase_steps", "must be >= 1");
  if (!(c.cable_velocity_factor > 0.0 && c.cable_velocity_factor <= 1.0)) {
    return bad("cable_velocity_factor", "must be in (0, 1]");
  }
  if (!(c.patch_eps_r >= 1.0)) return bad("patch_eps_r", "must be >= 1");
  if (!(c.horizon_level_db <= 0.0)) return bad("horizon_level_db", "must be <= 0 dB");
  if (!(c.tag_cross_pol_db <= 0.0)) return bad("tag_cross_pol_db", "must be <= 0 dB");
  if (c.max_bounces < 0 || c.max_bounces > 2) return bad("max_bounces", "must be 0, 1 or 2");
  for (auto m : {SurfaceMaterial::kConcrete, SurfaceMaterial::kWood, SurfaceMaterial::kChipboard,
                 SurfaceMaterial::kPlasterboard, SurfaceMaterial::kGlass}) {
    const auto& p = c.itu(m);
    if (!(p.a >= 1.0) || !(p.c >= 0.0) || !std::isfinite(p.b) || !std::isfinite(p.d)) {
      return bad(toString(m), "ITU-R P.2040 needs a >= 1, c >= 0 and finite b, d");
    }
  }
  const std::pair<const char*, const WallMaterial*> walls[] = {{"cardboard", &c.cardboard},
                                                               {"paper", &c.paper},
                                                               {"cloth", &c.cloth},
                                                               {"plastic", &c.plastic}};
  for (const auto& [key, w] : walls) {
    if (!(w->eps_r >= 1.0) || !(w->loss_tangent >= 0.0) || !(w->thickness_m >= 0.0)) {
      return bad(key, "needs eps_r >= 1, loss_tangent >= 0 and thickness_m >= 0");
    }
  }
  if (auto ok = validate(c.gen2); !ok) return ok;
  return {};
}

Expected<void> switchOff(IndependentRfConfig& c, const std::vector<std::string>& effects) {
  for (const auto& e : effects) {
    if (e == "multipath") {
      c.max_bounces = 0;
    } else if (e == "cable") {
      c.dispersion.cable_group_delay = false;
    } else if (e == "phase_centre") {
      c.dispersion.phase_centre_shift = false;
    } else if (e == "tag_circuit") {
      c.dispersion.tag_impedance = false;
    } else if (e == "drift") {
      c.dispersion.drift = false;
    } else if (e == "coupling") {
      c.coupling_range_m = 0.0;
    } else if (e == "surfaces") {
      c.fixed_surfaces.clear();
    } else if (e == "noise") {
      c.phase_jitter_rad = 0.0;
      c.noise_floor_dbm = -200.0;
      c.phase_steps = 1 << 24;
    } else {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("unknown effect '{}'; expected multipath, cable, "
                              "phase_centre, tag_circuit, drift, coupling, surfaces or noise",
                              e));
    }
  }
  return {};
}

}  // namespace rfgrasp::sim
