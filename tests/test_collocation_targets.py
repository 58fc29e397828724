"""Direct collocation: via points, task-space targets, limits between points, failures and
user mistakes, fixed-duration minimum torque, and the compiled kernels."""

from __future__ import annotations

import dataclasses
import os
import shutil

import numpy as np
import pytest
from collocation_cases import (
    Q_GOAL,
    Q_START,
    SCHEMES,
    PinocchioOracle,
    dense_usage,
    reference_problem,
)

from planner.collocation import solve
from planner.collocation.nlp.blocks import local_derivatives
from planner.collocation.nlp.compiled import compiled_kernel, library
from planner.collocation.nlp.kernels import NAMES, build_kernels
from planner.errors import InputError
from planner.limits import Limits
from planner.model import Payload
from planner.problem import CollocationOptions, JointTarget, Objective, Problem, ToolTarget
from planner.robot import Robot

VIA = np.array([0.5, 0.3, -0.1, 0.0, 0.0])


@pytest.fixture(scope="module")
def oracle(chula2):
    return PinocchioOracle(chula2)


@pytest.fixture(scope="module")
def targets(chula2, oracle):
    """The tool pose at Q_GOAL (by Pinocchio) and plans that reach it in task space,
    with and without the approach axis, and through a joint via point, per scheme."""
    position, rotation = oracle.tool_pose(Q_GOAL)
    axis = rotation @ chula2.model.tool_axis_vector
    out = {"position": position, "axis": axis}
    for scheme in SCHEMES:
        co = CollocationOptions(scheme=scheme, intervals=40, accuracy=1.0)  # the mesh as given
        out["tool", scheme] = solve(Problem(chula2, JointTarget(Q_START),
                                            ToolTarget(position), collocation=co))
        out["tool_axis", scheme] = solve(Problem(chula2, JointTarget(Q_START),
                                                 ToolTarget(position, axis), collocation=co))
        out["via", scheme] = solve(Problem(chula2, JointTarget(Q_START), JointTarget(Q_GOAL),
                                           via=(JointTarget(VIA),), collocation=co))
    return out


@pytest.mark.parametrize("scheme", SCHEMES)
def test_tool_goal_is_reached_by_the_reference_kinematics(targets, oracle, scheme):
    for kind in ("tool", "tool_axis"):
        r = targets[kind, scheme]
        assert r.success, r.message
        end = r.trajectory.evaluate([r.duration])
        p, R = oracle.tool_pose(end.q[0])
        assert np.linalg.norm(p - targets["position"]) < 1e-6
        assert np.allclose(end.qd[0], 0.0, atol=1e-7)
    r = targets["tool_axis", scheme]
    _, R = oracle.tool_pose(r.trajectory.evaluate([r.duration]).q[0])
    axis = R @ r.problem.robot.model.tool_axis_vector
    assert np.degrees(np.arccos(np.clip(axis @ targets["axis"], -1, 1))) < 1e-4


@pytest.mark.parametrize("scheme", SCHEMES)
def test_a_free_tool_orientation_is_not_slower(targets, scheme):
    """Dropping the axis (and the joint goal) can only shorten the minimum time."""
    free = targets["tool", scheme].duration
    with_axis = targets["tool_axis", scheme].duration
    assert free <= with_axis * (1 + 1e-6)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_joint_via_point_is_passed_at_a_free_time(targets, oracle, scheme):
    r = targets["via", scheme]
    assert r.success, r.message
    traj = r.trajectory
    junction = traj.node_times[20]  # 40 intervals, two phases of 20
    assert r.target_times == pytest.approx((junction, traj.duration), abs=0)
    assert np.allclose(traj.evaluate([junction]).q[0], VIA, atol=1e-8)
    assert np.allclose(traj.evaluate([traj.duration]).q[0], Q_GOAL, atol=1e-8)
    assert 0 < junction < traj.duration
    # the phases have their own durations: the mesh is finer in the shorter one
    h = np.diff(traj.node_times)
    assert not np.isclose(h[0], h[-1], rtol=1e-3)
    for kind, value in dense_usage(traj, r.problem.limits, oracle).items():
        assert value <= 1.001, (kind, value)


