"""The seven-segment closed form against Ruckig and against the integral of its own jerk."""

from __future__ import annotations

import numpy as np
import pytest

from planner.profiles import seven_segment

ruckig = pytest.importorskip("ruckig")


def ruckig_duration(D: float, V: float, A: float, J: float) -> float:
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [D]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
    traj = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(inp, traj)
    assert result in (ruckig.Result.Working, ruckig.Result.Finished)
    return traj.duration


def random_cases(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        D = rng.choice([-1, 1]) * 10 ** rng.uniform(-3, 1)
        V, A, J = 10 ** rng.uniform(-1, 1, 3) * np.array([1.0, 5.0, 50.0])
        yield float(D), float(V), float(A), float(J)


def case_kind(p) -> tuple[bool, bool]:
    """(velocity limit reached, acceleration limit reached)."""
    return bool(p.durations[3] > 0), bool(p.durations[1] > 0)


def test_durations_match_ruckig_on_random_cases():
    kinds = set()
    for D, V, A, J in random_cases(300, seed=13):
        p = seven_segment(D, V, A, J)
        kinds.add(case_kind(p))
        assert p.duration == pytest.approx(ruckig_duration(D, V, A, J), rel=1e-9), (D, V, A, J)
    assert kinds == {(True, True), (True, False), (False, True), (False, False)}


@pytest.mark.parametrize("D, V, A, J, kind", [
    (10.0, 1.0, 2.0, 10.0, (True, True)),     # both limits reached
    (10.0, 1.0, 2.0, 1.0, (True, False)),     # A not reached: V J < A^2
    (1.0, 10.0, 2.0, 10.0, (False, True)),    # V not reached
    (0.01, 10.0, 2.0, 10.0, (False, False)),  # neither
])
def test_each_degenerate_case(D, V, A, J, kind):
    p = seven_segment(D, V, A, J)
    assert case_kind(p) == kind
    assert p.duration == pytest.approx(ruckig_duration(D, V, A, J), rel=1e-9)
    _, v, a, _ = p.evaluate(np.linspace(0, p.duration, 20001))
    assert np.max(np.abs(v)) <= V * (1 + 1e-12)
    assert np.max(np.abs(a)) <= A * (1 + 1e-12)
    assert kind[0] == bool(np.isclose(np.max(np.abs(v)), V, rtol=1e-9))
    assert kind[1] == bool(np.isclose(np.max(np.abs(a)), A, rtol=1e-9))


def test_profile_is_the_integral_of_its_jerk():
    """Integrate the piecewise-constant jerk numerically (fine trapezoid, three times) and
    compare with the evaluated position, velocity and acceleration."""
    for D, V, A, J in random_cases(20, seed=5):
        p = seven_segment(D, V, A, J, start=0.3)
        t = np.linspace(0.0, p.duration, 200001)
        pos, vel, acc, jerk = p.evaluate(t)
        assert np.all(np.abs(jerk) <= J * (1 + 1e-12))

        dt = np.diff(t)
        def integrate(y, y0, dt=dt):
            return y0 + np.concatenate([[0.0], np.cumsum((y[1:] + y[:-1]) / 2 * dt)])

        a_int = integrate(jerk, 0.0)
        v_int = integrate(a_int, 0.0)
        x_int = integrate(v_int, 0.3)
        # the trapezoid errs by at most |jump| h / 2 at each of the 8 jerk steps (end included)
        h = t[1] - t[0]
        assert np.max(np.abs(a_int - acc)) <= 8 * J * h
        assert np.max(np.abs(v_int - vel)) <= 8 * J * h * p.duration
        assert np.max(np.abs(x_int - pos)) <= 8 * J * h * p.duration ** 2
        assert pos[-1] == pytest.approx(0.3 + D, abs=1e-12 * max(1, abs(D)))
        # the state just before the end, from the phase integration, is rest at the goal
        end = p._phase_starts()[-1]
        assert end[0] == pytest.approx(0.3 + D, rel=1e-10, abs=1e-12)
        assert abs(end[1]) <= 1e-10 * V and abs(end[2]) <= 1e-10 * A


def test_zero_distance_and_bad_bounds():
    assert seven_segment(0.0, 1, 1, 1).duration == 0.0
    with pytest.raises(ValueError, match="jerk"):
        seven_segment(1.0, 1, 1, 0.0)
    with pytest.raises(ValueError, match="velocity"):
        seven_segment(1.0, np.inf, 1, 1)
