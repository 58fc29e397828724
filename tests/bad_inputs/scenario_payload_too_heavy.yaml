# expect: 3
# message: the load is too heavy for d3: moving from rest to rest with a payload of 12 kg
# message: needs a mean force of 136.4 N on d3
# message: but its effort limit is 40 N
# Links 3 to 5 (1.9 kg) and the payload hang on the vertical quill: (1.9 + 12) * 9.81 N.
robot: ../../models/chula2.yaml
payload: {mass: 12}
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
