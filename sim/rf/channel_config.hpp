#pragma once
// Parameters of the simulated RF channel. Defaults describe an Impinj-class reader with four
// circularly polarised patch antennas around the simulated table (top at z = 0, x in [0.25,
// 1.05] m, y in [-0.6, 0.6] m, arm base at the world origin) and passive dipole tags.
//
// Antenna heights: two antennas sit 16 cm below the robot base level (z = -0.16, as in the
// paper's setup) and two on masts at z = +0.25, on the other diagonal. Four phase centres in
// one horizontal plane cannot resolve height: with one unknown phase per tag, a vertical shift
// of the tag is almost the same as a change of that phase, and the 25 MHz band alone leaves
// several centimetres in z (Cramer-Rao bound ~3.7 cm median on the table vs ~1.3 mm with the
// default layout). A coplanar layout can still be configured.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

// What an occluder is made of (sim::Material, shared with the scene and the physics) decides
// its effect on the RF path.

/// Effect of one crossing of an occluder's surface on the one-way path.
struct MaterialRf {
  double attenuation_db = 0.0;  ///< power loss per crossing, one way
  double excess_path_m = 0.0;   ///< extra electrical length per crossing ((n-1)*thickness)
};

struct SimAntenna {
  int port = 1;                                       ///< 1-based, as readers number them
  geometry::Pose T_W_A = geometry::Pose::Identity();  ///< boresight along +z
  double phase_offset_rad = 0.0;                      ///< cable and port phase (unknown to
                                                      ///< the localizer until calibrated)
};

/// A flat specular reflector (image-source model). A path exists when antenna and tag are on the
/// side the normal points to and the specular point lies inside `bounds_W` (if valid).
struct Reflector {
  std::string name;
  geometry::Vec3 point_W = geometry::Vec3::Zero();
  geometry::Vec3 normal_W = geometry::Vec3::UnitZ();
  geometry::Aabb bounds_W;   ///< where the surface is; an invalid box means unbounded
  double coefficient = 0.3;  ///< field reflection magnitude in [0, 1]; phase flips by pi
};

struct RfChannelConfig {
  std::vector<SimAntenna> antennas;  ///< defaultAntennas() unless configured

  // Channel plan: FCC 902-928 MHz, 50 channels, pseudo-random hopping.
  double first_channel_hz = 902.75e6;
  double channel_spacing_hz = 500e3;
  int channel_count = 50;
  double channel_dwell_s = 0.2;    ///< time on one channel before hopping
  double antenna_dwell_s = 0.025;  ///< time on one antenna before switching to the next

  double read_rate_hz = 400.0;  ///< successful-read opportunities per second, shared by tags

  // Link budget.
  double tx_power_dbm = 30.0;
  double antenna_gain_dbi = 6.0;
  double antenna_pattern_exponent = 3.0;  ///< gain ~ cos^n(off-boresight angle); 75 deg beam
  double front_to_back_db = 15.0;
  double polarization_loss_db = 3.0;      ///< circular antenna to linear tag
  double tag_gain_dbi = 2.0;              ///< dipole, pattern sin^2 about its x axis
  double tag_null_depth_db = 20.0;        ///< depth of the dipole's null along its axis
  double tag_sensitivity_dbm = -18.0;     ///< forward power needed to power the tag
  double backscatter_loss_db = 5.0;       ///< modulation loss of the tag's reply
  double reader_sensitivity_dbm = -84.0;  ///< weaker replies are not decoded
  double noise_floor_dbm = -95.0;         ///< sets phase noise growth at low SNR

  // Measurement noise.
  double phase_noise_rad = 0.1;  ///< standard deviation at high SNR
  double rssi_noise_db = 0.5;

  std::vector<Reflector> reflectors;  ///< defaultReflectors() unless configured

  MaterialRf cardboard{0.5, 0.0015};
  MaterialRf cloth{1.0, 0.0005};
  MaterialRf plastic{0.3, 0.001};
  MaterialRf paper{0.3, 0.0005};
  MaterialRf metal{40.0, 0.0};

  std::uint64_t seed = 1;

  [[nodiscard]] const MaterialRf& material(Material m) const;
  [[nodiscard]] double channelFrequency_hz(int index) const {
    return first_channel_hz + channel_spacing_hz * index;
  }

  /// The defaults above with the default antennas and reflectors filled in.
  static RfChannelConfig defaults();
};

/// Four antennas around the table (see the header comment), boresight at (0.65, 0, 0.05).
std::vector<SimAntenna> defaultAntennas();
/// The table top (z = 0 over the table), coefficient 0.3.
std::vector<Reflector> defaultReflectors();

/// An antenna pose at `position_W` with its boresight (+z) pointing at `target_W`.
geometry::Pose aimAt(const geometry::Vec3& position_W, const geometry::Vec3& target_W);

/// Checks ranges and consistency; the message names the field.
Expected<void> validate(const RfChannelConfig& config);

/// Parses YAML text over the defaults: keys not given keep their default. `source` names the
/// text in errors, which read "<source>: key '<key>': <what is expected>".
Expected<RfChannelConfig> parseRfChannelConfig(std::string_view yaml_text, std::string_view source);

/// Loads a YAML file (see parseRfChannelConfig).
Expected<RfChannelConfig> loadRfChannelConfig(const std::string& path);

}  // namespace rfgrasp::sim
