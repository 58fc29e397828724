"""Tool targets on arms with fewer joints than the target constrains are refused when the
scenario is read, with the part to drop; CasADi's own warnings go to the solver's log."""

from __future__ import annotations

import numpy as np
import pytest

from planner import load_robot
from planner.cli import main
from planner.planning import plan
from planner.problem import CollocationOptions, JointTarget, Problem, ToolTarget

LINK = "link: {mass: 1.0, com: [-0.1, 0, 0], inertia: [0.001, 0.01, 0.01, 0, 0, 0]}"
JOINTS = [
    ("j1", "{a: 0.0, alpha: pi/2, d: 0.3, theta: 0}"),
    ("j2", "{a: 0.3, alpha: 0, d: 0, theta: 0}"),
    ("j3", "{a: 0.25, alpha: 0, d: 0, theta: 0}"),
]


def arm(tmp_path, n: int):
    """An n-joint revolute arm (base yaw, then pitch joints) as a model file."""
    lines = [f"name: arm{n}", "joints:"]
    for name, dh in JOINTS[:n]:
        lines += [f"  - name: {name}", "    type: revolute", f"    dh: {dh}",
                  "    limits: {position: [-3, 3], velocity: 3, acceleration: 20, effort: 40}",
                  f"    {LINK}"]
    path = tmp_path / f"arm{n}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def scenario(tmp_path, model, goal: str):
    n = load_robot(model).n
    path = tmp_path / "s.yaml"
    path.write_text(f"robot: {model.name}\nstart: {{positions: {[0] * n}}}\ngoal: {goal}\n"
                    "collocation: {intervals: 10}\n")
    return path


@pytest.mark.parametrize(("n", "goal", "message"), [
    (3, "{tool_position: [0.4, 0.1, 0.4], tool_axis: [0, 0, 1]}",
     "goal.tool_axis: a tool position and axis constrain 5 coordinates, but arm3 has 3 "
     "joints: drop tool_axis"),
    (2, "{tool_position: [0.2, 0.0, 0.5]}",
     "goal.tool_position: a tool position constrains 3 coordinates, but arm2 has 2 joints"),
])
def test_check_refuses_a_target_the_joints_cannot_meet(tmp_path, capsys, n, goal, message):
    path = scenario(tmp_path, arm(tmp_path, n), goal)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_a_position_alone_fits_three_joints(tmp_path, capsys):
    model = arm(tmp_path, 3)
    q = np.array([0.3, 0.4, -0.6])
    p = load_robot(model).fk(q)[:3, 3]
    path = scenario(tmp_path, model, f"{{tool_position: {np.round(p, 6).tolist()}}}")
    assert main(["check", str(path)]) == 0


def test_casadi_warnings_go_to_the_log(tmp_path, capfd):
    """Given through the API (no scenario check), an overconstrained target reaches the
    inverse kinematics, whose CasADi warning lands in the log, not on the terminal."""
    robot = load_robot(arm(tmp_path, 3))
    q = np.array([0.3, 0.4, -0.6])
    T = robot.fk(q)
    target = ToolTarget(T[:3, 3], T[:3, :3] @ robot.model.tool_axis_vector)
    problem = Problem(robot, JointTarget(np.zeros(3)), target,
                      collocation=CollocationOptions(intervals=6))
    result = plan(problem)
    captured = capfd.readouterr()
    assert "CasADi" not in captured.err + captured.out
    assert "NLP is overconstrained" in result.log
