# One revolute joint about the vertical axis (gravity exerts no torque on it): the
# single-axis test model of the jerk-limited planners. Its effort limit is far above what
# its limits of velocity and acceleration need (0.1 kg m^2 x 2 rad/s^2 = 0.2 N m).
name: one_joint
gravity: [0.0, 0.0, -9.81]
joints:
  - name: q1
    type: revolute
    dh: {a: 0.3, alpha: 0.0, d: 0.0, theta: 0.0}
    limits: {position: [-3.0, 3.0], velocity: 1.0, acceleration: 2.0, effort: 100.0}
    link: {mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [0.005, 0.005, 0.01, 0.0, 0.0, 0.0]}
