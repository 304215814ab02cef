# All four antennas 16 cm below the robot base (z = -0.16), at the table's corners, boresight at
# the table centre. Every other parameter keeps its default (see sim/rf/channel_config.hpp).
# With the phase centres in one horizontal plane the tag's height is resolved only by the phase
# slope across the 25 MHz band (a few cm): compare with the default layout using
#   rfgrasp-bench rf --channel sim/rf/configs/coplanar_antennas.yaml
antennas:
  - {port: 1, position: [0.15, -0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 0.7}
  - {port: 2, position: [0.15, 0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 2.3}
  - {port: 3, position: [1.15, -0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 4.1}
  - {port: 4, position: [1.15, 0.70, -0.16], aim_at: [0.65, 0.0, 0.05], phase_offset_rad: 5.6}
