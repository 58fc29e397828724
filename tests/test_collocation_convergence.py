"""Direct collocation: mesh convergence, agreement of the schemes, saturation of the
minimum-time solution, local integration error, the regularisation's effect, and the
comparison with TOPPRA along the straight line.

The meshes of 50, 100 and 200 intervals are solved once per (model, scheme) (module
fixture): Hermite–Simpson on the twin without acceleration limits (the harder case),
the trapezoidal scheme on the reference model, and the 200-interval solve of the other
scheme on each for the comparison of schemes.
"""

from __future__ import annotations

import numpy as np
import pytest
from collocation_cases import Q_GOAL, Q_START, reference_problem

from planner.collocation import solve, verify
from planner.collocation.schemes import get_scheme
from planner.collocation.solution import Solution
from planner.ode import Integration
from planner.problem import CollocationOptions
from planner.retime import straight_line

MESHES = (50, 100, 200)
SWEEPS = {  # model -> scheme of the full mesh sweep
    "chula2_no_accel_limits": "hermite_simpson",
    "chula2": "trapezoidal",
}


@pytest.fixture(scope="module")
def sweep(robots):
    """(model, scheme, N) -> PlanResult of the reference motion, minimum time."""
    out = {}
    for model, scheme in SWEEPS.items():
        for n in MESHES:
            out[model, scheme, n] = solve(reference_problem(robots[model], scheme, n))
        other = "trapezoidal" if scheme == "hermite_simpson" else "hermite_simpson"
        out[model, other, 200] = solve(reference_problem(robots[model], other, 200))
    for key, r in out.items():
        assert r.success, (key, r.message)
    return out


@pytest.mark.parametrize("model", SWEEPS)
def test_refining_the_mesh_converges(sweep, model):
    """The durations at N = 50, 100, 200 differ by less than 0.5 %, and by less from
    100 to 200 than from 50 to 100."""
    scheme = SWEEPS[model]
    d = np.array([sweep[model, scheme, n].duration for n in MESHES])
    assert d.max() / d.min() - 1 < 5e-3, d
    assert abs(d[2] - d[1]) < abs(d[1] - d[0]), d


@pytest.mark.parametrize("model", SWEEPS)
def test_both_schemes_converge_to_the_same_duration(sweep, model):
    hs = sweep[model, "hermite_simpson", 200].duration
    tr = sweep[model, "trapezoidal", 200].duration
    assert abs(hs - tr) / hs < 5e-4, (hs, tr)


@pytest.mark.parametrize("model", SWEEPS)
def test_integration_error_is_small_and_falls_with_the_mesh(sweep, model):
    """From each node, the forward dynamics under the planned efforts reaches the next
    node; the error falls faster than linearly as the mesh is refined (the schemes are
    of order 2 and 4)."""
    scheme = SWEEPS[model]
    err = [sweep[model, scheme, n].verification["max_integration_error"] for n in MESHES]
    vel = [sweep[model, scheme, n].verification["max_integration_error_velocity"]
           for n in MESHES]
    assert err[0] / err[1] > 3 and err[1] / err[2] > 3, err
    assert vel[0] / vel[1] > 2 and vel[1] / vel[2] > 2, vel
    assert err[2] < 1e-5


def test_integration_error_does_not_depend_on_the_integrator(sweep, monkeypatch):
    """The local integration error with the planner's own extrapolation integrator (the
    default) and with scipy's implicit Radau method and its explicit DOP853, at tighter
    tolerances, agree to far below the error itself."""
    r = sweep["chula2_no_accel_limits", "hermite_simpson", 50]
    traj, scheme = r.trajectory, get_scheme("hermite_simpson")
    t = traj.node_times
    t_mid = 0.5 * (t[1:] + t[:-1])
    nodes, mids = traj.evaluate(t), traj.evaluate(t_mid)
    sol = Solution(np.array([traj.duration]), t, t_mid, nodes.q, nodes.qd, nodes.qdd,
                   mids.q, mids.qd, mids.qdd)
    base = verify.integration_error(r.problem.robot, scheme, sol)
    assert base["position"] == pytest.approx(r.verification["max_integration_error"],
                                             rel=1e-6)
    from scipy.integrate import solve_ivp

    for method, rtol, atol in (("Radau", 1e-12, 1e-13), ("DOP853", 1e-12, 1e-13)):
        def scipy_integrate(fun, span, y0, *, rtol=rtol, atol=atol, method=method, **_):
            out = solve_ivp(fun, span, y0, method=method, rtol=rtol, atol=atol)
            return Integration(out.y[:, -1], out.success, out.message, out.nfev,
                               len(out.t) - 1)

        monkeypatch.setattr(verify, "integrate", scipy_integrate)
        other = verify.integration_error(r.problem.robot, scheme, sol)
        for key in ("position", "velocity"):
            assert abs(base[key] - other[key]) < 1e-5 * base[key], (method, key)


@pytest.mark.parametrize("model, scheme, kinds", [
    ("chula2_no_accel_limits", "hermite_simpson", ("effort", "velocity")),
    ("chula2", "trapezoidal", ("effort", "velocity", "acceleration")),
])
def test_minimum_time_saturates_a_limit_almost_everywhere(sweep, model, scheme, kinds):
    """At almost every node some joint is at one of its limits (the twin has no
    acceleration limits, so effort or velocity)."""
    r = sweep[model, scheme, 100]
    traj, lim = r.trajectory, r.problem.limits
    s = traj.evaluate(traj.node_times)
    usage = {
        "effort": np.abs(s.tau) / lim.effort,
        "velocity": np.abs(s.qd) / lim.velocity,
        "acceleration": np.abs(s.qdd) / np.where(np.isfinite(lim.acceleration),
                                                 lim.acceleration, np.inf),
    }
    worst = np.max(np.stack([usage[k] for k in kinds]), axis=(0, 2))
    assert np.mean(worst > 0.99) >= 0.95, np.sort(worst)[:10]


@pytest.mark.parametrize("model", SWEEPS)
def test_shorter_than_toppra_along_the_straight_line(sweep, robots, model):
    """The path is free in the NLP: the optimum beats the time-optimal timing of the
    straight joint line."""
    r = sweep[model, SWEEPS[model], 100]
    base = straight_line(robots[model], Q_START, Q_GOAL, r.problem.limits)
    assert base.success
    assert r.duration < 0.97 * base.trajectory.duration


def test_regularisation_changes_the_optimum_by_less_than_its_tolerance(sweep, robots):
    """The smoothing term (default weight) against a ten times smaller one: the
    durations agree within 0.05 %."""
    model, scheme = "chula2_no_accel_limits", "hermite_simpson"
    default = sweep[model, scheme, 100]
    weight = CollocationOptions().regularization
    assert default.verification["regularization"] == weight > 0
    options = CollocationOptions(scheme=scheme, intervals=100, regularization=weight / 10)
    small = solve(reference_problem(robots[model], scheme, 100, collocation=options))
    assert small.success, small.message
    assert small.verification["regularization"] < default.verification["regularization"]
    assert abs(small.duration - default.duration) / default.duration < 5e-4
