"""Jerk-limited collocation through ``planner.plan`` (the jerk and effort-rate rows of the
one transcription, every scheme) against the seven-segment closed form (one joint) and
against finite differences at 1 kHz on Chula 2 (accelerations, Pinocchio's dynamics)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import planner
from planner.limits import Limits
from planner.pinocchio_model import to_pinocchio
from planner.problem import CollocationOptions, JointTarget, Problem
from planner.profiles import seven_segment

HERE = Path(__file__).parent
ROOT = HERE.parent
GOAL = [1.5, -1.0, -0.15, 1.0, 0.5]
JERK = np.array([500.0, 800.0, 200.0, 2000.0, 2000.0])
SCHEMES = ("trapezoidal", "hermite_simpson")


@pytest.fixture(scope="module")
def one_joint():
    return planner.load_robot(HERE / "data" / "one_joint.yaml")


def limits_of(robot, *, velocity=None, acceleration=None, jerk=None, effort_rate=None):
    """The model's limits with the given ones replaced (each (n,))."""
    base = Limits.from_model(robot.model)
    return dataclasses.replace(
        base, velocity=base.velocity if velocity is None else np.asarray(velocity, float),
        acceleration=base.acceleration if acceleration is None else np.asarray(acceleration,
                                                                               float),
        jerk=None if jerk is None else np.asarray(jerk, float),
        effort_rate=None if effort_rate is None else np.asarray(effort_rate, float))


def plan(robot, goal, limits, intervals, scheme="hermite_simpson", **options):
    problem = Problem(robot, JointTarget(np.zeros(robot.n)), JointTarget(np.asarray(goal, float)),
                      limits=limits, collocation=CollocationOptions(
                          scheme=scheme, intervals=intervals, **options))
    result = planner.plan(problem)
    assert result.success, result.message
    return result


def single(robot, D, V, A, J, N, scheme="hermite_simpson", **options):
    return plan(robot, [D], limits_of(robot, velocity=[V], acceleration=[A], jerk=[J]), N,
                scheme, **options)


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("D, V, A, J", [
    (1.5, 1.0, 2.0, 5.0),    # both limits reached
    (1.5, 1.0, 2.0, 2.0),    # A not reached (V J < A^2)
    (0.6, 1.0, 2.0, 10.0),   # V not reached
    (0.05, 1.0, 2.0, 10.0),  # neither
])
def test_matches_the_seven_segment_profile(one_joint, scheme, D, V, A, J):
    reference = seven_segment(D, V, A, J).duration
    result = single(one_joint, D, V, A, J, 100, scheme)
    # a feasible motion: never faster than the true optimum; within 0.1 % of it
    assert reference * (1 - 1e-7) <= result.duration <= reference * 1.001
    worst = result.verification["worst_usage"]
    assert worst["jerk"] <= 1.0 + 1e-6 and worst["velocity"] <= 1.0 + 1e-6


@pytest.mark.parametrize("scheme", SCHEMES)
def test_converges_as_the_mesh_is_refined(one_joint, scheme):
    """Uniform meshes (no refinement): the error falls with the mesh and stays above the
    closed form."""
    reference = seven_segment(1.5, 1.0, 2.0, 5.0).duration
    errors = [single(one_joint, 1.5, 1.0, 2.0, 5.0, N, scheme, mesh_rounds=0).duration
              / reference - 1 for N in (25, 50, 100)]
    assert errors[0] > errors[1] > errors[2] > -1e-7
    assert errors[2] < 0.5 * errors[0]


def test_single_joint_rises_as_the_jerk_limit_falls_and_tends_to_bang_bang(one_joint):
    D, V, A = 1.5, 1.0, 2.0
    durations = [single(one_joint, D, V, A, J, 60).duration for J in (100.0, 10.0, 3.0)]
    assert durations[0] < durations[1] < durations[2]
    bang_bang = D / V + V / A  # the jerk-free minimum time (velocity limit reached)
    # the closed form exceeds it by A / J = 1 %; the mesh of 60 adds under 1 %
    assert 0 < durations[0] / bang_bang - 1 < 0.02


