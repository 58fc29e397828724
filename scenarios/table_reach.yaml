# Chula 2 from its home pose (stretched out along x with the tool pointing down, the tool
# 0.32 m high) to a point 0.12 m high on the table around it, tool pointing down, at
# rest, in minimum time. sweeps/cycle_time_map.yaml plans it for a grid of points.
name: table_reach
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, pi/2]}
goal: {tool_position: [0.35, 0.20, 0.12], tool_axis: [0, 0, -1]}
collocation: {scheme: hermite_simpson, intervals: 30}
output: {rate: 100}
