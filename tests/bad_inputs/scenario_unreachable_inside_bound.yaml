# expect: 3
# message: tool target
# message: out of reach within the joint ranges
# The tool point is 0.92 m from the base: inside the quick bound (1.08 m, the sum of
# the link offsets) but beyond what the arm reaches (about 0.75 m), so only the
# solver can tell.
robot: ../../models/chula2.yaml
collocation: {intervals: 10}
start: {positions: [0, 0, 0, 0, 0]}
goal: {tool_position: [0.0, 0.9, 0.2]}
