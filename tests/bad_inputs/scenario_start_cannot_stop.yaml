# expect: 2
# message: start.velocities: joint q1 moves at -2.9 rad/s, 0.118 rad from its lower limit -2.618 rad
# message: at its acceleration limit 25 rad/s^2 it needs 0.1682 rad to stop
# 2.9^2 / (2 * 25) = 0.1682 rad of braking, with 0.118 rad left before the range ends.
robot: ../../models/chula2.yaml
start: {positions: [-2.5, 0, 0, 0, 0], velocities: [-2.9, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
