# Sort on an open table: two tagged green blocks of one class and a tagged blue can of another,
# apart from each other, no occluders or covers. The classes come from the GTINs of the tags'
# SGTIN-96 EPCs (company prefix 0614141): item reference 812345 (GTIN 80614141123458) for the
# blocks, 812392 (GTIN 80614141123922) for the can; sort-open-table.catalog.yaml names them.
# Hand-written; see README.md.
name: sort-open-table
description: two green blocks of one class and a blue can of another on an open table
task: sort
targets: [block_a, block_b]
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
objects:
  - name: block_a
    shape: box
    size: [0.05, 0.05, 0.05]
    pose: {xyz: [0.62, 0.1, 0.0251], rpy: [0, 0, 0.2]}
    color: [0.12, 0.62, 0.2]
    mass: 0.06
    tag: {epc: "3034257BF7194E4000000065", offset: [0, 0, 0.025]}
  - name: block_b
    shape: box
    size: [0.05, 0.05, 0.05]
    pose: {xyz: [0.74, -0.08, 0.0251], rpy: [0, 0, -0.4]}
    color: [0.12, 0.62, 0.2]
    mass: 0.06
    tag: {epc: "3034257BF7194E4000000066", offset: [0, 0, 0.025]}
  - name: blue_can
    shape: cylinder
    radius: 0.033
    height: 0.1
    pose: {xyz: [0.84, 0.17, 0.0501]}
    color: [0.12, 0.25, 0.7]
    mass: 0.25
    tag: {epc: "3034257BF7195A0000000067", offset: [0, 0, 0.05]}
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