def test_chula2_rises_as_the_jerk_limit_falls(chula2):
    factors = (4.0, 1.0, 0.25)
    durations = [plan(chula2, GOAL, limits_of(chula2, jerk=JERK * f), 30).duration
                 for f in factors]
    assert durations[0] < durations[1] < durations[2]
    # no joint can beat its own seven-segment time under the same limits
    L = Limits.from_model(chula2.model)
    for f, d in zip(factors, durations, strict=True):
        bound = max(seven_segment(GOAL[j], L.velocity[j], L.acceleration[j],
                                  JERK[j] * f).duration for j in range(5))
        assert d >= bound * (1 - 1e-7)


def test_chula2_tends_to_the_jerk_free_optimum(chula2):
    """With a jerk limit that no longer binds, the minimum time approaches the jerk-free
    plan of the reference scenario (from above: the accelerations must now be
    continuous)."""
    jerk_free = planner.plan(planner.load_scenario(ROOT / "scenarios" / "reference.yaml"))
    gaps = [plan(chula2, GOAL, limits_of(chula2, jerk=JERK * 64), N).duration
            / jerk_free.duration - 1 for N in (20, 40)]
    assert gaps[0] > gaps[1] > -1e-3
    assert gaps[1] < 0.04


@pytest.mark.parametrize("scheme", SCHEMES)
def test_chula2_finite_differences_at_1khz(chula2, scheme):
    L = Limits.from_model(chula2.model)
    rate = np.array([207.0, 75.0, 216.0, 2.0, 2.2])  # about 0.6 of the peaks without it
    result = plan(chula2, GOAL, limits_of(chula2, jerk=JERK, effort_rate=rate), 30, scheme)
    traj = result.trajectory
    t = np.arange(0.0, traj.duration, 1e-3)
    smp = traj.evaluate(t)
    # forward differences are means over each step: within any bound held everywhere
    fd_jerk = np.diff(smp.qdd, axis=0) / 1e-3
    assert np.all(np.abs(fd_jerk) <= JERK * (1 + 1e-6) + 1e-6)
    assert np.max(np.abs(fd_jerk) / JERK) > 0.99  # the jerk limit binds
    assert np.all(np.abs(smp.qd) <= L.velocity * (1 + 1e-6))
    assert np.all(np.abs(smp.qdd) <= L.acceleration * (1 + 1e-6))
    pm, _ = to_pinocchio(chula2.model)
    data = pm.createData()
    tau = np.array([pin.rnea(pm, data, *x) for x in zip(smp.q, smp.qd, smp.qdd, strict=True)])
    assert np.all(np.abs(tau) <= L.effort * (1 + 1e-3))  # the check's tolerance
    fd_rate = np.diff(tau, axis=0) / 1e-3
    assert np.all(np.abs(fd_rate) <= rate * (1 + 1e-3) + 1e-6)
    assert np.max(np.abs(fd_rate) / rate) > 0.99  # the effort-rate limit binds
    # rest with zero acceleration at both ends, at the right places; continuous qdd
    end = traj.evaluate([0.0, traj.duration])
    np.testing.assert_allclose(end.q, [np.zeros(5), GOAL], atol=1e-9)
    # (the end values of the exported polynomials, summed from the interval's start)
    assert np.max(np.abs(end.qd)) <= 1e-8 and np.max(np.abs(end.qdd)) <= 1e-7
    inner = traj.breaks[1:-1]
    assert np.max(np.abs(traj.qdd_poly(inner - 1e-12) - traj.qdd_poly(inner + 1e-12))) <= 1e-6
    without_rate = plan(chula2, GOAL, limits_of(chula2, jerk=JERK), 30, scheme)
    assert result.duration > without_rate.duration


def test_effort_rate_alone_needs_no_jerk_limit(chula2):
    """An effort-rate limit without any jerk limit plans too (the accelerations are
    continuous states either way)."""
    rate = np.array([207.0, 75.0, 216.0, 2.0, 2.2])
    result = plan(chula2, GOAL, limits_of(chula2, effort_rate=rate), 30)
    assert result.verification["worst_usage"]["effort_rate"] <= 1.001
    assert "jerk" not in result.verification["worst_usage"]
