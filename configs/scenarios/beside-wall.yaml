# A slim tagged cylinder standing 1 cm from a fixed wall 20 cm tall, with two distractors on the
# open table. Straight down, the gripper's body (9 cm across, 6.5 cm above the fingertips) meets
# the wall at every turn of the wrist: the fingers reach the target only with the gripper
# leaning away from the wall. Hand-written; see README.md.
name: beside-wall
description: slim target 1 cm from a fixed wall 20 cm tall
task: retrieve
targets: [target]
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
occluders:
  - name: wall_0
    kind: wall
    pose: {xyz: [0.56, 0.1385, 0], rpy: [0, 0, 0]}
    size: [0.3, 0.015, 0.2]
    material: metal
    color: [0.6, 0.62, 0.65]
    mass: 2.0
    fixed: true
objects:
  - name: target
    shape: cylinder
    radius: 0.021
    height: 0.088
    pose: {xyz: [0.55, 0.1, 0.0441]}
    color: [0.12, 0.62, 0.2]
    mass: 0.06
    tag: {epc: "3034257BF400B7800000002E", offset: [0, 0, 0.044]}
  - name: red_block
    shape: box
    size: [0.06, 0.05, 0.05]
    pose: {xyz: [0.72, -0.15, 0.0251], rpy: [0, 0, 0.3]}
    color: [0.75, 0.12, 0.1]
    mass: 0.1
  - name: blue_can
    shape: cylinder
    radius: 0.03
    height: 0.09
    pose: {xyz: [0.66, -0.02, 0.0451]}
    color: [0.12, 0.25, 0.7]
    mass: 0.2
    tag: {epc: "3034257BF400C3400000002F", offset: [0, 0, 0.045]}
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
