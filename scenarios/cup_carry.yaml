# A careful carry: Chula 2 moves an open cup (the tool pointing down) from its start,
# through a point above the pick, past a person's hand (a ball), to the place point.
# Several limits of a careful motion at once: the cup tilted at most 0.2 rad from
# vertical everywhere, jerk limits for smooth accelerations, and the hand kept 5 mm clear
# by every link. The via point is passed at a free time; the goal is a tool target.
# Planned by the collocation, every constraint checked between points
# (docs/architecture.md). (A tool speed limit, limits.tool_speed, composes the same way;
# minimum-time plans along a speed-limited arc take many more iterations, see
# docs/architecture.md.)
name: cup_carry
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0.6, 0.9, -0.1, 0, pi/2]}
via:
  - {tool_position: [0.3, 0.3, 0.25], tool_axis: [0, 0, -1]}    # lift above the pick
goal: {tool_position: [0.40, -0.25, 0.15], tool_axis: [0, 0, -1]} # place
limits:
  tool_tilt: {axis: [0, 0, -1], angle: 0.2}
  jerk: [500, 800, 200, 2000, 2000]
obstacles:
  - {name: hand, center: [0.45, 0.05, 0.22], radius: 0.05}
collocation: {intervals: 40}
output: {rate: 100}
