# The target standing in a low open box, beside its near wall and nearly as tall as it: a grasp
# on that wall holds the box, and the target's tag lies as close to the fingers as a held
# item's would.
name: in-low-box
description: a tall target beside the near wall of a low open box
task: retrieve
targets: [target]
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
occluders:
  - name: box_0
    kind: open_box
    pose: {xyz: [0.68, 0.0, 0], rpy: [0, 0, 0]}
    size: [0.3, 0.26, 0.15]
    wall_thickness: 0.006
    material: cardboard
    color: [0.62, 0.47, 0.3]
    mass: 0.4
    fixed: false
objects:
  - name: target
    shape: cylinder
    radius: 0.025
    height: 0.12
    pose: {xyz: [0.565, -0.02, 0.0661]}
    color: [0.12, 0.62, 0.2]
    mass: 0.1
    tag: {epc: "3034257BF400B7800000002F", offset: [0, 0, 0.05]}
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
