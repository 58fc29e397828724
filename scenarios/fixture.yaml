# Chula 2 over a work table: the reference motion, with a fixture (a box) standing where
# the straight-through optimum would sweep the quill and wrist through it. The planner
# lifts the quill and swings around the fixture, keeping 5 mm everywhere.
name: fixture
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
method: collocation
collocation: {scheme: hermite_simpson, intervals: 30}
obstacles:
  - {center: [0.48, 0.25, 0.2], size: [0.12, 0.12, 0.18], rpy: [0, 0, 0.5], name: fixture}
clearance: 0.005
output: {rate: 100}
