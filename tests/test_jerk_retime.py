"""The jerk-limited retiming: exact path expressions and composition, and its result
against finite differences at 1 kHz (accelerations, Pinocchio's inverse dynamics)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from planner.limits import Limits
from planner.pinocchio_model import to_pinocchio
from planner.retime.jerk.compose import compose, timing_poly
from planner.retime.jerk.path_expr import path_derivatives_function
from planner.retime.jerk.timing import retime_jerk
from planner.retime.path import build_path

WAYPOINTS = [[0, 0, 0, 0, 0], [0.4, -0.6, -0.05, 0.2, 0.3], [1.0, -0.3, -0.12, 0.6, 0.6],
             [1.5, -1.0, -0.15, 1.0, 0.5]]
JERK = np.array([500.0, 800.0, 200.0, 2000.0, 2000.0])
RATE = np.array([430.0, 160.0, 75.0, 4.0, 2.0])  # about 0.6 of the unlimited rate peaks
INTERVALS = 40


@pytest.fixture(scope="module")
def setup(chula2):
    limits = Limits.from_model(chula2.model)
    path, _ = build_path(WAYPOINTS, limits, chula2.joint_names)
    return chula2, limits, path


def run(setup, jerk=JERK, rate=None, intervals=INTERVALS):
    robot, L, path = setup
    return retime_jerk(robot, path, L.lower, L.upper, L.velocity, L.acceleration, L.effort,
                       jerk, rate, intervals=intervals)


@pytest.fixture(scope="module")
def with_rate(setup):
    return run(setup, rate=RATE)


def test_path_expressions_match_the_spline(setup):
    _, _, path = setup
    f = path_derivatives_function(path)
    s = np.random.default_rng(1).uniform(0, 1, 25)
    for k in range(4):
        ours = np.array([np.asarray(f(sk)[k]).ravel() for sk in s])
        np.testing.assert_allclose(ours, path(s, k), rtol=1e-10, atol=1e-10)


def test_composition_is_q_of_s_of_t(setup):
    _, _, path = setup
    rng = np.random.default_rng(2)
    N = 7
    t = np.linspace(0.0, 1.2, N + 1)
    # a monotone timing (the speed stays above 0.2), integrated exactly
    u = rng.uniform(-1, 1, N)
    s, sd, sdd = [0.0], [1.0], [0.0]
    h = t[1]
    for k in range(N):
        s.append(s[-1] + sd[-1] * h + sdd[-1] * h**2 / 2 + u[k] * h**3 / 6)
        sd.append(sd[-1] + sdd[-1] * h + u[k] * h**2 / 2)
        sdd.append(sdd[-1] + u[k] * h)
    s, sd, sdd = (np.array(x) for x in (s, sd, sdd))
    scale = 0.999 / s[-1]  # stay inside [0, 1] (the spline is not defined outside)
    s, sd, sdd, u = s * scale, sd * scale, sdd * scale, u * scale
    pq = compose(path, t, s, sd, sdd, u)
    st = timing_poly(t, s, sd, sdd, u)
    tt = np.linspace(0, t[-1], 301)
    x, xd, xdd = st(tt), st(tt, 1), st(tt, 2)
    np.testing.assert_allclose(pq(tt), path(x), atol=1e-12)
    np.testing.assert_allclose(pq(tt, 1), path(x, 1) * xd[:, None], atol=1e-10)
    np.testing.assert_allclose(pq(tt, 2), path(x, 2) * xd[:, None] ** 2
                               + path(x, 1) * xdd[:, None], atol=1e-9)


def fd_check(traj, robot, limits, jerk, rate):
    """Forward differences at 1 kHz: the mean of a derivative over each step, which is
    within any bound the derivative keeps everywhere."""
    t = np.arange(0.0, traj.duration, 1e-3)
    smp = traj.evaluate(t)
    fd_jerk = np.diff(smp.qdd, axis=0) / 1e-3
    assert np.all(np.abs(fd_jerk) <= jerk * (1 + 1e-3) + 1e-6)
    usage = {"velocity": np.max(np.abs(smp.qd), axis=0) / limits.velocity,
             "acceleration": np.max(np.abs(smp.qdd), axis=0) / limits.acceleration}
    pm, _ = to_pinocchio(robot.model)
    data = pm.createData()
    tau = np.array([pin.rnea(pm, data, *x) for x in zip(smp.q, smp.qd, smp.qdd,
                                                        strict=True)])
    usage["effort"] = np.max(np.abs(tau), axis=0) / limits.effort
    for kind, u in usage.items():
        assert np.all(u <= 1 + 1e-6), (kind, u)
    if rate is not None:
        fd_rate = np.diff(tau, axis=0) / 1e-3
        assert np.all(np.abs(fd_rate) <= rate * (1 + 1e-3) + 1e-6), np.max(
            np.abs(fd_rate) / rate, axis=0)
    return fd_jerk, tau


def test_retimed_jerk_and_effort_rate_within_limits(setup, with_rate):
    robot, L, _ = setup
    traj, stats = with_rate
    fd_jerk, tau = fd_check(traj, robot, L, JERK, RATE)
    assert stats.duration >= stats.toppra_duration
    assert stats.usage.worst <= 1.0 and stats.jerk_usage.worst <= 1.0
    assert max(np.max(np.abs(fd_jerk) / JERK), np.max(np.abs(np.diff(tau, axis=0) / 1e-3)
                                                      / RATE)) > 0.95  # a limit binds
    # at rest with zero acceleration at both ends; accelerations continuous everywhere
    end = traj.evaluate([0.0, traj.duration])
    assert np.max(np.abs(end.qd)) <= 1e-9 and np.max(np.abs(end.qdd)) <= 1e-7
    np.testing.assert_allclose(end.q, np.array(WAYPOINTS)[[0, -1]], atol=1e-9)
    inner = traj.breaks[1:-1]
    left = traj.qdd_poly(inner - 1e-12)
    right = traj.qdd_poly(inner + 1e-12)
    assert np.max(np.abs(left - right)) <= 1e-6


def test_minimum_time_rises_as_the_jerk_limit_falls(setup):
    durations = [run(setup, jerk=JERK * f)[1].duration for f in (4.0, 1.0, 0.25)]
    assert durations[0] < durations[1] < durations[2]


def test_tends_to_toppra_as_the_jerk_limit_grows_and_the_mesh_is_refined(setup):
    gaps = []
    for N in (30, 60):
        _, stats = run(setup, jerk=JERK * 100, intervals=N)
        gaps.append(stats.duration / stats.toppra_duration - 1)
    assert 0 <= gaps[1] < gaps[0] and gaps[1] < 0.03


def test_bad_bounds_are_input_errors(setup):
    from planner.errors import InputError
    with pytest.raises(InputError, match="limits.jerk"):
        run(setup, jerk=np.zeros(5))
    with pytest.raises(InputError, match="intervals"):
        run(setup, intervals=2)
