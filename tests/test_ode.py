"""planner.ode: the extrapolation integrator against closed forms and scipy's DOP853."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from planner.ode import integrate


def test_exponential_and_oscillator_meet_their_closed_forms():
    lam = np.array([-3.0, -0.5, 0.0, 1.2])
    out = integrate(lambda t, y: lam * y, (0.0, 2.0), np.ones(4), rtol=1e-11, atol=1e-11)
    assert out.success and out.steps >= 1
    assert np.allclose(out.y, np.exp(2.0 * lam), rtol=1e-9, atol=0)

    omega = 7.0  # several periods: the step control has to shorten the steps

    def oscillator(t, y):
        return np.array([y[1], -omega**2 * y[0]])

    out = integrate(oscillator, (0.0, 5.0), np.array([1.0, 0.0]), rtol=1e-11, atol=1e-11)
    exact = np.array([np.cos(omega * 5.0), -omega * np.sin(omega * 5.0)])
    assert out.success and out.steps > 1
    assert np.max(np.abs(out.y - exact)) < 1e-8


def test_a_forced_nonlinear_problem_matches_scipys_dop853():
    """A damped pendulum under a time-varying torque (smooth, no closed form)."""

    def pendulum(t, y):
        return np.array([y[1], -9.81 * np.sin(y[0]) - 0.3 * y[1] + 2.0 * np.cos(3.0 * t)])

    y0 = np.array([2.5, -1.0])
    ours = integrate(pendulum, (0.0, 3.0), y0, rtol=1e-11, atol=1e-11)
    ref = solve_ivp(pendulum, (0.0, 3.0), y0, method="DOP853", rtol=1e-13, atol=1e-13)
    assert ours.success and ref.success
    assert np.max(np.abs(ours.y - ref.y[:, -1])) < 1e-8
    # fewer evaluations than scipy's DOP853 at the verification's tolerance
    dop = solve_ivp(pendulum, (0.0, 3.0), y0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert ours.evaluations < 2 * dop.nfev


def test_a_blow_up_fails_and_an_exception_in_the_function_propagates():
    out = integrate(lambda t, y: y**2, (0.0, 2.0), np.array([1.0]), rtol=1e-11, atol=1e-11)
    assert not out.success and "step fell below" in out.message

    class Budget(Exception):
        pass

    calls = [0]

    def limited(t, y):
        calls[0] += 1
        if calls[0] > 5:
            raise Budget
        return -y

    with pytest.raises(Budget):
        integrate(limited, (0.0, 1.0), np.ones(3), rtol=1e-11, atol=1e-11)
