# A 3-joint arm (base yaw, shoulder pitch, slide) with viscous and Coulomb friction on
# every joint, revolute and prismatic: the tests of smooth Coulomb friction plan it.
name: elbow3
joints:
  - name: base
    type: revolute
    dh: {a: 0.0, alpha: pi/2, d: 0.3}
    limits: {position: [-2.5, 2.5], velocity: 2.0, acceleration: 10.0, effort: 30.0}
    link: {mass: 2.0, com: [0, -0.1, 0], inertia: [0.02, 0.02, 0.01, 0, 0, 0]}
    friction: {viscous: 0.1, coulomb: 0.8}
  - name: shoulder
    type: revolute
    dh: {a: 0.35}
    limits: {position: [-2.0, 2.0], velocity: 2.0, acceleration: 10.0, effort: 40.0}
    link: {mass: 1.5, com: [-0.17, 0, 0], inertia: [0.002, 0.02, 0.02, 0, 0, 0]}
    friction: {viscous: 0.1, coulomb: 0.6}
  - name: slide
    type: prismatic
    dh: {alpha: 0}
    limits: {position: [0.0, 0.3], velocity: 0.5, acceleration: 3.0, effort: 80.0}
    link: {mass: 0.8, com: [0, 0, -0.05], inertia: [0.003, 0.003, 0.001, 0, 0, 0]}
    friction: {viscous: 1.0, coulomb: 3.0}
