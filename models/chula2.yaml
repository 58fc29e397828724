# Chula 2: a 5-joint RRPRR arm (two revolute joints about vertical axes, a vertical
# prismatic quill, a two-axis wrist), after chapter 2 of the arm's thesis.
#
# The DH structure (Table 2.1) is the chapter's. Every number below is an ASSUMED
# NOMINAL VALUE: the chapter gives no link lengths, masses, inertias or limits. Edit them
# to match the real arm.
#
# Standard DH: base_T_i = A_1 ... A_i, A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) for a
# revolute joint, Rz(theta) Tz(d + q) Tx(a) Rx(alpha) for a prismatic one. Centre of mass
# and inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass are given in frame
# i, the frame at the link's distal end. Angles in rad (or written as 'pi/2').
name: chula2
description: >-
  Chula 2 RRPRR arm; DH structure from the thesis chapter, all numbers assumed nominal.
convention: standard_dh
gravity: [0.0, 0.0, -9.81]          # m/s^2, base frame
tool:
  position: [0.0, 0.0, 0.0]         # tool frame = frame 5
  rpy: [0.0, 0.0, 0.0]
  approach_axis: x                  # the x axis of frame 5 points along the last link
payload:
  mass: 0.0                         # kg
  position: [0.0, 0.0, 0.0]         # m, in the tool frame
joints:
  - name: q1
    type: revolute
    dh: {a: 0.30, alpha: 0.0, d: 0.40, theta: 0.0}
    limits: {position: [-2.618, 2.618], velocity: 3.0, acceleration: 25.0, effort: 12.0}
    link: {mass: 3.0, com: [-0.15, 0.0, 0.0], inertia: [0.002, 0.0225, 0.0225, 0.0, 0.0, 0.0]}
  - name: q2
    type: revolute
    dh: {a: 0.25, alpha: 0.0, d: 0.0, theta: 0.0}
    limits: {position: [-2.356, 2.356], velocity: 4.0, acceleration: 40.0, effort: 6.0}
    link: {mass: 2.0, com: [-0.125, 0.0, 0.0], inertia: [0.001, 0.0104, 0.0104, 0.0, 0.0, 0.0]}
  - name: d3
    type: prismatic
    dh: {a: 0.0, alpha: pi, d: 0.0, theta: 0.0}
    limits: {position: [-0.25, 0.0], velocity: 0.6, acceleration: 8.0, effort: 40.0}
    link: {mass: 1.0, com: [0.0, 0.0, -0.10], inertia: [0.0033, 0.0033, 0.0005, 0.0, 0.0, 0.0]}
  - name: q4
    type: revolute
    dh: {a: 0.0, alpha: pi/2, d: 0.0, theta: 0.0}
    limits: {position: [-3.1416, 3.1416], velocity: 6.0, acceleration: 80.0, effort: 1.0}
    link: {mass: 0.5, com: [0.0, 0.0, 0.0], inertia: [0.0005, 0.0005, 0.0005, 0.0, 0.0, 0.0]}
  - name: q5
    type: revolute
    dh: {a: 0.08, alpha: 0.0, d: 0.0, theta: 0.0}
    limits: {position: [-2.5, 2.5], velocity: 6.0, acceleration: 80.0, effort: 1.0}
    link: {mass: 0.4, com: [-0.04, 0.0, 0.0], inertia: [0.0002, 0.0003, 0.0003, 0.0, 0.0, 0.0]}
