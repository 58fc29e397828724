"""Direct collocation: the same checks over both schemes and every objective, with
IPOPT, and with FATROP where it is offered (the trapezoidal scheme).

Each (solver, scheme, objective) case of the reference motion is solved once (module
fixture) on a small mesh; the checks use independent references (Pinocchio's inverse dynamics and
kinematics, finite differences, the problem's own numbers).
"""

from __future__ import annotations

import numpy as np
import pytest
from collocation_cases import (
    OBJECTIVES,
    Q_GOAL,
    Q_START,
    SCHEMES,
    PinocchioOracle,
    dense_usage,
    reference_problem,
)

from planner.collocation import build_nlp, solve, structure_of
from planner.problem import CollocationOptions, JointTarget, Problem
from planner.result import Status

# FATROP is offered for the trapezoidal scheme only (planner.collocation.fatrop)
SOLVER_SCHEMES = [("ipopt", s) for s in SCHEMES] + [("fatrop", "trapezoidal")]
CASES = [(v, s, o) for v, s in SOLVER_SCHEMES for o in OBJECTIVES]
N = 30


@pytest.fixture(scope="module")
def oracle(chula2):
    return PinocchioOracle(chula2)


@pytest.fixture(scope="module")
def plans(chula2):
    """(solver, scheme, objective) -> PlanResult on the reference motion."""
    return {(v, s, o): solve(reference_problem(
        chula2, s, N, o, collocation=CollocationOptions(scheme=s, intervals=N, solver=v,
                                                        accuracy=1.0)))
        for v, s, o in CASES}


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_solves_and_reports(plans, solver, scheme, objective):
    r = plans[solver, scheme, objective]
    assert r.success, r.message
    assert r.status == Status.SOLVED
    assert r.method == "collocation" and r.scheme == scheme and r.intervals == N
    assert r.iterations > 0 and r.solve_time > 0
    if solver == "ipopt":
        assert r.solver_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        assert "EXIT: Optimal Solution Found" in r.log
    else:  # FATROP's printout, captured
        assert r.solver_status == "FATROP 0 (success)"
        assert "iter    objective   inf_pr" in r.log
        assert f"{r.iterations} FATROP iterations" in r.message
    for key in ("max_defect", "max_integration_error", "worst_limit_usage"):
        assert np.isfinite(r.verification[key])
    assert r.limit_usage.samples_per_interval >= 20


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_boundary_conditions_are_met(plans, solver, scheme, objective):
    """Exactly at the start; at the goal to within the solver's tolerance on the
    collocation equations (the interpolant runs from each interval's first node)."""
    traj = plans[solver, scheme, objective].trajectory
    start, end = traj.evaluate([0.0]), traj.evaluate([traj.duration])
    assert np.allclose(start.q[0], Q_START, atol=1e-12)
    assert np.allclose(start.qd[0], 0.0, atol=1e-12)
    assert np.allclose(end.q[0], Q_GOAL, atol=1e-8)
    assert np.allclose(end.qd[0], 0.0, atol=1e-7)


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_limits_hold_on_the_dense_grid(plans, solver, chula2, oracle, scheme, objective):
    r = plans[solver, scheme, objective]
    usage = dense_usage(r.trajectory, r.problem.limits, oracle,
                        per_interval=r.limit_usage.samples_per_interval)
    for kind, value in usage.items():
        assert value <= 1.001, (kind, value)
    # the reported usage agrees with this independent recomputation
    assert r.limit_usage.worst == pytest.approx(max(usage.values()), rel=1e-6)


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_sample_efforts_are_the_inverse_dynamics_of_the_samples(plans, solver, oracle, scheme,
                                                                 objective):
    traj = plans[solver, scheme, objective].trajectory
    s = traj.sample_uniform(250.0)
    tau = oracle.rnea(s.q, s.qd, s.qdd)
    assert np.allclose(s.tau, tau, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_velocities_and_accelerations_are_derivatives_of_positions(plans, solver, scheme,
                                                                   objective):
    """Inside each interval by central differences; across the nodes, positions and
    velocities are continuous (to within the solver's tolerance) and so are the
    accelerations (shared node values)."""
    traj = plans[solver, scheme, objective].trajectory
    nodes = traj.node_times
    h = np.diff(nodes)
    t = np.concatenate([nodes[:-1] + f * h for f in (0.3, 0.5, 0.8)])
    dt = 1e-5 * h.min()
    fd_q = (traj.q_poly(t + dt) - traj.q_poly(t - dt)) / (2 * dt)
    fd_v = (traj.qd_poly(t + dt) - traj.qd_poly(t - dt)) / (2 * dt)
    assert np.allclose(fd_q, traj.qd_poly(t), rtol=1e-6, atol=1e-6)
    assert np.allclose(fd_v, traj.qdd_poly(t), rtol=1e-5, atol=1e-4)
    inner, eps = nodes[1:-1], 1e-12
    for poly, tol in ((traj.q_poly, 1e-8), (traj.qd_poly, 1e-6), (traj.qdd_poly, 1e-6)):
        assert np.allclose(poly(inner - eps), poly(inner + eps), atol=tol)


@pytest.mark.parametrize("solver, scheme, objective", CASES)
def test_collocation_defects_vanish(plans, solver, scheme, objective):
    v = plans[solver, scheme, objective].verification
    assert v["max_defect"] < 1e-6
    assert v["max_integration_error"] < 1e-2  # coarse mesh: a loose but real bound


@pytest.mark.parametrize("solver, scheme", SOLVER_SCHEMES)
def test_fixed_duration_is_kept(plans, solver, scheme):
    assert plans[solver, scheme, "minimum_torque"].duration == pytest.approx(
        OBJECTIVES["minimum_torque"][1], abs=1e-9)


@pytest.mark.parametrize("solver, scheme", SOLVER_SCHEMES)
def test_objective_values(plans, solver, oracle, scheme):
    """Minimum time reports its duration; minimum torque the integral of
    sum (tau/effort)^2, close to a fine trapezoidal sum over the trajectory."""
    r = plans[solver, scheme, "minimum_time"]
    assert r.objective == pytest.approx(r.duration)
    r = plans[solver, scheme, "minimum_torque"]
    t = np.linspace(0.0, r.duration, 4001)
    s = r.trajectory.evaluate(t)
    load = np.sum((oracle.rnea(s.q, s.qd, s.qdd) / r.problem.limits.effort) ** 2, axis=1)
    integral = float(np.sum((load[1:] + load[:-1]) / 2 * np.diff(t)))
    assert r.objective == pytest.approx(integral, rel=2e-3)


@pytest.mark.parametrize("solver, scheme", SOLVER_SCHEMES)
def test_weighted_lies_between_the_pure_objectives(plans, solver, scheme):
    """Adding a torque cost slows the motion: the weighted duration is longer than the
    minimum time."""
    t_min = plans[solver, scheme, "minimum_time"].duration
    assert plans[solver, scheme, "weighted"].duration > t_min * (1 + 1e-4)


def test_structure_is_built_once_and_reused(chula2, plans):
    problem = reference_problem(chula2, "hermite_simpson", N)
    structure = structure_of(problem)
    assert build_nlp(structure) is build_nlp(structure)
    other_goal = Problem(chula2, JointTarget(Q_START), JointTarget(0.8 * Q_GOAL),
                         collocation=problem.collocation)
    assert structure_of(other_goal) == structure
    r = solve(other_goal)
    assert r.success and r.build_time == 0.0
    assert np.allclose(r.trajectory.evaluate([r.duration]).q[0], 0.8 * Q_GOAL, atol=1e-9)


def test_progress_reports_every_iteration(chula2):
    seen = []
    r = solve(reference_problem(chula2, "trapezoidal", 20), progress=seen.append)
    assert r.success
    assert len(seen) >= r.iterations
    assert {"iteration", "objective", "inf_pr", "inf_du", "elapsed"} <= set(seen[0])
    its = [d["iteration"] for d in seen]
    assert its[:3] == [0, 1, 2]
    assert seen[-1]["inf_pr"] < 1e-5
    # the objective in seconds: the duration plus the small smoothing term
    assert seen[-1]["objective"] == pytest.approx(r.duration, rel=1e-2)


def test_a_progress_callable_returning_true_stops_ipopt_as_an_iteration_limit(chula2):
    """A cap on iterations (the avoidance's further ways around use one) is a failed
    result with status iteration_limit, not an interruption of the whole plan."""
    from planner.collocation.method import CollocationSolve

    r = CollocationSolve(reference_problem(chula2, "trapezoidal", 20),
                         progress=lambda info: info["iteration"] >= 3).run()
    assert not r.success
    assert r.status == Status.ITERATION_LIMIT and r.solver_status == "User_Requested_Stop"
    assert r.iterations == 3


def test_a_given_trajectory_is_used_as_the_guess(chula2, plans):
    first = plans["ipopt", "trapezoidal", "minimum_time"]
    again = solve(first.problem, guess=first.trajectory)
    assert again.success
    assert again.duration == pytest.approx(first.duration, rel=1e-5)
    assert any("given trajectory" in n for n in again.notes)
