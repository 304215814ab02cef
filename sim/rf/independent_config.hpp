#pragma once
// Parameters of the independent RF world (IndependentRfChannel). Every physical constant below
// comes from a published measurement, standard or datasheet (cited next to it) or is marked as a
// modelling assumption; none is taken from the localizer (core/rf), whose model this world is
// meant to test. Geometry conventions follow sim/rf: world frame W, table top at z = 0.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "sim/rf/gen2_inventory.hpp"
#include "sim/rf/propagation.hpp"

namespace rfgrasp::sim {

/// What a reflecting surface is made of. Dielectrics use ITU-R P.2040-1 Table 3.
enum class SurfaceMaterial { kMetal, kConcrete, kWood, kChipboard, kPlasterboard, kGlass };

const char* toString(SurfaceMaterial material);

/// ITU-R P.2040-1 eq. (58)-(59): eps' = a f^b, sigma = c f^d [S/m], f in GHz.
using ItuMaterial = rfprop::Dielectric;

/// A flat rectangular surface: a metal sheet (bin wall, plate) or a dielectric slab (table top)
/// or half-space (floor). The rectangle lies in the x-y plane of T_W_S, centred on its origin,
/// with its reflecting face towards +z; a slab extends `thickness_m` towards -z.
struct RfSurface {
  std::string name;
  geometry::Pose T_W_S = geometry::Pose::Identity();
  double half_x_m = 0.5;
  double half_y_m = 0.5;
  SurfaceMaterial material = SurfaceMaterial::kMetal;
  double thickness_m = 0.0;  ///< dielectric slab thickness; 0 = half-space. Ignored for metal.
  bool two_sided = true;     ///< reflects from both faces; false: only from the +z side
};

/// A metal part of the robot as it is now: an oriented box (half extents in its frame) or a
/// capsule (axis along its frame's z, `half_length_m` either side of the origin, `radius_m`).
/// Boxes reflect off their faces and shadow; capsules only shadow.
struct RfBody {
  enum class Shape { kBox, kCapsule };
  std::string name;
  Shape shape = Shape::kBox;
  geometry::Pose T_W_B = geometry::Pose::Identity();
  geometry::Vec3 half_extents_m = geometry::Vec3::Constant(0.05);
  double radius_m = 0.04;
  double half_length_m = 0.1;
};

/// Five metal sheets (floor and four walls) of an open-top bin whose frame sits at the centre of
/// its floor, z up; `half_x_m`, `half_y_m` the inner half sizes, `height_m` the wall height.
std::vector<RfSurface> metalBin(const std::string& name, const geometry::Pose& T_W_bin,
                                double half_x_m, double half_y_m, double height_m);

/// A wall of an RfOccluder box shell made of a non-metal Material: relative permittivity,
/// loss tangent and wall thickness (one crossing = one slab of this thickness).
struct WallMaterial {
  double eps_r = 2.0;
  double loss_tangent = 0.05;
  double thickness_m = 0.003;
};

/// One antenna of the independent world.
struct IndependentAntenna {
  int port = 1;                                       ///< 1-based, as readers number them
  geometry::Pose T_W_A = geometry::Pose::Identity();  ///< nominal phase centre, boresight +z
  double cable_length_m = 3.0;                        ///< coax between reader port and antenna
  double port_phase_rad = 0.0;                        ///< connectors + reader port, constant
};

/// Effects that make the phase frequency-dependent; the single-path Friis limit switches them off.
struct DispersionOptions {
  bool cable_group_delay = true;   ///< coax electrical length and its mismatch ripple
  bool phase_centre_shift = true;  ///< antenna phase centre behind the face, moving with f
  bool tag_impedance = true;       ///< chip/antenna impedance model (f, power, coupling)
  bool drift = true;               ///< slow random walk of each port's phase
};

struct IndependentRfConfig {
  std::vector<IndependentAntenna> antennas;  ///< independentDefaultAntennas() unless configured
  /// Installation surfaces that are always present (table top, floor); the world adds bins and
  /// walls with setReflectors().
  std::vector<RfSurface> fixed_surfaces;

  // --- Channel plan: FCC Part 15.247, 902-928 MHz, 50 hop channels of 500 kHz, <= 0.4 s dwell.
  double first_channel_hz = 902.75e6;
  double channel_spacing_hz = 500e3;
  int channel_count = 50;
  double channel_dwell_s = 0.2;    ///< Impinj Speedway hop dwell (~200 ms, within FCC 0.4 s)
  double antenna_dwell_s = 0.025;  ///< time on one antenna port before switching (assumption)

