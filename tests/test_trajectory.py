"""The trajectory value object: interpolation, sampling times, limit usage."""

from __future__ import annotations

import numpy as np
import pytest

from planner.io import load_robot
from planner.limits import Limits
from planner.trajectory import Trajectory, compute_limit_usage


@pytest.fixture(scope="module")
def robot():
    return load_robot("models/chula2.yaml")


def quintic_knots(rng, n, K, T):
    t = np.sort(np.concatenate([[0.0, T], rng.uniform(0, T, K - 1)]))
    return t, rng.normal(size=(K + 1, n)), rng.normal(size=(K + 1, n)), rng.normal(size=(K + 1, n))


def test_quintic_reproduces_a_quintic_polynomial_exactly(robot):
    """Knot data taken from one global quintic must give back that quintic everywhere."""
    rng = np.random.default_rng(1)
    coeffs = rng.normal(size=(6, robot.n))
    powers = np.arange(6)

    def p(t, k=0):
        t = np.atleast_1d(t)[:, None, None]
        c = coeffs[None]
        if k == 0:
            return (c * t ** powers[None, :, None]).sum(1)
        if k == 1:
            return (c[:, 1:] * powers[1:, None] * t ** (powers[1:, None] - 1)).sum(1)
        return (c[:, 2:] * (powers[2:] * (powers[2:] - 1))[:, None]
                * t ** (powers[2:, None] - 2)).sum(1)

    t = np.array([0.0, 0.3, 0.35, 1.1, 2.0])
    traj = Trajectory.from_quintic(robot, t, p(t), p(t, 1), p(t, 2))
    tt = np.linspace(0, 2, 97)
    s = traj.evaluate(tt)
    assert np.allclose(s.q, p(tt), atol=1e-10)
    assert np.allclose(s.qd, p(tt, 1), atol=1e-9)
    assert np.allclose(s.qdd, p(tt, 2), atol=1e-8)


def test_quintic_is_c2_at_knots_and_matches_knot_data(robot):
    rng = np.random.default_rng(2)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 6, 1.7)
    traj = Trajectory.from_quintic(robot, t, q, qd, qdd)
    inner = t[1:-1]
    for poly, ref in ((traj.q_poly, q), (traj.qd_poly, qd), (traj.qdd_poly, qdd)):
        left, right = poly(inner - 1e-12), poly(inner + 1e-12)
        assert np.allclose(left, right, atol=1e-6)
        assert np.allclose(poly(t), ref, atol=1e-9)


def test_sample_uniform_times_follow_the_contract(robot):
    rng = np.random.default_rng(3)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 4, 0.6234)
    traj = Trajectory.from_quintic(robot, t, q, qd, qdd)
    s = traj.sample_uniform(100)
    assert s.t[0] == 0.0
    assert s.t[-1] == pytest.approx(0.6234, abs=0)
    assert np.allclose(np.diff(s.t[:-1]), 0.01)
    assert 0 < s.t[-1] - s.t[-2] <= 0.01 + 1e-12
    assert len(s.t) == 64  # 0.00 .. 0.62 and 0.6234


def test_sample_uniform_exact_multiple_has_no_duplicate_last_row(robot):
    rng = np.random.default_rng(4)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 3, 0.5)
    s = Trajectory.from_quintic(robot, t, q, qd, qdd).sample_uniform(100)
    assert len(s.t) == 51 and s.t[-1] == 0.5 and np.all(np.diff(s.t) > 1e-6)


def test_effort_is_rnea_of_the_samples(robot):
    rng = np.random.default_rng(5)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 3, 1.0)
    s = Trajectory.from_quintic(robot, t, q, qd, qdd).evaluate([0.1, 0.55, 0.9])
    for k in range(3):
        assert np.allclose(s.tau[k], robot.rnea(s.q[k], s.qd[k], s.qdd[k]), atol=1e-12)


def test_limit_usage_fractions(robot):
    limits = Limits.from_model(robot.model)
    t = np.array([0.0, 1.0])
    q = np.vstack([limits.lower, 0.5 * (limits.lower + limits.upper)])
    s = Trajectory.from_quintic(robot, t, q, np.zeros((2, 5)), np.zeros((2, 5))).evaluate(t)
    usage = compute_limit_usage(s, limits, 1)
    assert np.allclose(usage.usage["position"], 1.0)
    assert np.allclose(usage.usage["velocity"], 0.0)
    expected_effort = np.abs(s.tau).max(axis=0) / limits.effort
    assert np.allclose(usage.usage["effort"], expected_effort)
    assert usage.worst == pytest.approx(max(1.0, expected_effort.max()))


def test_no_acceleration_bound_counts_as_zero_usage(robot):
    limits = Limits.from_model(robot.model)
    limits = Limits(limits.lower, limits.upper, limits.velocity,
                    np.full(5, np.inf), limits.effort)
    rng = np.random.default_rng(6)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 2, 1.0)
    usage = Trajectory.from_quintic(robot, t, q * 0.1, qd, qdd).limit_usage(limits, 10)
    assert np.all(usage.usage["acceleration"] == 0.0)


def test_effort_integral_of_a_held_pose_is_the_gravity_load_times_the_duration(robot):
    """At rest the efforts are the gravity torques, constant: the integral is closed form."""
    q = np.array([0.4, -0.3, -0.1, 0.6, 0.9])
    t = np.array([0.0, 0.4, 1.3])
    traj = Trajectory.from_quintic(robot, t, np.tile(q, (3, 1)), np.zeros((3, 5)),
                                   np.zeros((3, 5)))
    effort = robot.model.effort_limits()
    expected = 1.3 * np.sum((robot.gravity(q) / effort) ** 2)
    assert traj.effort_integral(effort) == pytest.approx(expected, rel=1e-12)


def test_effort_integral_converges_with_the_quadrature(robot):
    rng = np.random.default_rng(7)
    t, q, qd, qdd = quintic_knots(rng, robot.n, 4, 1.0)
    traj = Trajectory.from_quintic(robot, t, 0.2 * q, qd, qdd)
    effort = robot.model.effort_limits()
    fine = traj.effort_integral(effort, points_per_interval=40)
    # an independent composite trapezoid rule on a very fine grid
    tt = np.linspace(0, 1.0, 200001)
    tau = traj.evaluate(tt).tau / effort
    trapezoid = np.trapezoid(np.sum(tau**2, axis=1), tt)
    assert fine == pytest.approx(trapezoid, rel=1e-8)
    assert traj.effort_integral(effort) == pytest.approx(fine, rel=1e-6)


@pytest.mark.parametrize("scheme", ["hermite_simpson", "trapezoidal"])
def test_minimum_torque_objective_is_the_effort_integral_of_its_trajectory(scheme):
    """The NLP's quadrature of its collocation efforts and this quadrature of the exported
    interpolant's efforts measure the same integral."""
    import planner
    from planner.io.scenario import with_options

    problem = with_options(planner.load_scenario("scenarios/minimum_torque.yaml"),
                           intervals=30, scheme=scheme)
    result = planner.plan(problem)
    assert result.success, result.message
    measured = result.trajectory.effort_integral(problem.limits.effort)
    assert measured == pytest.approx(result.objective, rel=1e-3)
