# The simplest retrieval: a green tagged block partly under a red block on an open table
# (paper Table I, M = 0), with three more distractors. Hand-written; see README.md.
name: open-block
description: green tagged block partly under a red block, no large occluders
task: retrieve
targets: [target]
# Camera ~0.6 m above the table looking at about (0.65, 0, 0).
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
objects:
  - name: target
    shape: box
    size: [0.05, 0.05, 0.05]
    pose: {xyz: [0.66, 0.0, 0.0251], rpy: [0, 0, 0.2]}
    color: [0.12, 0.62, 0.2]
    mass: 0.06
    tag: {epc: "3034257BF400B7800000002A", offset: [0, 0, 0.025]}
  - name: red_block
    shape: box
    size: [0.08, 0.06, 0.04]
    pose: {xyz: [0.64, 0.015, 0.0712], rpy: [0, 0, -0.3]}
    color: [0.75, 0.12, 0.1]
    mass: 0.08
  - name: blue_can
    shape: cylinder
    radius: 0.033
    height: 0.1
    pose: {xyz: [0.75, -0.1, 0.0501]}
    color: [0.12, 0.25, 0.7]
    mass: 0.25
    tag: {epc: "3034257BF400C3400000002B", offset: [0, 0, 0.05]}
  - name: yellow_ball
    shape: sphere
    radius: 0.035
    pose: {xyz: [0.58, 0.12, 0.0351]}
    color: [0.85, 0.75, 0.1]
    mass: 0.05
  - name: white_box
    shape: box
    size: [0.1, 0.05, 0.06]
    pose: {xyz: [0.8, 0.1, 0.0301], rpy: [0, 0, 0.9]}
    color: [0.85, 0.85, 0.85]
    mass: 0.1
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
