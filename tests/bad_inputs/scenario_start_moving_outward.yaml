# expect: 2
# message: start.velocities: joint q1 is at its lower limit -2.618 rad and moves outward at -0.5 rad/s
robot: ../../models/chula2.yaml
start: {positions: [-2.618, 0, 0, 0, 0], velocities: [-0.5, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
