# The simulated RF channel's defaults written out (loading this file changes nothing); copy it
# to make a variant. Units are in the key names.
seed: 1
channels: {first_hz: 902.75e6, spacing_hz: 500e3, count: 50, dwell_s: 0.2}
antenna_dwell_s: 0.025
read_rate_hz: 400
tx_power_dbm: 30
antenna_gain_dbi: 6
antenna_pattern_exponent: 3
front_to_back_db: 15
polarization_loss_db: 3
tag_gain_dbi: 2
tag_null_depth_db: 20
tag_sensitivity_dbm: -18
backscatter_loss_db: 5
reader_sensitivity_dbm: -84
noise_floor_dbm: -95
phase_noise_rad: 0.1
rssi_noise_db: 0.5
antennas:
  - {port: 1, position: [0.15, -0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 0.7}
  - {port: 2, position: [0.15, 0.70, 0.25], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 2.3}
  - {port: 3, position: [1.15, -0.70, 0.25], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 4.1}
  - {port: 4, position: [1.15, 0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 5.6}
reflectors:
  - {name: table, point: [0, 0, 0], normal: [0, 0, 1], bounds_min: [0.25, -0.6, 0.0],
     bounds_max: [1.05, 0.6, 0.0], coefficient: 0.3}
materials:
  cardboard: {attenuation_db: 0.5, excess_path_m: 0.0015}
  cloth: {attenuation_db: 1.0, excess_path_m: 0.0005}
  plastic: {attenuation_db: 0.3, excess_path_m: 0.001}
  metal: {attenuation_db: 40.0, excess_path_m: 0.0}
