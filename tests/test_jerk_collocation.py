"""The jerk-limited collocation against the seven-segment closed form (one joint) and
against finite differences at 1 kHz on Chula 2 (accelerations, Pinocchio's dynamics)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import planner
from planner.jerk.collocation import plan_jerk
from planner.limits import Limits
from planner.pinocchio_model import to_pinocchio
from planner.profiles import seven_segment

HERE = Path(__file__).parent
ROOT = HERE.parent
GOAL = [1.5, -1.0, -0.15, 1.0, 0.5]
JERK = np.array([500.0, 800.0, 200.0, 2000.0, 2000.0])


@pytest.fixture(scope="module")
def one_joint():
    return planner.load_robot(HERE / "data" / "one_joint.yaml")


def single(robot, D, V, A, J, N, guess="seven_segment"):
    L = Limits.from_model(robot.model)
    return plan_jerk(robot, [0.0], [D], L.lower, L.upper, [V], [A], L.effort, [J],
                     intervals=N, guess=guess)


@pytest.mark.parametrize("D, V, A, J", [
    (1.5, 1.0, 2.0, 5.0),    # both limits reached
    (1.5, 1.0, 2.0, 2.0),    # A not reached (V J < A^2)
    (0.6, 1.0, 2.0, 10.0),   # V not reached
    (0.05, 1.0, 2.0, 10.0),  # neither
])
def test_matches_the_seven_segment_profile(one_joint, D, V, A, J):
    reference = seven_segment(D, V, A, J).duration
    _, stats = single(one_joint, D, V, A, J, 100)
    # a feasible motion: never faster than the true optimum; within 0.1 % of it
    assert reference * (1 - 1e-7) <= stats.duration <= reference * 1.001
    assert stats.jerk_usage.worst <= 1.0 and stats.usage.worst <= 1.0


def test_converges_as_the_mesh_is_refined(one_joint):
    reference = seven_segment(1.5, 1.0, 2.0, 5.0).duration
    errors = [single(one_joint, 1.5, 1.0, 2.0, 5.0, N, guess="retime")[1].duration
              / reference - 1 for N in (25, 50, 100)]
    assert errors[0] > errors[1] > errors[2] > -1e-7
    assert errors[2] < 0.25 * errors[0]  # about first order in h or better


def test_single_joint_rises_as_the_jerk_limit_falls_and_tends_to_bang_bang(one_joint):
    D, V, A = 1.5, 1.0, 2.0
    durations = [single(one_joint, D, V, A, J, 60)[1].duration for J in (100.0, 10.0, 3.0)]
    assert durations[0] < durations[1] < durations[2]
    bang_bang = D / V + V / A  # the jerk-free minimum time (velocity limit reached)
    # the closed form exceeds it by A / J = 1 %; the mesh of 60 adds under 1 %
    assert 0 < durations[0] / bang_bang - 1 < 0.02


@pytest.fixture(scope="module")
def chula2_args(chula2):
    L = Limits.from_model(chula2.model)
    return chula2, L, (np.zeros(5), np.array(GOAL), L.lower, L.upper, L.velocity,
                       L.acceleration, L.effort)


def test_chula2_rises_as_the_jerk_limit_falls(chula2_args):
    robot, _, args = chula2_args
    factors = (4.0, 1.0, 0.25)
    durations = [plan_jerk(robot, *args, JERK * f, intervals=30)[1].duration
                 for f in factors]
    assert durations[0] < durations[1] < durations[2]
    # no joint can beat its own seven-segment time under the same limits
    _, L, _ = chula2_args
    for f, d in zip(factors, durations, strict=True):
        bound = max(seven_segment(GOAL[j], L.velocity[j], L.acceleration[j],
                                  JERK[j] * f).duration for j in range(5))
        assert d >= bound * (1 - 1e-7)


def test_chula2_tends_to_the_jerk_free_optimum(chula2_args):
    """With a jerk limit that no longer binds, the minimum time approaches the jerk-free
    plan of the reference scenario as the mesh is refined (from above: the piecewise
    linear accelerations cannot switch inside an interval)."""
    robot, _, args = chula2_args
    jerk_free = planner.plan(planner.load_scenario(ROOT / "scenarios" / "reference.yaml"))
    gaps = [plan_jerk(robot, *args, JERK * 64, intervals=N)[1].duration
            / jerk_free.duration - 1 for N in (20, 40)]
    assert gaps[0] > gaps[1] > -1e-3
    assert gaps[1] < 0.04


def test_chula2_finite_differences_at_1khz(chula2_args):
    robot, L, args = chula2_args
    rate = np.array([207.0, 75.0, 216.0, 2.0, 2.2])  # about 0.6 of the peaks without it
    traj, stats = plan_jerk(robot, *args, JERK, rate, intervals=30)
    t = np.arange(0.0, traj.duration, 1e-3)
    smp = traj.evaluate(t)
    # forward differences are means over each step: within any bound held everywhere
    fd_jerk = np.diff(smp.qdd, axis=0) / 1e-3
    assert np.all(np.abs(fd_jerk) <= JERK * (1 + 1e-6) + 1e-6)
    assert np.max(np.abs(fd_jerk) / JERK) > 0.99  # the jerk limit binds
    assert np.all(np.abs(smp.qd) <= L.velocity * (1 + 1e-6))
    assert np.all(np.abs(smp.qdd) <= L.acceleration * (1 + 1e-6))
    pm, _ = to_pinocchio(robot.model)
    data = pm.createData()
    tau = np.array([pin.rnea(pm, data, *x) for x in zip(smp.q, smp.qd, smp.qdd, strict=True)])
    assert np.all(np.abs(tau) <= L.effort * (1 + 1e-6))
    fd_rate = np.diff(tau, axis=0) / 1e-3
    assert np.all(np.abs(fd_rate) <= rate * (1 + 1e-3) + 1e-6)
    assert np.max(np.abs(fd_rate) / rate) > 0.99  # the effort-rate limit binds
    # rest with zero acceleration at both ends, at the right places; continuous qdd
    end = traj.evaluate([0.0, traj.duration])
    np.testing.assert_allclose(end.q, [np.zeros(5), GOAL], atol=1e-9)
    assert np.max(np.abs(end.qd)) <= 1e-9 and np.max(np.abs(end.qdd)) <= 1e-7
    inner = traj.breaks[1:-1]
    assert np.max(np.abs(traj.qdd_poly(inner - 1e-12) - traj.qdd_poly(inner + 1e-12))) <= 1e-6
    assert stats.duration > plan_jerk(robot, *args, JERK, intervals=30)[1].duration


def test_bad_inputs(one_joint):
    from planner.errors import InputError
    L = Limits.from_model(one_joint.model)
    with pytest.raises(InputError, match="limits.jerk"):
        plan_jerk(one_joint, [0.0], [1.0], L.lower, L.upper, L.velocity, L.acceleration,
                  L.effort, [np.inf])
    with pytest.raises(InputError, match="goal.positions"):
        plan_jerk(one_joint, [0.0], [9.0], L.lower, L.upper, L.velocity, L.acceleration,
                  L.effort, [1.0])
