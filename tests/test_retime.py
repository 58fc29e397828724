"""Retiming with TOPPRA: checked against Pinocchio, closed forms and the dense grid."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from retime_cases import (
    Q_GOAL,
    Q_START,
    limits_with,
    oracle,
    pin_rnea,
    random_waypoints,
    toppra_reference,
)

from planner.check import TOLERANCE
from planner.errors import InputError
from planner.limits import Limits
from planner.problem import JointTarget, Objective, Problem, RetimeOptions, ToolTarget
from planner.result import Status
from planner.retime import retime_waypoints, solve, straight_line
from planner.retime.coefficients import compute_coefficients
from planner.retime.path import build_path, make_gridpoints
from planner.robot import BATCH_CHUNK, Robot


@pytest.fixture(scope="module")
def chula_friction(chula2) -> Robot:
    joints = tuple(replace(j, viscous=v, coulomb=c) for j, v, c in
                   zip(chula2.model.joints, (1.0, 0.5, 5.0, 0.05, 0.05),
                       (1.0, 0.5, 3.0, 0.05, 0.05), strict=True))
    return Robot(replace(chula2.model, joints=joints))


# -- the path and its effort coefficients --------------------------------------------------

@pytest.mark.parametrize("name", ("chula2", "puma560"))
def test_effort_coefficients_match_pinocchio(robots, name):
    """a = M q', b = M q'' + C(q, q') q', c = g(q) against Pinocchio's crba and rnea."""
    robot = robots[name]
    limits = Limits.from_model(robot.model)
    path, _ = build_path(random_waypoints(limits, 5, seed=3), limits, robot.joint_names)
    s = make_gridpoints(path, 41)
    coef = compute_coefficients(robot, path, s)
    pm, data = oracle(robot)
    for i in range(len(s)):
        q, qs, qss = coef.q[i], coef.qs[i], coef.qss[i]
        M = pin.crba(pm, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(pm, data, q).copy()
        assert np.allclose(coef.a[i], M @ qs, atol=1e-9)
        assert np.allclose(coef.b[i], pin.rnea(pm, data, q, qs, qss) - g, atol=1e-9)
        assert np.allclose(coef.c[i], g, atol=1e-9)


def test_batched_rnea_matches_pinocchio_across_chunks(chula_friction):
    """Robot.rnea_batch (FunctionBuffer, in chunks) on more states than one chunk."""
    robot = chula_friction
    rng = np.random.default_rng(8)
    count = BATCH_CHUNK + 37
    q = rng.uniform(robot.model.lower(), robot.model.upper(), size=(count, robot.n))
    qd, qdd = rng.normal(size=(2, count, robot.n))
    assert np.allclose(robot.rnea_batch(q, qd, qdd), pin_rnea(robot, q, qd, qdd), atol=1e-9)


def test_gridpoints_hold_every_knot_and_the_requested_count(chula2):
    limits = Limits.from_model(chula2.model)
    path, _ = build_path(random_waypoints(limits, 6, seed=4), limits, chula2.joint_names)
    s = make_gridpoints(path, 37)
    assert len(s) == 37 and s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    assert all(np.min(np.abs(s - k)) < 1e-15 for k in path.knots)
    with pytest.raises(InputError, match="gridpoints"):
        make_gridpoints(path, 5)


# -- closed forms: velocity-limited and torque-limited ----------------------------------------

def test_velocity_limited_line_matches_the_trapezoid(chula2):
    """Efforts unbounded: along a line the path speed is a trapezoid in s with
    V = min v_j / |dq_j| and A = min a_j / |dq_j|, so T = 1/V + V/A."""
    base = Limits.from_model(chula2.model)
    limits = limits_with(base, effort=base.effort * 1e4)
    dq = np.abs(Q_GOAL - Q_START)
    V, A = np.min(limits.velocity / dq), np.min(limits.acceleration / dq)
    assert V**2 / A < 1.0  # the cruise phase exists
    res = straight_line(chula2, Q_START, Q_GOAL, limits, RetimeOptions(gridpoints=201))
    assert res.success and res.scheme == "toppra" and res.intervals == 200
    assert res.objective == pytest.approx(1 / V + V / A, rel=2e-3)
    usage = res.trajectory.limit_usage(limits, per_interval=50)
    assert usage.worst <= 1.0 + TOLERANCE
    assert usage.usage["velocity"][int(np.argmin(limits.velocity / dq))] > 0.999


def test_torque_limited_single_joint_matches_bang_bang(chula2):
    """q1 alone turns about the vertical base axis: tau_1 = M_11 qdd_1 exactly (no
    gravity, no Coriolis term), so with only its effort binding T = 2 sqrt(dq M_11 / E)."""
    base = Limits.from_model(chula2.model)
    effort = base.effort * 10
    effort[0] = 1.5
    limits = limits_with(base, effort=effort, acceleration=np.full(5, np.inf))
    q0 = np.array([-0.5, 0.7, -0.1, 0.3, 0.2])
    q1 = q0 + np.array([1.2, 0, 0, 0, 0])
    pm, data = oracle(chula2)
    M11 = pin.crba(pm, data, q0)[0, 0]
    peak = np.sqrt(1.2 * effort[0] / M11)  # speed at the switch
    assert peak < limits.velocity[0]
    res = straight_line(chula2, q0, q1, limits, RetimeOptions(gridpoints=201))
    assert res.objective == pytest.approx(2 * np.sqrt(1.2 * M11 / effort[0]), rel=2e-3)
    usage = res.trajectory.limit_usage(limits, per_interval=50)
    assert usage.worst <= 1.0 + TOLERANCE
    assert usage.usage["effort"][0] > 0.999
    assert usage.usage["velocity"][0] < 0.99


def test_same_duration_as_toppra_with_pinocchio_dynamics(chula2):
    """The project's wrapper and toppra's own constraints with Pinocchio's rnea, on the
    same spline and gridpoints, find the same minimum time (ours may only be slower by
    the margins it adds between gridpoints)."""
    limits = Limits.from_model(chula2.model)
    wp = random_waypoints(limits, 4, seed=5)
    t_ref = toppra_reference(chula2, wp, limits, 121)
    res = retime_waypoints(chula2, wp, limits, RetimeOptions(gridpoints=121))
    assert t_ref * (1 - 1e-6) <= res.duration <= t_ref * 1.01


def test_coulomb_friction_costs_what_toppra_dry_friction_costs(chula_friction):
    """Coulomb friction alone: toppra's own dry-friction term gives the reference. It
    counts on friction in the direction of motion at the ends too, where the arm is at
    rest and sign(qd) may take any value, so ours may be a little slower (0.6 % here);
    a friction model off by the friction itself costs several per cent."""
    joints = tuple(replace(j, viscous=0.0) for j in chula_friction.model.joints)
    robot = Robot(replace(chula_friction.model, joints=joints))
    limits = Limits.from_model(robot.model)
    wp = np.vstack([Q_START, Q_GOAL])
    t_ref = toppra_reference(robot, wp, limits, 201)
    res = retime_waypoints(robot, wp, limits, RetimeOptions(gridpoints=201))
    assert t_ref * (1 - 1e-6) <= res.duration <= t_ref * 1.02
    assert res.trajectory.limit_usage(limits, per_interval=50).worst <= 1.0 + TOLERANCE


# -- the trajectory: on the path, consistent, within limits ----------------------------------

@pytest.mark.parametrize("name,seed", [("chula2", 11), ("chula2", 12), ("puma560", 13)])
def test_curved_paths_respect_every_limit_on_the_dense_grid(robots, name, seed):
    robot = robots[name]
    limits = Limits.from_model(robot.model)
    wp = random_waypoints(limits, 5, seed)
    res = retime_waypoints(robot, wp, limits)
    traj = res.trajectory
    for per in (20, 50):
        assert traj.limit_usage(limits, per_interval=per).worst <= 1.0 + TOLERANCE
    assert res.limit_usage.worst <= 1.0 + TOLERANCE and res.objective == traj.duration
    assert res.notes and "gridpoints" in res.notes[0]
    # it passes through every waypoint, at rest at both ends
    q_nodes = traj.evaluate(traj.node_times).q
    for w in wp:
        assert np.min(np.linalg.norm(q_nodes - w, axis=1)) < 1e-9
    ends = traj.evaluate([0.0, traj.duration])
    assert np.allclose(ends.qd, 0.0, atol=1e-12)


def test_the_trajectory_is_consistent_and_continuous(chula2):
    limits = Limits.from_model(chula2.model)
    traj = retime_waypoints(chula2, random_waypoints(limits, 4, seed=21), limits).trajectory
    t = np.linspace(0.01, traj.duration - 0.01, 301)
    h = 1e-6
    ahead, back, mid = traj.evaluate(t + h), traj.evaluate(t - h), traj.evaluate(t)
    assert np.allclose((ahead.q - back.q) / (2 * h), mid.qd, atol=1e-6)
    inner = traj.breaks[1:-1]
    for poly in (traj.q_poly, traj.qd_poly):
        assert np.allclose(poly(inner - 1e-11), poly(inner + 1e-11), atol=1e-8)


def test_straight_line_stays_on_the_line(chula2):
    limits = Limits.from_model(chula2.model)
    traj = straight_line(chula2, Q_START, Q_GOAL, limits).trajectory
    q = traj.evaluate(traj.dense_times(10)).q
    frac = (q - Q_START) @ (Q_GOAL - Q_START) / np.sum((Q_GOAL - Q_START) ** 2)
    assert np.allclose(q, Q_START + frac[:, None] * (Q_GOAL - Q_START), atol=1e-12)
    assert np.all(np.diff(frac) >= -1e-12)


def test_effort_in_the_samples_is_pinocchio_rnea_of_the_samples(chula2):
    limits = Limits.from_model(chula2.model)
    traj = retime_waypoints(chula2, random_waypoints(limits, 4, seed=31), limits).trajectory
    samples = traj.sample_uniform(200.0)
    ref = pin_rnea(chula2, samples.q, samples.qd, samples.qdd)
    assert np.allclose(samples.tau, ref, atol=1e-9)


def test_friction_is_respected_and_used(chula_friction):
    """Viscous and Coulomb friction: within the limits on the dense grid by an effort
    computed independently (Pinocchio plus the closed-form friction), and q1's effort
    limit is reached (the friction model is not overly cautious)."""
    robot = chula_friction
    limits = Limits.from_model(robot.model)
    res = straight_line(robot, Q_START, Q_GOAL, limits)
    traj = res.trajectory
    samples = traj.evaluate(traj.dense_times(40))
    tau = pin_rnea(robot, samples.q, samples.qd, samples.qdd)
    assert np.allclose(samples.tau, tau, atol=1e-9)
    assert np.max(np.abs(tau) / limits.effort) <= 1.0 + TOLERANCE
    assert np.max(np.abs(tau[:, 0])) / limits.effort[0] > 0.99
    plain = straight_line(robot, Q_START, Q_GOAL, limits_with(limits, effort=limits.effort * 50))
    assert res.duration > plain.duration  # the effort limit binds with friction


def test_end_speeds_give_the_requested_velocities(chula2):
    limits = Limits.from_model(chula2.model)
    res = straight_line(chula2, Q_START, Q_GOAL, limits,
                        RetimeOptions(start_speed=0.5, end_speed=0.3))
    ends = res.trajectory.evaluate([0.0, res.duration])
    assert np.allclose(ends.qd[0], 0.5 * (Q_GOAL - Q_START), atol=1e-9)
    assert np.allclose(ends.qd[1], 0.3 * (Q_GOAL - Q_START), atol=1e-9)
    assert res.trajectory.limit_usage(limits).worst <= 1.0 + TOLERANCE


def test_solve_maps_velocities_along_the_tangent(chula2):
    tangent = Q_GOAL - Q_START
    problem = Problem(chula2, JointTarget(Q_START, 0.4 * tangent), JointTarget(Q_GOAL),
                      method="retime")
    seen = []
    res = solve(problem, progress=seen.append)
    assert np.allclose(res.trajectory.evaluate(0.0).qd[0], 0.4 * tangent, atol=1e-9)
    assert seen and seen[-1]["objective"] == pytest.approx(res.duration)
    off = Problem(chula2, JointTarget(Q_START, np.array([0.1, 0, 0, 0, 0.2])),
                  JointTarget(Q_GOAL), method="retime")
    with pytest.raises(InputError, match="tangent"):
        solve(off)
    with pytest.raises(InputError, match="joint-space goal"):
        solve(replace(problem, goal=ToolTarget(np.array([0.3, 0.2, 0.3]))))
    with pytest.raises(InputError, match="minimum_time"):
        solve(replace(problem, objective=Objective.minimum_torque(), duration=2.0))
    slow = solve(replace(problem, duration=0.1))
    assert not slow.success and slow.status == Status.INFEASIBLE
    assert "duration bound" in slow.message


def test_viscous_rows_bound_the_viscous_term_from_both_sides(chula_friction):
    """The linear rows stand in for ``w sqrt(x)`` (w = V q'(s), x = sd^2): over
    0 <= x <= x_max the upper row must lie above it and the lower row below, for every
    linearisation point, whatever the sign of w."""
    from planner.retime.coefficients import build_rows, compute_coefficients

    robot = chula_friction
    limits = Limits.from_model(robot.model)
    rng = np.random.default_rng(21)
    waypoints = np.vstack([rng.uniform(limits.lower, limits.upper) * 0.5 for _ in range(3)])
    path, _ = build_path(waypoints, limits, robot.joint_names)
    s = make_gridpoints(path, 41)
    coef = compute_coefficients(robot, path, s)
    n = robot.n
    w = coef.viscous
    assert np.any(w > 0) and np.any(w < 0)
    for x_lin in (None, rng.uniform(0.0, 1.0, size=len(s))):
        rows = build_rows(coef, limits, None if x_lin is None else x_lin * 1.0)
        x_max = rows.x_max[:, None]
        for frac in np.linspace(0.0, 1.0, 11):
            x = frac * x_max
            true = coef.b * x + coef.c + w * np.sqrt(x)
            upper = rows.b[:, :n] * x + rows.c[:, :n] - coef.coulomb_hi
            lower = -(rows.b[:, n:2 * n] * x + rows.c[:, n:2 * n]) - coef.coulomb_lo
            assert np.all(upper >= true - 1e-9)
            assert np.all(lower <= true + 1e-9)