  // --- Reader (Impinj Speedway R420 datasheet: 10-32.5 dBm tx, -84 dBm monostatic sensitivity).
  double tx_power_dbm = 30.0;             ///< conducted, at the reader port (before the cable)
  double reader_sensitivity_dbm = -84.0;  ///< 50 % EPC decode point
  /// Effective noise floor of the phase estimate; SNR = P_rx - noise_floor (assumption: 11 dB
  /// SNR at the sensitivity limit, typical for coherent Miller-4 detection).
  double noise_floor_dbm = -95.0;
  /// Phase jitter at high SNR; Tagoram (Yang et al., MobiCom'14) measured ~0.1 rad std.
  double phase_jitter_rad = 0.1;
  double rssi_noise_db = 0.5;  ///< per-read RSSI scatter (assumption, of the order of the step)
  int phase_steps = 4096;      ///< Impinj LLUDS note: 12-bit phase, 0..4095 over 2 pi
  double rssi_step_db = 0.5;   ///< Impinj LLUDS note: peak RSSI in 0.5 dB steps

  // --- Cables (Times Microwave LMR-240 datasheet: velocity 84 %, 7.6 dB/100 ft at 900 MHz).
  double cable_velocity_factor = 0.84;
  double cable_loss_db_per_m = 0.25;
  /// Mismatch between antenna and reader port causes a standing-wave phase ripple along the cable:
  /// CP panel datasheets quote VSWR <= 1.3-1.5:1; 1.3:1 (17.7 dB return loss) assumed, reader
  /// port return loss 15 dB (assumption).
  double antenna_return_loss_db = 17.7;
  double reader_port_return_loss_db = 15.0;

  // --- Reader antennas: circularly polarised square air patch (two-slot cavity model, Balanis,
  // "Antenna Theory", 3rd ed., sec. 14.2) with a finite ground plane.
  double antenna_gain_dbic = 8.0;      ///< boresight gain, 8-9 dBic panels (Laird S9028PCR)
  double patch_eps_r = 1.0;            ///< air dielectric (UHF RFID panels)
  double design_frequency_hz = 915e6;  ///< patch resonant length lambda/(2 sqrt(eps_r)) here
  double axial_ratio_db = 1.0;         ///< at boresight; datasheets quote <= 1-2 dB
  double front_to_back_db = 20.0;      ///< datasheets: F/B 15-25 dB
  double horizon_level_db = -12.0;     ///< ground-plane edge fill at 90 deg (assumption)
  /// Phase centre along boresight relative to the nominal pose (negative = behind) and its
  /// change across the band (assumption of a few mm, typical of measured patch phase centres).
  double phase_centre_m = -0.015;
  double phase_centre_slope_m_per_hz = 0.1e-3 / 1e6;  ///< 0.1 mm per MHz

  // --- Tag: a dipole inlay (Nikitin & Rao, "Theory and measurement of backscattering from RFID
  // tags", IEEE APM 48(6), 2006) with a Monza/UCODE-class chip.
  double tag_gain_dbi = 2.0;            ///< realised dipole-class gain, sin^2 pattern about its x
  double tag_cross_pol_db = -25.0;      ///< T-match loop response: the axial null is 20-30 dB deep
  double chip_sensitivity_dbm = -20.0;  ///< Impinj Monza R6 datasheet read sensitivity
  /// Series R-C chip at the sensitivity level (measured chips: tens of ohms in series with ~1 pF,
  /// Nikitin et al., "Sensitivity and impedance measurements of UHF RFID chips", IEEE T-MTT
  /// 57(5), 2009); the antenna is conjugate-matched to it at the tag's resonance.
  double chip_resistance_ohm = 15.0;
  double chip_capacitance_f = 1.2e-12;
  /// The same paper: chip impedance changes with absorbed power. Change per dB above
  /// sensitivity, saturating `chip_power_span_db` above it (assumption on the magnitudes).
  double chip_resistance_per_db = 0.8;
  double chip_capacitance_per_db = 0.004;  ///< fraction per dB
  double chip_power_span_db = 15.0;
  /// Backscatter (modulating) state: the chip shorts to this resistance and adds capacitance.
  double modulation_resistance_ohm = 2.0;
  double modulation_capacitance_fraction = 0.05;
  /// Tag resonance and its spread across tags (inlay manufacturing and substrate; assumption).
  double tag_resonance_hz = 915e6;
  double tag_resonance_spread_hz = 8e6;
  double chip_capacitance_spread = 0.03;  ///< relative, 1 sigma
  /// Used only when dispersion.tag_impedance is false: |dGamma/2| as a loss (Dobkin, "The RF in
  /// RFID", 2nd ed.: backscatter modulation loss ~5-10 dB).
  double backscatter_loss_db = 6.0;

