"""Scenario files: every key read, every mistake reported with file, line, key and a hint."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from planner.errors import InputError
from planner.io.scenario import load_scenario, with_options
from planner.problem import JointTarget, ToolTarget

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"
GOAL = "[1.5, -1.0, -0.15, 1.0, 0.5]"


def write(tmp_path: Path, body: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(f"robot: {CHULA2}\n" + body, encoding="utf-8")
    return path


BASE = f"start: {{positions: [0, 0, 0, 0, 0]}}\ngoal: {{positions: {GOAL}}}\n"


def test_the_documented_example_with_every_contract_key_validates(tmp_path):
    """The example scenario with every contract key, comments as the format shows them."""
    path = write(tmp_path, """\
objective: minimum_time           # minimum_time | minimum_torque | {time: W1, torque: W2}
duration: 1.5                     # fixed for minimum_torque; optional upper bound otherwise
start: {positions: [0, 0, 0, 0, 0]}            # velocities default to zero (at rest)
goal:  {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
via:   []                         # optional points to pass, each like a goal
limits: {velocity_scale: 1.0, effort_scale: 1.0}   # optional, fractions of the model's limits
method: collocation               # collocation | retime
path: []                          # retime: joint-space waypoints, a list of position lists
collocation: {scheme: hermite_simpson, intervals: 50}   # or trapezoidal
output: {rate: 100}               # samples per second in the exported files
""")
    p = load_scenario(path)
    assert p.objective.kind == "minimum_time" and p.duration == 1.5
    np.testing.assert_array_equal(p.start.positions, np.zeros(5))
    assert p.start.velocities is None
    np.testing.assert_array_equal(p.goal.positions, [1.5, -1.0, -0.15, 1.0, 0.5])
    assert p.via == () and p.path == () and p.method == "collocation"
    assert (p.collocation.scheme, p.collocation.intervals) == ("hermite_simpson", 50)
    assert p.output_rate == 100 and p.name == "s"
    np.testing.assert_array_equal(p.limits.effort, [12.0, 6.0, 40.0, 1.0, 1.0])


def test_yaml_1_2_exponent_is_a_number_and_scales_apply(tmp_path):
    """'1e0' is a string in YAML 1.1 and a number in 1.2; the scales multiply the model's."""
    p = load_scenario(write(tmp_path, BASE + "objective: minimum_torque\nduration: 15e-1\n"
                            "limits: {velocity_scale: 5e-1, acceleration_scale: 0.25, "
                            "effort_scale: 1e0}\n"))
    assert p.duration == 1.5 and p.objective.kind == "minimum_torque"
    np.testing.assert_allclose(p.limits.velocity, 0.5 * np.array([3.0, 4.0, 0.6, 6.0, 6.0]))
    np.testing.assert_allclose(p.limits.acceleration, 0.25 * np.array([25, 40, 8, 80, 80]))
    np.testing.assert_allclose(p.limits.effort, [12.0, 6.0, 40.0, 1.0, 1.0])


def test_targets_via_points_payload_obstacles(tmp_path):
    p = load_scenario(write(tmp_path, """\
name: demo
start: {positions: [0, 0, 0, 0, pi/2], velocities: [0.1, 0, 0, 0, 0]}
via:
  - {tool_position: [0.25, 0.35, 0.12], tool_axis: [0, 0, -2]}
  - {positions: [0.5, 0.5, -0.1, 0, 1.5]}
goal: {tool_position: [0.4, -0.25, 0.12]}
objective: {time: 1, torque: 0.5}
payload: {mass: 0.5, position: [0.03, 0, 0]}
obstacles: [{center: [0.4, 0, 0.05], radius: 0.05}]
"""))
    assert p.name == "demo" and p.objective.kind == "weighted"
    assert p.start.positions[4] == pytest.approx(np.pi / 2)
    np.testing.assert_array_equal(p.start.velocities, [0.1, 0, 0, 0, 0])
    assert isinstance(p.via[0], ToolTarget) and isinstance(p.via[1], JointTarget)
    np.testing.assert_allclose(p.via[0].axis, [0, 0, -1])  # normalised
    assert p.via[1].velocities is None  # free at a via point
    assert isinstance(p.goal, ToolTarget) and p.goal.axis is None
    assert p.robot.model.payload.mass == 0.5
    np.testing.assert_array_equal(p.robot.model.payload.position, [0.03, 0, 0])
    center, radius = p.obstacles[0]
    np.testing.assert_array_equal(center, [0.4, 0, 0.05])
    assert radius == 0.05


def test_payload_changes_the_dynamics(tmp_path):
    """The payload override reaches the robot's rnea: holding still needs more force."""
    bare = load_scenario(write(tmp_path, BASE, "a.yaml"))
    heavy = load_scenario(write(tmp_path, BASE + "payload: {mass: 0.5}\n", "b.yaml"))
    q = np.zeros(5)
    extra = heavy.robot.gravity(q)[2] - bare.robot.gravity(q)[2]
    assert extra == pytest.approx(0.5 * 9.81, rel=1e-9)  # the quill carries 0.5 kg more


def test_robot_path_is_relative_to_the_scenario_file(tmp_path, monkeypatch):
    (tmp_path / "models").mkdir()
    shutil.copy(CHULA2, tmp_path / "models" / "arm.yaml")
    (tmp_path / "scen").mkdir()
    path = tmp_path / "scen" / "x.yaml"
    path.write_text("robot: ../models/arm.yaml\n" + BASE, encoding="utf-8")
    monkeypatch.chdir(ROOT)  # somewhere else
    p = load_scenario(path)
    assert Path(p.robot.model.source).resolve() == (tmp_path / "models" / "arm.yaml").resolve()


def test_retime_scenario(tmp_path):
    p = load_scenario(write(tmp_path, BASE + """\
method: retime
path: [[0.4, -0.6, -0.05, 0.2, 0.3], [1.0, -0.3, -0.12, 0.6, pi/5]]
retime: {gridpoints: 150, end_speed: 0}
"""))
    assert p.method == "retime" and p.retime.gridpoints == 150
    assert len(p.path) == 2 and p.path[1][4] == pytest.approx(np.pi / 5)


def test_with_options_replaces_and_checks(tmp_path):
    p = load_scenario(write(tmp_path, BASE))
    q = with_options(p, intervals=12, scheme="trapezoidal", rate=50)
    assert (q.collocation.intervals, q.collocation.scheme, q.output_rate) == (12, "trapezoidal", 50)
    assert p.collocation.intervals == 50  # the original is unchanged
    with pytest.raises(InputError, match="--intervals"):
        with_options(p, intervals=1)


# (scenario body, regex the message must match, line expected in the message)
BAD = [
    ("objectve: minimum_time\n" + BASE, r"objectve: unknown key; did you mean 'objective'", 2),
    (BASE + "objective: minimum_tme\n", r"did you mean 'minimum_time'", 4),
    (BASE + "duration: 1\nduration: 2\n", r"duplicate key", 5),
    ("start: {positions: [0, 0, 0, 0]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"start\.positions: must have 5 entries", 2),
    ("start: {positions: [0, 3, 0, 0, 0]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"start\.positions: joint q2 = 3 rad is outside its range \[-2\.356, 2\.356\]", 2),
    ("start: {positions: [0, 0, 0.1, 0, 0]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"joint d3 = 0\.1 m is outside its range \[-0\.25, 0\] m", 2),
    ("start: {positions: [0, 0, pi/8, 0, 0]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"entry 2 \(joint d3\) must be a number, got text 'pi/8'", 2),
    ("start: {positions: [0, 0, 0, 0, .nan]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"entry 4 \(joint q5\) must be a finite number", 2),
    (BASE + "objective: minimum_torque\n", r"objective: the objective minimum_torque needs", 4),
    (BASE + "objective: {time: 0, torque: 0}\n", r"at least one of the weights", 4),
    (BASE + "objective: {time: 1, torq: 2}\n", r"did you mean 'torque'", 4),
    (BASE + "limits: {effort_scale: 0}\n", r"limits\.effort_scale: must be greater than zero", 4),
    (BASE + "limits: {velocity_scale: 1.5}\n", r"velocity_scale: must be at most 1", 4),
    (BASE + "collocation: {intervals: 1}\n", r"intervals: must be an integer from 2", 4),
    (BASE + "collocation: {intervals: 20.5}\n", r"intervals: must be an integer", 4),
    (BASE + "collocation: {scheme: simpson}\n", r"scheme: 'simpson' is not one of", 4),
    (BASE + "method: retime\nretime: {gridpoints: }\n",
     r"retime\.gridpoints: must be an integer from 2 to 20000, got nothing", 5),
    (BASE + "output: {rate: 0}\n", r"output\.rate: must be greater than zero", 4),
    (BASE + "output: {rate: 1e9}\n", r"output\.rate: must be at most", 4),
    ("start: {positions: [0, 0, 0, 0, 0]}\ngoal: {tool_position: [0.4, 0, 0.2], "
     "tool_axis: [0, 0, 0]}\n", r"goal\.tool_axis: must be a non-zero direction", 3),
    ("start: {positions: [0, 0, 0, 0, 0]}\ngoal: {tool_position: [0.4, 0, 0.2], "
     "positions: [0, 0, 0, 0, 0]}\n", r"either joint positions .* or a tool target", 3),
    ("start: {tool_position: [0.4, 0, 0.2]}\n" + f"goal: {{positions: {GOAL}}}\n",
     r"start\.tool_position: unknown key", 2),
    ("start: {positions: [0, 0, 0, 0, 0]}\ngoal: {tool_position: [0.4, 0, 0.2]}\n"
     "method: retime\n", r"goal: method retime needs a joint-space goal", 3),
    (BASE + "path: [[0, 0, 0, 0, 0]]\n", r"path: is only used by method retime", 4),
    (BASE + "method: retime\npath: [[0, 0, 0, 0]]\n", r"path\[0\]: must have 5 entries", 5),
    (BASE + "method: retime\npath:\n  - [0, 0, 0, 0, 0]\n  - [0, 0, 0, 9, 0]\n",
     r"path\[1\]: joint q4 = 9 rad is outside its range", 7),
    (BASE + "method: retime\nvia: [{positions: [0, 0, 0, 0, 0]}]\n",
     r"via: is not used by method retime", 5),
    (BASE + "start: {positions: [0, 0, 0, 0, 0], velocities: [9, 0, 0, 0, 0]}\n",
     r"duplicate key", 4),
    ("start: {positions: [0, 0, 0, 0, 0], velocities: [9, 0, 0, 0, 0]}\n"
     f"goal: {{positions: {GOAL}}}\n", r"joint q1 velocity 9 rad/s exceeds its limit 3", 2),
    (BASE + "via: [{positions: [0, 0, 0, 0, 0], tool_axis: [0, 0, 1]}]\n",
     r"via\[0\]\.tool_axis: give either", 4),
    (BASE + "via: [3]\n", r"via\[0\]: must be a mapping", 4),
    (BASE + "name: a/b\n", r"name: must be a non-empty name usable as a folder", 4),
    (BASE + "payload: {mass: -1}\n", r"payload\.mass: must not be negative", 4),
    (BASE + "obstacles: [{center: [0, 0], radius: 0.1}]\n", r"center: must have 3 entries", 4),
    ("goal: {positions: [0, 0, 0, 0, 0]}\n", r"required key 'start' is missing", 1),
]


@pytest.mark.parametrize("body, pattern, line", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_mistakes_are_reported_with_file_line_and_key(tmp_path, body, pattern, line):
    path = write(tmp_path, body)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    message = info.value.message
    assert re.search(pattern, message), message
    assert message.startswith(f"{path}:{line}:") or message.startswith(f"{path}:{line} "), message


def test_missing_robot_file_and_folder_are_named_at_the_robot_key(tmp_path):
    for ref, pattern in (("nothere.yaml", r"model file 'nothere\.yaml' not found"),
                         (".", r"'\.' is a folder, not a model file")):
        path = tmp_path / "s.yaml"
        path.write_text(f"robot: {ref}\n" + BASE, encoding="utf-8")
        with pytest.raises(InputError, match=pattern) as info:
            load_scenario(path)
        assert info.value.key == "robot" and info.value.line == 1


def test_a_model_file_is_not_a_scenario():
    with pytest.raises(InputError, match="is a robot model file, not a scenario"):
        load_scenario(CHULA2)
