# The target inside an open cardboard box near the wall closest to the camera, so that the wall
# hides most of it; a metal wall hides a second pile (paper Table I, M = 2, N = 5).
name: in-box
description: target in an open cardboard box, a second pile behind a metal wall
task: retrieve
targets: [target]
initial_q: [3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708]
occluders:
  - name: box_0
    kind: open_box
    pose: {xyz: [0.68, 0.0, 0], rpy: [0, 0, 0]}
    size: [0.3, 0.26, 0.2]
    wall_thickness: 0.006
    material: cardboard
    color: [0.62, 0.47, 0.3]
    mass: 0.4
    fixed: false
  - name: wall_1
    kind: wall
    pose: {xyz: [0.6, 0.36, 0], rpy: [0, 0, 0]}
    size: [0.34, 0.015, 0.24]
    material: metal
    color: [0.6, 0.62, 0.65]
    mass: 2.0
objects:
  - name: target
    shape: cylinder
    radius: 0.025
    height: 0.08
    pose: {xyz: [0.565, -0.02, 0.0461]}
    color: [0.12, 0.62, 0.2]
    mass: 0.1
    tag: {epc: "3034257BF400B7800000002C", offset: [0, 0, 0.04]}
  - name: red_block
    shape: box
    size: [0.06, 0.06, 0.06]
    pose: {xyz: [0.7, 0.06, 0.0361], rpy: [0, 0, 0.4]}
    color: [0.75, 0.12, 0.1]
    mass: 0.1
  - name: blue_ball
    shape: sphere
    radius: 0.03
    pose: {xyz: [0.75, -0.06, 0.0361]}
    color: [0.12, 0.25, 0.7]
    mass: 0.05
  - name: orange_block
    shape: box
    size: [0.05, 0.08, 0.04]
    pose: {xyz: [0.6, 0.44, 0.0201], rpy: [0, 0, 0.2]}
    color: [0.9, 0.45, 0.1]
    mass: 0.07
    tag: {epc: "3034257BF400C3400000002D", offset: [0, 0, 0.02]}
  - name: purple_can
    shape: cylinder
    radius: 0.03
    height: 0.09
    pose: {xyz: [0.68, 0.45, 0.0451]}
    color: [0.5, 0.2, 0.6]
    mass: 0.2
place_bins:
  - name: place_bin
    pose: {xyz: [0.38, -0.44, 0]}
    size: [0.24, 0.3, 0.15]
    material: plastic
    color: [0.25, 0.28, 0.32]
