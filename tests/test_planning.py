"""planner.planning: dispatch, the quick checks before solving, and the baseline."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner import caches
from planner.limits import Limits
from planner.planning import compute_baseline, gravity_hint, plan, reach_failure, reach_radius
from planner.problem import JointTarget, Problem, ToolTarget
from planner.result import PlanResult
from planner.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]


def test_reach_radius_bounds_the_tool_over_random_poses(chula2):
    """The bound is the sum of the links' largest origin offsets: 0.5 + 0.25 + 0.25 +
    0 + 0.08 m for Chula 2, and no pose inside the joint ranges gets farther."""
    problem = Problem(chula2, JointTarget(np.zeros(5)), JointTarget(np.zeros(5)))
    radius = reach_radius(problem)
    assert radius == pytest.approx(np.hypot(0.30, 0.40) + 0.25 + 0.25 + 0.08, rel=1e-12)
    rng = np.random.default_rng(7)
    m = chula2.model
    q = rng.uniform(m.lower(), m.upper(), size=(2000, 5))
    reach = np.linalg.norm(chula2.fk_batch(q)[:, :3, 3], axis=1)
    assert reach.max() <= radius  # a necessary condition only: the true reach is smaller


def test_unreachable_targets_fail_before_solving(chula2):
    far = ToolTarget(np.array([0.0, 1.2, 0.0]))
    problem = Problem(chula2, JointTarget(np.zeros(5)), far)
    result = plan(problem)
    assert not result.success and result.status == "unreachable"
    assert "1.2 m from the base, out of reach" in result.message
    via = Problem(chula2, JointTarget(np.zeros(5)), JointTarget(np.zeros(5)), via=(far,))
    assert reach_failure(via).startswith("via[0]: ")


def test_gravity_hint_names_the_quill(chula2):
    weak = Limits.from_model(chula2.model, effort_scale=0.3)
    problem = Problem(chula2, JointTarget(np.zeros(5)), JointTarget(np.zeros(5)), limits=weak)
    g = 9.81 * (1.0 + 0.5 + 0.4)  # links 3 to 5 hang on the vertical quill
    assert f"needs {g:.4g} N on d3 but its effort limit is 12 N" in gravity_hint(problem)
    assert gravity_hint(Problem(chula2, JointTarget(np.zeros(5)), JointTarget(np.zeros(5)))) == ""


def test_plan_loads_a_scenario_path_and_retimes():
    result = plan(ROOT / "scenarios" / "retime.yaml")
    assert result.success and result.method == "retime" and result.baseline is None
    assert result.trajectory.duration > 0


def test_a_plan_without_its_baseline_is_the_same_plan():
    problem = ROOT / "scenarios" / "reference.yaml"
    caches.clear("collocation.solutions")  # each plan solves from its guess
    bare = plan(problem, baseline=False)
    caches.clear("collocation.solutions")
    full = plan(problem)
    assert bare.success and bare.baseline is None
    assert full.baseline["duration"] > 0  # the default computes it
    assert bare.trajectory.duration == full.trajectory.duration
    assert np.array_equal(bare.trajectory.q_poly.c, full.trajectory.q_poly.c)


def _blend_result(robot, start_velocity=None) -> PlanResult:
    q0, q1, T = np.zeros(5), np.array([1.0, -0.5, -0.1, 0.5, 0.3]), 2.0
    t = np.array([0.0, T])
    traj = Trajectory.from_quintic(robot, t, np.vstack([q0, q1]), np.zeros((2, 5)),
                                   np.zeros((2, 5)))
    problem = Problem(robot, JointTarget(q0, start_velocity), JointTarget(q1))
    return PlanResult(True, "solved", "", problem, "collocation", traj)


def test_baseline_is_slower_than_nothing_and_its_ratio_is_consistent(chula2):
    result = _blend_result(chula2)
    base = compute_baseline(result)
    assert base["method"] == "toppra_straight_line" and "error" not in base
    # the blend is one rest-to-rest motion along the same straight line: TOPPRA is faster
    assert 0 < base["duration"] < result.trajectory.duration
    assert base["ratio"] == pytest.approx(result.trajectory.duration / base["duration"])


def test_baseline_needs_rest_to_rest(chula2):
    base = compute_baseline(_blend_result(chula2, start_velocity=np.full(5, 0.1)))
    assert base["duration"] is None and "not at rest" in base["error"]


def test_goal_on_a_joint_bound_plans_and_has_a_baseline(chula2):
    """The solver ends on the bound to its tolerance; the baseline must not refuse that."""
    from planner.problem import CollocationOptions

    upper = chula2.model.upper()
    goal = np.array([1.0, 0.5, upper[2], 0.0, 0.0])  # the quill fully up
    problem = Problem(chula2, JointTarget(np.array([0.0, 0.0, -0.1, 0.0, 0.0])),
                      JointTarget(goal), collocation=CollocationOptions(intervals=24))
    result = plan(problem)
    assert result.success, result.message
    assert result.baseline["duration"] is not None, result.baseline
    assert result.baseline["ratio"] <= 1.0 + 1e-3


def test_a_round_trip_has_no_straight_line_baseline(chula2):
    from planner.problem import CollocationOptions

    q = np.zeros(5)
    via = JointTarget(np.array([0.5, -0.4, -0.1, 0.3, 0.2]))
    problem = Problem(chula2, JointTarget(q), JointTarget(q), via=(via,),
                      collocation=CollocationOptions(intervals=24))
    result = plan(problem)
    assert result.success, result.message
    assert result.baseline["duration"] is None
    assert "ends where it starts" in result.baseline["error"]


@pytest.mark.parametrize("objective", ["minimum_time", "minimum_torque"])
def test_a_duration_too_short_is_named_as_the_cause(chula2, objective):
    """Both a bound and a fixed duration shorter than the fastest motion fail, and the
    message says which duration is too short and how long the fastest motion takes."""
    from planner.problem import CollocationOptions, Objective

    kind = Objective.minimum_time() if objective == "minimum_time" else \
        Objective.minimum_torque()
    problem = Problem(chula2, JointTarget(np.zeros(5)),
                      JointTarget(np.array([1.5, -1.0, -0.15, 1.0, 0.5])), objective=kind,
                      duration=0.55, collocation=CollocationOptions(intervals=24))
    result = plan(problem)  # (below 0.5 s the velocity limits alone tell, before solving)
    assert not result.success
    assert "the duration 0.55 s is too short" in result.message
    fastest = float(result.message.rsplit("takes ", 1)[1].split(" s")[0])
    assert 0.6 < fastest < 0.65  # the reference optimum is 0.620 s