def test_tool_via_points_in_task_space(chula2, oracle):
    """Tool via point with an axis, then a tool goal: both reached by the reference fk."""
    p_via, R_via = oracle.tool_pose(VIA)
    axis_via = R_via @ chula2.model.tool_axis_vector
    p_goal, _ = oracle.tool_pose(Q_GOAL)
    r = solve(Problem(chula2, JointTarget(Q_START), ToolTarget(p_goal),
                      via=(ToolTarget(p_via, axis_via),),
                      collocation=CollocationOptions(intervals=30)))
    assert r.success, r.message
    traj = r.trajectory
    assert r.target_times == pytest.approx((traj.node_times[15], traj.duration), abs=0)
    p, R = oracle.tool_pose(traj.evaluate([r.target_times[0]]).q[0])
    assert np.linalg.norm(p - p_via) < 1e-6
    assert (R @ chula2.model.tool_axis_vector) @ axis_via > 1 - 1e-10
    p, _ = oracle.tool_pose(traj.evaluate([traj.duration]).q[0])
    assert np.linalg.norm(p - p_goal) < 1e-6


@pytest.mark.parametrize("scheme", SCHEMES)
def test_minimum_torque_falls_as_the_duration_grows(chula2, scheme):
    """Over durations where the motion, not holding the quill against gravity, dominates
    the effort integral (for Chula 2 it grows again beyond about 1.05 s, as the holding
    cost of d3 accumulates)."""
    values = []
    for duration in (0.7, 0.85, 1.0):
        r = solve(reference_problem(chula2, scheme, 30, "minimum_torque", duration=duration))
        assert r.success, r.message
        values.append(r.objective)
    assert values[0] > values[1] > values[2], values


def test_limits_between_points_are_enforced_by_re_solving(chula2, oracle):
    """Without the interior bounds the plain solution breaks a limit between points;
    with the check and re-solves the returned trajectory keeps every limit within 0.1 %
    at 20 samples per interval, and the notes say so. (Mesh refinement, which would also
    cure the first solve, is off here: ``mesh_rounds`` 0.)"""
    options = CollocationOptions(intervals=50, interior_bounds=False, refine_rounds=0,
                                 mesh_rounds=0)
    problem = reference_problem(chula2, "hermite_simpson", 50, collocation=options)
    plain = solve(problem)
    assert not plain.success and plain.status == "limits_between_points"
    assert max(dense_usage(plain.trajectory, problem.limits, oracle).values()) > 1.01
    problem = dataclasses.replace(problem, collocation=dataclasses.replace(options,
                                                                           refine_rounds=8))
    r = solve(problem)
    assert r.success, r.message
    assert any("limits between points: round" in n for n in r.notes)
    for kind, value in dense_usage(r.trajectory, problem.limits, oracle).items():
        assert value <= 1.001, (kind, value)


def test_payload_from_the_model_slows_the_motion(chula2):
    """A 1 kg point mass at the tool makes the minimum time longer, and the plan's
    efforts are those of the loaded arm (Pinocchio, payload lumped into the last link)."""
    loaded = Robot(dataclasses.replace(chula2.model, payload=Payload(1.0, (0.0, 0.0, 0.0))))
    free = solve(reference_problem(chula2, "trapezoidal", 30))
    heavy = solve(reference_problem(loaded, "trapezoidal", 30))
    assert free.success and heavy.success, heavy.message
    assert heavy.duration > free.duration * 1.005
    s = heavy.trajectory.sample_uniform(200.0)
    assert np.allclose(s.tau, PinocchioOracle(loaded).rnea(s.q, s.qd, s.qdd), atol=1e-9)


def test_duration_bound_of_a_minimum_time_motion(chula2):
    """A loose upper bound changes nothing; one below the optimum has no solution."""
    free = solve(reference_problem(chula2, "trapezoidal", 30))
    loose = solve(reference_problem(chula2, "trapezoidal", 30, duration=2.0))
    assert loose.success and loose.duration == pytest.approx(free.duration, rel=1e-6)
    tight = solve(reference_problem(chula2, "trapezoidal", 30, duration=0.4))
    assert not tight.success and tight.message


def test_effort_too_weak_to_hold_the_arm_fails_with_a_reason(chula2):
    lim = Limits.from_model(chula2.model, effort_scale=0.3)  # d3: 12 N < 18.6 N of weight
    r = solve(reference_problem(chula2, "trapezoidal", 20, limits=lim))
    assert not r.success
    assert "gravity" in r.message and "d3" in r.message


