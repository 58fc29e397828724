"""planner.export.baseline: the baseline computed in a forked child while the plan solves
is the one the plan computes itself, and the child never outlives the command."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest

from planner import caches
from planner.export import background
from planner.export import baseline as early_baseline
from planner.io.scenario import load_scenario
from planner.planning import compute_baseline, plan
from planner.problem import JointTarget, Objective, ToolTarget

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "scenarios" / "reference.yaml"

needs_fork = pytest.mark.skipif(not background.can_fork(),
                                reason="this process cannot fork (threads running)")


@pytest.fixture()
def reference():
    return load_scenario(REFERENCE)


def _gone(pid: int) -> bool:
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


@needs_fork
def test_the_childs_baseline_is_the_one_computed_after_the_plan(reference):
    early = early_baseline.start_baseline(reference)
    assert early is not None
    pid = early._pid
    result = plan(reference, baseline=False)
    assert result.success
    got = early.finish(result)
    want = compute_baseline(result)
    assert got["background_time"] > 0  # the child's was used
    for key in ("method", "duration", "ratio"):
        assert got[key] == want[key], key
    assert "error" not in got and got["time"] >= 0
    assert _gone(pid)


@needs_fork
def test_a_plan_ending_elsewhere_gets_its_own_baseline(reference):
    early = early_baseline.start_baseline(reference)
    moved = np.array(reference.goal.positions, float) + np.array([0.05, 0, 0, 0, 0])
    other = dataclasses.replace(reference, goal=JointTarget(moved))
    result = plan(other, baseline=False)
    got = early.finish(result)
    assert "background_time" not in got
    assert got["duration"] == compute_baseline(result)["duration"]


@needs_fork
def test_a_failed_child_leaves_the_baseline_to_the_caller(reference, monkeypatch):
    def broken(problem, q_final):
        raise RuntimeError("no baseline here")

    monkeypatch.setattr(early_baseline, "straight_line_baseline", broken)
    early = early_baseline.start_baseline(reference)  # the child inherits the patch
    result = plan(reference, baseline=False)
    got = early.finish(result)
    assert "background_time" not in got and got["duration"] > 0


@needs_fork
def test_close_stops_and_reaps_a_child_that_was_not_asked(reference):
    early = early_baseline.start_baseline(reference)
    pid = early._pid
    early.close()
    assert _gone(pid)
    early.close()  # twice is harmless


def test_no_child_without_a_joint_goal_or_a_fork(reference, monkeypatch):
    tool = dataclasses.replace(reference, goal=ToolTarget(np.array([0.3, 0.3, 0.2])))
    assert early_baseline.start_baseline(tool) is None
    torque = dataclasses.replace(reference, objective=Objective.minimum_torque())
    assert early_baseline.start_baseline(torque) is None
    monkeypatch.setenv("PLANNER_NO_FORK", "1")
    assert early_baseline.start_baseline(reference) is None


def test_the_commands_baseline_is_the_plans(tmp_path):
    """``planner plan`` (the child's baseline where it can fork) writes the baseline of
    ``planner.plan`` in-process."""
    from planner.cli import main

    assert main(["plan", str(REFERENCE), "--out", str(tmp_path), "-q", "--no-report",
                 "--no-animation"]) == 0
    written = json.loads((tmp_path / "trajectory.json").read_text())["meta"]["baseline"]
    caches.clear("collocation.solutions")
    result = plan(REFERENCE)
    for key in ("method", "duration", "ratio"):
        assert written[key] == result.baseline[key], key
