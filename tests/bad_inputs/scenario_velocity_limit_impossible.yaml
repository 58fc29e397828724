# expect: 3
# message: the velocity limits are too low for this motion: it takes at least 5e+08 s
# message: joint q1 must move 1.5 rad at a velocity limit of 3e-09 rad/s
# message: more than the 3600 s a plan may last
robot: ../../models/chula2.yaml
limits: {velocity_scale: 1e-9}
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
