# expect: 3
# command: check
# message: the load is too heavy for d3
# message: needs a mean force of 136.4 N on d3
robot: ../../models/chula2.yaml
payload: {mass: 12}
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