  // --- Tag-to-tag coupling (coupled-resonator model; Dobkin, "The RF in RFID", on tag proximity,
  // and stacking measurements show read range collapsing below ~1-2 cm spacing).
  double coupling_loop_radius_m = 0.01;  ///< distance where the loops' k = 0.5 (assumption)
  double coupling_range_m = 0.15;        ///< neighbours beyond this are ignored

  // --- Slow drift: random walk of each port's phase (temperature; assumption of a few degrees
  // over ten minutes, as seen on warmed-up Impinj readers).
  double drift_rad_per_sqrt_s = 0.002;

  // --- Propagation.
  int max_bounces = 2;  ///< image sources up to this order (0, 1 or 2)
  /// Scale reflections by the facet's physical-optics Fresnel-zone integral (a 10 cm link face
  /// is far smaller than the ~0.4 m first Fresnel zone at 1 m; Kirchhoff approximation as in
  /// ITU-R P.526 sec. 4); off = pure image sources on the facet.
  bool fresnel_zone_reflection = true;
  /// ITU-R P.2040-1 Table 3.
  ItuMaterial concrete{5.24, 0.0, 0.0462, 0.7822};
  ItuMaterial wood{1.99, 0.0, 0.0047, 1.0718};
  ItuMaterial chipboard{2.58, 0.0, 0.0217, 0.7800};
  ItuMaterial plasterboard{2.73, 0.0, 0.0085, 0.9395};
  ItuMaterial glass{6.31, 0.0, 0.0036, 1.3394};
  /// RfOccluder walls (one crossing = one slab). Corrugated cardboard: ITU-R P.2040 'ceiling
  /// board' (fibre board: eps' 1.48, sigma 0.0011 f^1.075 -> tan d 0.013 at 915 MHz) as a proxy;
  /// paper: cellulose, P.2040 'wood' (eps' 1.99, sigma -> tan d 0.042); cloth: cotton eps' 1.6, tan
  /// d 0.04 (Salvado et al., "Textile materials for the design of wearable antennas: a survey",
  /// Sensors 12, 2012); plastic: polypropylene eps' 2.25, tan d 0.0005 (von Hippel, "Dielectric
  /// Materials and Applications", 1954).
  WallMaterial cardboard{1.48, 0.013, 0.004};  ///< 4 mm corrugated board
  WallMaterial paper{1.99, 0.042, 0.0005};
  WallMaterial cloth{1.6, 0.04, 0.001};
  WallMaterial plastic{2.25, 0.0005, 0.002};

  DispersionOptions dispersion;  ///< all on; the Friis limit turns them off
  Gen2Config gen2;               ///< MAC link parameters (gen2_inventory.hpp)

  std::uint64_t seed = 1;  ///< hop sequence, MAC draws, noise, drift and per-tag circuits

  [[nodiscard]] double channelFrequency_hz(int index) const {
    return first_channel_hz + channel_spacing_hz * index;
  }
  [[nodiscard]] const ItuMaterial& itu(SurfaceMaterial m) const;

  /// The defaults above with the default antennas and fixed surfaces filled in.
  static IndependentRfConfig defaults();
};

/// The four antenna poses of sim/rf's defaultAntennas() with cable lengths 3, 4, 5 and 6 m and
/// arbitrary connector phases.
std::vector<IndependentAntenna> independentDefaultAntennas();
/// The table top (25 mm chipboard, top at z = 0, x in [0.25, 1.05], y in [-0.6, 0.6]) and a
/// concrete floor 0.76 m below it.
std::vector<RfSurface> defaultFixedSurfaces();

/// Checks ranges and consistency; the message names the field.
Expected<void> validate(const IndependentRfConfig& config);

/// Switches off the named effects, to measure what each one costs a localizer (not a world to
/// localize in): multipath (reflections), cable (coax delay and ripple), phase_centre, tag_circuit
/// (chip impedance), drift, coupling (tag to tag), surfaces (the table top and floor: their
/// reflections and transmission), noise (phase jitter, SNR, quantisation). kInvalidArgument
/// names an unknown one.
Expected<void> switchOff(IndependentRfConfig& config, const std::vector<std::string>& effects);

}  // namespace rfgrasp::sim
