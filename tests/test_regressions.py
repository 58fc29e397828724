"""Regressions as a user meets them: a scenario file through the CLI."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"


def write_scenario(folder: Path, text: str) -> Path:
    path = folder / "scenario.yaml"
    path.write_text(f"robot: {CHULA2}\n" + text, encoding="utf-8")
    return path


def read_positions(csv_path: Path, n: int = 5) -> tuple[list[str], np.ndarray]:
    with open(csv_path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return header, body[:, 1:1 + n]


LOWER = [-2.618, -2.356, -0.25, -3.1416, -2.5]
UPPER = [2.618, 2.356, 0.0, 3.1416, 2.5]


@pytest.mark.parametrize("how", [
    "collocation: {intervals: 30}\n",
    "method: retime\nretime: {gridpoints: 100}\n",
    "method: retime\nretime: {gridpoints: 150}\n",
    "method: retime\nlimits: {jerk: [500, 800, 200, 2000, 2000]}\n",
])
def test_start_and_goal_exactly_at_every_joint_limit(tmp_path, capsys, how):
    """A goal at a limit is legal: the last exported row equals it, exactly, at 30
    intervals too (the polynomial's end overshot q4's limit by an ulp), and for both
    methods (the retiming's grid overshot at 100 and 150 gridpoints)."""
    path = write_scenario(tmp_path, f"objective: minimum_time\n"
                                    f"start: {{positions: {LOWER}}}\n"
                                    f"goal: {{positions: {UPPER}}}\n" + how)
    status = main(["plan", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 0, err
    header, q = read_positions(tmp_path / "out" / "trajectory.csv")
    assert header[1:6] == ["pos_q1", "pos_q2", "pos_d3", "pos_q4", "pos_q5"]
    assert q[-1].tolist() == UPPER  # exactly
    assert q[0].tolist() == LOWER
    assert np.all(q >= np.array(LOWER)) and np.all(q <= np.array(UPPER))  # tolerance 0


def test_an_exported_row_out_of_range_is_named(chula2):
    """When a row does leave a range, the message names the joint, the time and the
    value in full."""
    from planner.result import exported_position_excess
    from planner.trajectory import Trajectory

    over = 3.1416 + 1e-12
    q = np.array([[0, 0, -0.1, 0, 0], [0, 0, -0.1, over, 0]], float)
    traj = Trajectory.from_quintic(chula2, [0.0, 1.0], q, np.zeros((2, 5)), np.zeros((2, 5)))
    text = exported_position_excess(traj, LOWER, UPPER, 100.0)
    value = float(traj.evaluate(1.0).q[0, 3])
    assert value > 3.1416
    assert text == f"q4 = {value!r} at t = 1.0 s, above its upper limit 3.1416"
    inside = Trajectory.from_quintic(chula2, [0.0, 1.0], np.zeros((2, 5)) - [0, 0, 0.1, 0, 0],
                                     np.zeros((2, 5)), np.zeros((2, 5)))
    assert exported_position_excess(inside, LOWER, UPPER, 100.0) == ""


@pytest.mark.parametrize("intervals", [20, 30])
def test_a_tool_target_at_full_reach_plans(chula2, tmp_path, capsys, intervals):
    """[0.63, 0, 0.4] is reached only with the arm stretched out (the elbow straight,
    the quill at its top): the tool rows lose rank there and IPOPT failed to compute a
    step; the plan is retried with the target as its IK joint positions."""
    path = write_scenario(tmp_path, "objective: minimum_time\n"
                                    "start: {positions: [0.5, 0.5, -0.1, 0, 0]}\n"
                                    "goal: {tool_position: [0.63, 0, 0.4]}\n"
                                    f"collocation: {{intervals: {intervals}}}\n")
    status = main(["plan", str(path), "--out", str(tmp_path / "out"), "--no-animation"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "singular configuration" in captured.out
    _, q = read_positions(tmp_path / "out" / "trajectory.csv")
    tool = chula2.fk(q[-1])[:3, 3]
    assert np.linalg.norm(tool - [0.63, 0.0, 0.4]) < 1e-8
    assert np.all(q >= np.array(LOWER)) and np.all(q <= np.array(UPPER))
