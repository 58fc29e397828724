# Chula 2 with a pillar (a vertical capsule, 3 cm radius) between the start and the
# goal of the reference motion: the straight-through optimum would sweep link 2 and the
# wrist through it, so the arm passes it on one side.
name: pillar
robot: ../../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
method: collocation
collocation: {scheme: hermite_simpson, intervals: 30}
obstacles:
  - {a: [0.5, 0.3, 0.0], b: [0.5, 0.3, 0.7], radius: 0.03, name: pillar}
clearance: 0.005
output: {rate: 100}
