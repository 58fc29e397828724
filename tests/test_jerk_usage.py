"""Effort rate against finite differences of Pinocchio's inverse dynamics, and the jerk
usage on dense samples."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import PPoly

from planner.jerk.usage import (
    JerkSamples,
    dense_jerk_samples,
    effort_rate_batch,
    effort_rate_function,
    jerk_usage,
)
from planner.pinocchio_model import to_pinocchio


def random_motion(n: int, seed: int):
    """A random polynomial motion of degree 5 per joint, with its exact derivatives."""
    rng = np.random.default_rng(seed)
    coef = rng.normal(scale=0.5, size=(6, n))  # ascending powers

    def deriv(t, order):
        out = np.zeros((len(t), n))
        for m in range(order, 6):
            fac = np.prod(np.arange(m - order + 1, m + 1))
            out += fac * coef[m] * t[:, None] ** (m - order)
        return out

    return deriv


def pinocchio_effort_rate(pm, data, motion, t: np.ndarray, h: float = 1e-5) -> np.ndarray:
    """d/dt of Pinocchio's rnea along ``motion`` at times ``t``, by central differences,
    shape (len(t), n)."""
    def tau(tt):
        Q, QD, QDD = (motion(np.array([tt]), k)[0] for k in range(3))
        return pin.rnea(pm, data, Q, QD, QDD)

    return np.array([(tau(tk + h) - tau(tk - h)) / (2 * h) for tk in t])


@pytest.mark.parametrize("name", ["chula2", "puma560"])

def test_effort_rate_matches_pinocchio_finite_differences(robots, name):
    robot = robots[name]
    if any(j.coulomb or j.viscous for j in robot.model.joints):
        pytest.skip("Pinocchio's rnea has no friction")
    pm, _ = to_pinocchio(robot.model)
    data = pm.createData()
    motion = random_motion(robot.n, seed=3)
    t = np.linspace(0.1, 0.9, 9)
    q, qd, qdd, qddd = (motion(t, k) for k in range(4))
    ours = effort_rate_batch(robot, q, qd, qdd, qddd)
    fd = pinocchio_effort_rate(pm, data, motion, t)
    scale = np.max(np.abs(fd), axis=0) + 1.0
    assert np.max(np.abs(ours - fd) / scale) <= 1e-6
    # the function is built once per robot
    assert effort_rate_function(robot) is effort_rate_function(robot)


def test_dense_jerk_samples_take_both_sides_of_a_jerk_step(chula2):
    # q(t) = t^3 on [0, 1], then a different cubic continuing with C2 continuity
    c1 = np.array([[1.0], [0.0], [0.0], [0.0]])
    c2 = np.array([[-2.0], [3.0], [3.0], [1.0]])  # at t=1: q=1, qd=3, qdd=6; jerk -12
    poly = PPoly(np.stack([c1, c2], axis=1), np.array([0.0, 1.0, 2.0]))
    samples = dense_jerk_samples(poly, per_interval=4)
    jerk = samples.qddd[:, 0]
    at_one = np.isclose(samples.t, 1.0)
    assert sorted(jerk[at_one].tolist()) == [-12.0, 6.0]
    # the jerk is the exact derivative: compare with a central difference of qdd
    qdd = poly.derivative(2)
    t = samples.t[(samples.t > 0.01) & (samples.t < 0.99)]
    fd = (qdd(t + 1e-6) - qdd(t - 1e-6)) / 2e-6
    np.testing.assert_allclose(fd[:, 0], 6.0, rtol=1e-6)


def test_usage_fractions_and_times(chula2):
    n = chula2.n
    t = np.array([0.0, 0.5, 1.0])
    zeros = np.zeros((3, n))
    qddd = np.zeros((3, n))
    qddd[1, 0] = -250.0
    qddd[2, 1] = 400.0
    samples = JerkSamples(t, zeros, zeros, zeros, qddd)
    bounds = np.array([500.0, 800.0, np.inf, 2000.0, 2000.0])
    usage = jerk_usage(samples, chula2, bounds)
    np.testing.assert_allclose(usage.usage["jerk"], [0.5, 0.5, 0.0, 0.0, 0.0])
    assert usage.at_time["jerk"][0] == 0.5 and usage.at_time["jerk"][1] == 1.0
    assert "effort_rate" not in usage.usage
    # at rest with a jerk, the effort rate is M(q) qddd (+ armature): exact
    rate = jerk_usage(samples, chula2, bounds, effort_rate=np.ones(n))
    M = chula2.mass_matrix(zeros[0])
    expected = np.max(np.abs(qddd @ M.T), axis=0)
    np.testing.assert_allclose(rate.peak["effort_rate"], expected, rtol=1e-12, atol=1e-12)


def test_effort_rate_with_friction_and_armature(chula2):
    """Viscous friction adds ``viscous qdd``, armature ``armature qddd``, the smooth
    Coulomb friction ``c tanh(qd / w)`` adds ``c / w (1 - tanh²(qd / w)) qdd``: against
    Pinocchio's rnea (armature included) by central differences, plus the closed-form
    friction terms."""
    from dataclasses import replace

    from planner.robot import Robot

    joints = [replace(j, viscous=0.3 + 0.1 * i, coulomb=0.2 + 0.05 * i,
                      armature=0.02 * (i + 1)) for i, j in enumerate(chula2.model.joints)]
    model = replace(chula2.model, joints=tuple(joints))
    robot = Robot(model)
    pm, _ = to_pinocchio(model)
    data = pm.createData()
    motion = random_motion(robot.n, seed=11)
    t = np.linspace(0.2, 0.8, 7)
    q, qd, qdd, qddd = (motion(t, k) for k in range(4))
    assert np.all(np.abs(qd) > 1e-3)  # away from the Coulomb steps
    ours = effort_rate_batch(robot, q, qd, qdd, qddd)
    fd = pinocchio_effort_rate(pm, data, motion, t)
    fd += np.array([j.viscous for j in joints]) * qdd
    c, w = np.array([j.coulomb for j in joints]), np.array([j.coulomb_width for j in joints])
    fd += c / w * (1.0 - np.tanh(qd / w) ** 2) * qdd
    scale = np.max(np.abs(fd), axis=0) + 1.0
    assert np.max(np.abs(ours - fd) / scale) <= 1e-6


def test_public_names_resolve_and_are_sorted():
    import planner.jerk
    import planner.profiles

    for module in (planner.jerk, planner.profiles):
        assert list(module.__all__) == sorted(module.__all__)
        for name in module.__all__:
            assert getattr(module, name) is not None
