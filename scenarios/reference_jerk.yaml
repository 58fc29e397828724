# The reference problem (scenarios/reference.yaml) under jerk limits: Chula 2 from rest
# at [0, 0, 0, 0, 0] to rest at [1.5, -1.0, -0.15, 1.0, 0.5] in minimum time, with
# |q'''| bounded per joint [rad/s^3, m/s^3 for d3]: the jerk of the collocation's
# acceleration polynomials is a constraint of the one transcription (docs/jerk.md), so
# accelerations and efforts are continuous, and the motion starts and ends at rest with
# zero acceleration. It takes about 8 % longer than the bang-bang reference plan.
name: reference_jerk
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
limits: {jerk: [500, 800, 200, 2000, 2000]}
method: collocation
collocation: {intervals: 50}
output: {rate: 100}
