"""The reference problem written for rockit (multiple shooting) and solved by FATROP.

What a user of rockit would write for the Chula 2 reference problem
(``scenarios/reference.yaml``): the time normalised to [0, 1] with the duration ``T`` a
state of zero derivative (FATROP's stage structure has no global variables), the state
``(q, qd, T)``, the acceleration a piecewise-constant control (so RK4 integrates the
double integrator exactly), the position and velocity limits at every node, the
acceleration and effort limits (``rnea`` of the planner's model, the same CasADi
function the planner's NLP uses) at every control interval's start, rest at both ends,
objective ``T``. A straight-line guess over 1 s. No check between the points. Used by
``bench_fatrop.py --rockit`` only; rockit (``rockit-meco``) is not a dependency of the
planner.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np


def rockit_reference(problem, N: int = 100, tol: float = 1e-8):
    """Build the rockit OCP of ``problem`` (joint-space start and goal at rest) and
    return ``(ocp, duration_expr, build_seconds)``; ``ocp.solve()`` solves it. The goal
    is the OCP's parameter ``ocp.goal`` (``ocp.set_value(ocp.goal, q)`` moves it without
    a new structure detection)."""
    from rockit import MultipleShooting, Ocp

    t0 = time.perf_counter()
    robot, lim = problem.robot, problem.limits
    n = robot.n
    q0 = np.asarray(problem.start.positions, float)
    q1 = np.asarray(problem.goal.positions, float)
    ocp = Ocp(t0=0, T=1.0)
    q, v, T = ocp.state(n), ocp.state(n), ocp.state()
    a = ocp.control(n)
    ocp.set_der(q, T * v)
    ocp.set_der(v, T * a)
    ocp.set_der(T, 0)
    ocp.subject_to(ocp.at_t0(q) == q0)
    ocp.subject_to(ocp.at_t0(v) == 0)
    goal = ocp.parameter(n)
    ocp.set_value(goal, q1)
    ocp.goal = goal
    ocp.subject_to(ocp.at_tf(q) == goal)
    ocp.subject_to(ocp.at_tf(v) == 0)
    ocp.subject_to(ca.DM(lim.lower) <= q)
    ocp.subject_to(q <= ca.DM(lim.upper))
    ocp.subject_to(ca.DM(-lim.velocity) <= v)
    ocp.subject_to(v <= ca.DM(lim.velocity))
    acc = np.where(np.isfinite(lim.acceleration), lim.acceleration, 1e3)
    # rows with the control only where a control exists (not at the last node)
    ocp.subject_to(ca.DM(-acc) <= a, include_last=False)
    ocp.subject_to(a <= ca.DM(acc), include_last=False)
    effort = robot.functions.rnea(q, v, a) / ca.DM(lim.effort)
    ocp.subject_to(-1 <= (effort <= 1), include_last=False)
    ocp.subject_to(T >= 0.01)
    ocp.add_objective(ocp.at_tf(T))
    ocp.set_initial(T, 1.0)
    ocp.set_initial(q, ca.vertcat(*[q0[i] + (q1[i] - q0[i]) * ocp.t for i in range(n)]))
    ocp.method(MultipleShooting(N=N, intg="rk"))
    ocp.solver("fatrop", {"expand": True, "structure_detection": "auto",
                          "fatrop.print_level": 0, "fatrop.tol": tol, "print_time": False})
    return ocp, ocp.at_tf(T), time.perf_counter() - t0
