# The target in a pile under a soft paper sheet (paper §VII-B, scenario 1, here with a small
# pile). The sheet's cells are draped over the pile when the file is loaded.
name: under-cover
description: target under a paper sheet laid over a pile of five items
task: retrieve
targets: [target]
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
objects:
  - name: target
    shape: box
    size: [0.05, 0.04, 0.04]
    pose: {xyz: [0.65, 0.0, 0.0201]}
    color: [0.12, 0.62, 0.2]
    mass: 0.05
    tag: {epc: "3034257BF400B7800000002E", offset: [0, 0, 0.02]}
  - name: red_block
    shape: box
    size: [0.06, 0.06, 0.05]
    pose: {xyz: [0.72, 0.05, 0.0251], rpy: [0, 0, 0.5]}
    color: [0.75, 0.12, 0.1]
    mass: 0.1
  - name: blue_can
    shape: cylinder
    radius: 0.03
    height: 0.07
    pose: {xyz: [0.6, 0.08, 0.0351]}
    color: [0.12, 0.25, 0.7]
    mass: 0.15
  - name: yellow_block
    shape: box
    size: [0.07, 0.05, 0.03]
    pose: {xyz: [0.66, -0.08, 0.0151], rpy: [0, 0, -0.4]}
    color: [0.85, 0.75, 0.1]
    mass: 0.05
  - name: black_block
    shape: box
    size: [0.05, 0.05, 0.05]
    pose: {xyz: [0.72, 0.05, 0.0761], rpy: [0, 0, 0.1]}
    color: [0.12, 0.12, 0.12]
    mass: 0.08
covers:
  - name: sheet
    center: [0.66, 0.0]
    yaw: 0
    size: [0.3, 0.3]
    thickness: 0.004
    mass: 0.05
    material: paper
    color: [0.92, 0.91, 0.88]
    cells: [12, 12]
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