def test_unreachable_tool_target_fails_with_a_reason(chula2):
    r = solve(Problem(chula2, JointTarget(Q_START), ToolTarget(np.array([2.0, 0.0, 0.3])),
                      collocation=CollocationOptions(scheme="trapezoidal", intervals=20)))
    assert not r.success and r.status == "unreachable"
    assert "out of reach within the joint ranges" in r.message
    assert "1.3" in r.message  # about 1.37 m short


@pytest.mark.parametrize("change, key", [
    (dict(objective=Objective.minimum_torque(), duration=None), "duration"),
    (dict(duration=-1.0), "duration"),
    (dict(collocation=CollocationOptions(intervals=1)), "collocation.intervals"),
    (dict(collocation=CollocationOptions(scheme="euler")), "collocation.scheme"),
    (dict(objective=Objective(-1.0, 0.0)), "objective"),
])
def test_user_mistakes_raise_input_error(chula2, change, key):
    problem = dataclasses.replace(reference_problem(chula2, "trapezoidal", 20), **change)
    with pytest.raises(InputError) as info:
        solve(problem)
    assert info.value.key == key


def test_targets_outside_the_limits_raise_input_error(chula2):
    outside = Q_GOAL.copy()
    outside[2] = 0.1  # d3 range is [-0.25, 0]
    with pytest.raises(InputError, match="d3"):
        solve(Problem(chula2, JointTarget(Q_START), JointTarget(outside)))
    with pytest.raises(InputError, match="velocity limit"):
        solve(Problem(chula2, JointTarget(Q_START, np.full(5, 10.0)), JointTarget(Q_GOAL)))


@pytest.mark.parametrize("scheme", SCHEMES)
def test_compiled_kernels_equal_the_symbolic_ones(chula2, scheme):
    if os.environ.get("PLANNER_NO_COMPILE", "") in ("1", "true", "yes") or not shutil.which(
            os.environ.get("CC", "gcc")):
        pytest.skip("compiling is switched off or there is no C compiler")
    path, note = library(chula2.model, scheme)
    assert path is not None, note  # a compiler is there: a failed compile is a defect
    kernels = build_kernels(chula2.model, scheme)
    rng = np.random.default_rng(7)
    for name in NAMES:
        fun, der = compiled_kernel(chula2.model, scheme, name)
        ref = getattr(kernels, name)
        ref_der = local_derivatives(ref)
        u = rng.uniform(-1, 1, ref.size1_in(0))
        p = rng.uniform(0.1, 1, ref.size1_in(1))
        lam = rng.normal(size=ref.size1_out(0))
        pairs = ((fun(u, p), ref(u, p)), (der.jac(u, p), ref_der.jac(u, p)),
                 (der.hess(u, p, lam), ref_der.hess(u, p, lam)))
        for got, want in pairs:
            assert np.allclose(np.array(got), np.array(want), rtol=1e-11, atol=1e-11), name


def test_an_nlp_compiles_only_the_kernels_it_uses(chula2, tmp_path, monkeypatch):
    """A minimum-time NLP never compiles the effort objective's kernel (the largest);
    a minimum-torque one then compiles it, and only it, beside the cached ones."""
    from planner import caches
    from planner.collocation.nlp import compiled
    from planner.collocation.nlp.structure import structure_of
    from planner.collocation.nlp.transcription import build_nlp

    if not compiled.enabled() or not shutil.which(os.environ.get("CC", "gcc")):
        pytest.skip("compiling is switched off or there is no C compiler")
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(tmp_path))
    caches.clear("collocation.library", "collocation.loaded", "collocation.nlp")
    model = dataclasses.replace(chula2.model, name="only-used")  # its own libraries
    robot = Robot(model)
    start, goal = JointTarget(np.zeros(robot.n)), JointTarget(np.full(robot.n, 0.1))
    options = CollocationOptions(scheme="trapezoidal", intervals=4)
    fast = Problem(robot, start, goal, collocation=options)
    build_nlp(structure_of(fast))

    def built() -> set[str]:
        # a long kernel's library is first its unoptimised '.quick.so'
        return {p.name.rsplit("_", 1)[1].removesuffix(".so").removesuffix(".quick")
                for p in tmp_path.glob("plc_*.so")}

    assert built() == {"point", "interval", "interior", "smooth"}
    gentle = Problem(robot, start, goal, collocation=options, duration=2.0,
                     objective=Objective(0.0, 1.0))
    build_nlp(structure_of(gentle))
    assert built() == {"point", "interval", "interior", "smooth", "torque"}
    caches.clear("collocation.library", "collocation.loaded", "collocation.nlp")
