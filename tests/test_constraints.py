"""The constraint model's extension point, as ``docs/architecture.md`` shows it: a small
constraint written in a script (a bound on the tool's vertical speed) given to a
problem, planned by the collocation and the retiming, and checked independently
(Pinocchio's forward kinematics of the exported rows at 1 kHz); and what the model
promises of the shipped constraints."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import planner
from planner.constraints import active, constraints
from planner.pinocchio_model import to_pinocchio

ROOT = Path(__file__).resolve().parents[1]


def _example_class():
    """The class of the python block of ``docs/architecture.md``'s "How to add a
    constraint", executed as written (its ``__main__`` part, a plan, is the docs test's)."""
    from docs_blocks import blocks

    page = ROOT / "docs" / "architecture.md"
    code = next(b.code for b in blocks(page) if "class ToolVerticalSpeed" in b.code)
    scope = {"__name__": "architecture_example"}
    exec(compile(code, str(page), "exec"), scope)  # noqa: S102 -- the page's own example
    return scope["ToolVerticalSpeed"]


ToolVerticalSpeed = _example_class()


LIMIT = 0.15  # [m/s]; the reference motion lowers the tool at up to about 0.44 m/s


def vertical_speeds(robot, traj, rate=1000.0) -> np.ndarray:
    """Mean vertical speed of the tool over each 1 ms step, from Pinocchio's forward
    kinematics of the trajectory's rows (a mean never exceeds a bound held throughout)."""
    t = np.arange(0.0, traj.duration, 1.0 / rate)
    q = traj.evaluate(t).q
    pm, frame = to_pinocchio(robot.model)
    data = pm.createData()
    z = []
    for row in q:
        pin.framesForwardKinematics(pm, data, row)
        z.append(data.oMf[frame].translation[2])
    return np.abs(np.diff(z)) * rate


@pytest.mark.parametrize("scenario", ["reference.yaml", "retime.yaml"])
def test_a_constraint_of_a_script_plans_in_both_methods(scenario):
    problem = planner.load_scenario(ROOT / "scenarios" / scenario)
    free = planner.plan(problem)
    assert np.max(vertical_speeds(problem.robot, free.trajectory)) > 2 * LIMIT
    limited = dataclasses.replace(problem, constraints=(ToolVerticalSpeed(LIMIT),))
    result = planner.plan(limited)
    assert result.success, result.message
    speeds = vertical_speeds(problem.robot, result.trajectory)
    assert np.max(speeds) <= LIMIT * 1.001  # the check's tolerance
    assert np.max(speeds) > 0.98 * LIMIT  # it binds
    assert result.verification["worst_usage"]["tool_vertical_speed"] <= 1.001
    assert result.duration > free.duration
    # the stage form solved by FATROP takes the script's constraint as it is
    fatrop = dataclasses.replace(limited, collocation=dataclasses.replace(
        limited.collocation, scheme="trapezoidal", solver="fatrop"))
    if problem.method == "collocation":
        assert planner.methods.refusals(fatrop) == []


def test_the_shipped_constraints_are_registered_and_apply_only_when_set():
    names = list(constraints())
    joints = ["position", "velocity", "acceleration", "effort"]
    assert names[:6] == [*joints, "jerk", "effort_rate"]
    assert {"tool_speed", "tool_tilt"} <= set(names)
    problem = planner.load_scenario(ROOT / "scenarios" / "reference.yaml")
    assert active(problem) == ()  # beyond the joint limits, which every problem has
    assert [c.name for c in active(problem, joints=True)] == joints
    jerk = planner.load_scenario(ROOT / "scenarios" / "pick_and_place_jerk.yaml")
    assert [c.name for c in active(jerk)] == ["jerk", "effort_rate"]
    for c in constraints().values():  # each says where its rows go and what guards them
        assert c.place in ("point", "interval", "state")
        assert c.between in ("bounded", "checked")
        assert c.key.startswith("limits")
    for c in active(problem, joints=True):  # a joint limit bounds one quantity of a point
        assert c.variable in ("q", "qd", "qdd", "tau")
        low, high = c.point_bounds(problem, np.full((3, problem.robot.n), 0.5))
        assert low.shape == high.shape == (3, problem.robot.n) and np.all(low < high)


def test_the_clearance_and_the_tool_targets_are_constraints_that_lay_out_their_own_rows():
    """Not limits (left out of ``active(problem)``), but in the list the methods ask
    (``every=True``), and the NLP's rows in their historical order: the targets', the
    duration sum's, the clearance's, then the limits'."""
    from planner.collocation.nlp import build_nlp, structure_of
    from planner.constraints.clearance import CLEARANCE
    from planner.constraints.targets import TOOL_TARGETS

    problem = planner.load_scenario(ROOT / "scenarios" / "cup_carry.yaml")
    problem = dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, intervals=6))
    assert CLEARANCE not in active(problem) and TOOL_TARGETS not in active(problem)
    assert active(problem, every=True)[-2:] == (TOOL_TARGETS, CLEARANCE)
    assert "clearance" in constraints(every=True) and "clearance" not in constraints()
    s = structure_of(problem)
    assert s.constraints[:2] == (TOOL_TARGETS, CLEARANCE) and len(s.constraints) > 2
    lay = build_nlp(s).layout
    assert lay.constraint_rows["clearance"] is lay.clearance_rows
    targets = np.concatenate(lay.rows_target)
    clear = np.concatenate([r.ravel() for r in lay.clearance_rows.values()])
    limits = np.concatenate([r.ravel() for c in s.constraints[2:]
                             for r in lay.constraint_rows[c.name].values()])
    assert targets.max() < lay.row_duration < clear.min() <= clear.max() < limits.min()
