"""The check between points: its grid, its usage against closed forms, its tolerance,
its registry of kinds, and the loop that tightens and re-solves."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

from planner.check import (
    JOINT_KINDS,
    PER_INTERVAL,
    TOLERANCE,
    LimitKind,
    check_and_resolve,
    check_trajectory,
    dense_grid,
    registered,
)
from planner.check.kinds import base
from planner.limits import Limits
from planner.trajectory import Trajectory


def quintic(robot, dq: np.ndarray, T: float) -> Trajectory:
    """Rest to rest from 0 by ``dq`` in ``T``: q = dq (10 s^3 - 15 s^4 + 6 s^5)."""
    n = robot.n
    return Trajectory.from_quintic(robot, [0.0, T], np.vstack([np.zeros(n), dq]),
                                   np.zeros((2, n)), np.zeros((2, n)))


def wide_limits(robot, **changes) -> Limits:
    """The model's limits with effort made irrelevant (the checks below are kinematic)."""
    lim = Limits.from_model(robot.model)
    values = dict(lower=lim.lower - 10, upper=lim.upper + 10, velocity=lim.velocity,
                  acceleration=lim.acceleration, effort=lim.effort * 1e6)
    values.update(changes)
    return Limits(**values)


def test_the_joint_kinds_come_first_in_model_order():
    assert tuple(registered())[:4] == JOINT_KINDS
    with pytest.raises(ValueError, match="registered already"):
        base.register(registered()["velocity"])


def test_usage_matches_the_closed_form_of_a_quintic(chula2):
    """Peak speed 15/8 dq/T at mid-time (a sample); the acceleration
    dq/T^2 (60 s - 180 s^2 + 120 s^3) peaks at s = 1/2 -/+ sqrt(3)/6, between samples:
    the check reports its closed form's largest value on the samples s = k / 40."""
    dq, T = np.array([1.0, -0.5, 0.1, 0.8, 0.3]), 1.2
    lim = wide_limits(chula2)
    check = check_trajectory(quintic(chula2, dq, T), lim)
    v_peak = 15 / 8 * np.abs(dq) / T
    a_peak = 10 / np.sqrt(3) * np.abs(dq) / T**2
    assert np.allclose(check.per_item("velocity"), v_peak / lim.velocity, rtol=1e-12)
    s_k = np.arange(PER_INTERVAL + 1) / PER_INTERVAL
    a_grid = np.max(np.abs(60 * s_k - 180 * s_k**2 + 120 * s_k**3)) * np.abs(dq) / T**2
    acc = check.per_item("acceleration")
    assert np.allclose(acc, a_grid / lim.acceleration, rtol=1e-10)
    peak = a_peak / lim.acceleration
    assert np.all(acc < peak) and np.all(acc > 0.99 * peak)
    t_v = check.limit_usage().at_time["velocity"]
    assert np.allclose(t_v, T / 2)
    assert check.per_interval == PER_INTERVAL and check.tolerance == TOLERANCE


def test_every_interval_is_sampled_at_both_ends_by_its_own_piece(chula2):
    """Acceleration 1 on [0, 1], then 3 on [1, 2]: the first interval's right end is
    its own left limit (1), the second's left end 3; each interval has per + 1 samples."""
    n = chula2.n
    c = np.zeros((3, 2, n))
    c[0, 0], c[0, 1] = 0.5, 1.5  # q = a t^2 / 2 on each piece (velocities start at 0)
    q = PPoly(c, [0.0, 1.0, 2.0])
    traj = Trajectory(chula2, q, q.derivative(1), q.derivative(2), scheme="test")
    grid = dense_grid(traj, 4)
    qdd = grid.window(grid.samples.qdd)[:, :, 0]
    assert qdd.shape == (2, 5)
    assert np.allclose(qdd[0], 1.0) and np.allclose(qdd[1], 3.0)
    assert np.allclose(grid.window(grid.samples.t[:, None])[:, :, 0],
                       [[0, 0.25, 0.5, 0.75, 1.0], [1.0, 1.25, 1.5, 1.75, 2.0]])
    jerk = grid.evaluate(traj.qdd_poly.derivative())
    assert jerk.shape == (10, n) and np.allclose(jerk, 0.0)


@pytest.mark.parametrize("excess, passed", [(0.5 * TOLERANCE, True), (2 * TOLERANCE, False)])
def test_the_tolerance_decides(chula2, excess, passed):
    dq, T = np.array([1.0, 0.0, 0.0, 0.0, 0.0]), 1.0
    lim = wide_limits(chula2)
    peak = 15 / 8 * dq[0] / T
    velocity = lim.velocity.copy()
    velocity[0] = peak / (1 + excess)
    check = check_trajectory(quintic(chula2, dq, T), wide_limits(chula2, velocity=velocity))
    assert check.passed is passed
    assert check.worst == pytest.approx(1 + excess, rel=1e-12)
    assert bool(check.over("velocity").any()) != passed
    if not passed:
        assert check.describe().startswith("velocity of q1 at 0.5 s: 1.0020")


class _Stretch:
    """A fake method: a quintic whose duration grows by the factor each tighten asks."""

    def __init__(self, robot, limits, T):
        self.problem, self.limits, self.robot = None, limits, robot
        self.T, self.tightened, self.fail_resolve = T, 0, False
        self.dq = np.array([1.0, 0, 0, 0, 0])

    @property
    def trajectory(self):
        return quintic(self.robot, self.dq, self.T)

    def tighten(self, check):
        self.T *= check.worst
        self.tightened += 1
        return "the duration"

    def resolve(self):
        return not self.fail_resolve


def stuck_notes(method) -> str:
    return " ".join(check_and_resolve(method, 3).notes)


def test_the_loop_tightens_until_the_check_passes(chula2):
    lim = wide_limits(chula2)
    T_fast = 15 / 8 / lim.velocity[0] * 0.9  # 11 % over the velocity limit
    method = _Stretch(chula2, lim, T_fast)
    out = check_and_resolve(method, 3)
    assert out.passed and out.resolves == method.tightened >= 1
    assert out.check.worst <= 1 + TOLERANCE
    assert "met after" in out.notes[-1]
    stuck = _Stretch(chula2, lim, T_fast)
    assert not check_and_resolve(stuck, 0).passed
    stuck.tighten = lambda check: ""  # a method without a bound for what is exceeded
    assert not check_and_resolve(stuck, 3).passed and "no bound" in stuck_notes(stuck)
    del stuck.tighten
    stuck.fail_resolve = True
    failed = check_and_resolve(stuck, 3)
    assert failed.solve_failed and not failed.passed and failed.resolves == 1


def test_a_new_kind_plugs_in(chula2, monkeypatch):
    """A kind registered in the registry is measured by every check, per its items."""

    class Speed(LimitKind):
        name = "tool_speed"
        per_joint = False

        def items(self, ctx):
            return ("tool",)

        def usage(self, samples, ctx, grid=None):
            return np.linalg.norm(samples.qd, axis=1, keepdims=True) / 2.0

    monkeypatch.setitem(base._REGISTRY, "tool_speed", Speed())
    dq, T = np.array([1.0, 0.0, 0.0, 0.0, 0.0]), 1.0
    check = check_trajectory(quintic(chula2, dq, T), wide_limits(chula2))
    assert check.items["tool_speed"] == ("tool",)
    assert check.worst_usage["tool_speed"] == pytest.approx(15 / 8 / 2.0)
