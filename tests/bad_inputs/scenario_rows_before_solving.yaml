# expect: 2
# message: output.rate: the motion takes at least 500 s at the velocity limits
# message: at 10000 samples per second more than the 2000000 rows written at most
# q1 moves 1.5 rad at 3 rad/s x 0.001: at least 500 s, 5,000,000 rows; no duration is
# given, so only the velocity limits tell before solving.
robot: ../../models/chula2.yaml
limits: {velocity_scale: 0.001}
output: {rate: 10000}
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
