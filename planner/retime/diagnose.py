"""Why no timing follows a path: the joint and the place along the path that fail."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import linprog

from planner.limits import Limits
from planner.retime.coefficients import PathCoefficients, Rows
from planner.retime.path import JointPath
from planner.retime.profile import run_toppra
from planner.robot import Robot

if TYPE_CHECKING:  # annotation only: the method object calls this module
    from planner.retime.method import RetimeSolve


def _unit(robot: Robot, j: int, kind: str) -> str:
    base = "N m" if robot.model.joints[j].is_revolute else "N"
    if kind == "velocity":
        return "rad/s" if robot.model.joints[j].is_revolute else "m/s"
    if kind == "acceleration":
        return "rad/s^2" if robot.model.joints[j].is_revolute else "m/s^2"
    return base


def where(path: JointPath, coef: PathCoefficients, i: int) -> str:
    """'s = 0.4200 (between waypoints 1 and 2, q = [...])' for gridpoint i."""
    s = float(coef.s[i])
    k = path.segment_of(s)
    place = f"waypoint {k + 1}" if np.isclose(s, path.knots[k + 1]) else (
        f"waypoint {k}" if np.isclose(s, path.knots[k]) else
        f"between waypoints {k} and {k + 1}")
    return f"s = {s:.4f} ({place}, q = {np.round(coef.q[i], 4).tolist()})"


def end_speed_failure(robot: Robot, path: JointPath, coef: PathCoefficients, limits: Limits,
                      sd_start: float, sd_end: float) -> str:
    """The requested path speeds at the ends must respect the velocity limits: a
    sentence naming the joint whose velocity would exceed its limit, else ''."""
    for i, sd, name in ((0, sd_start, "start"), (-1, sd_end, "end")):
        qd = np.abs(coef.qs[i]) * sd
        j = int(np.argmax(qd / limits.velocity))
        if qd[j] > limits.velocity[j]:
            return (
                f"the {name} path speed {sd:.6g} 1/s moves joint {robot.joint_names[j]} at "
                f"{qd[j]:.6g} {_unit(robot, j, 'velocity')}, above its velocity limit "
                f"{limits.velocity[j]:.6g} at {where(path, coef, i)}")
    return ""


def hold_failure(robot: Robot, path: JointPath, coef: PathCoefficients,
                 limits: Limits) -> str:
    """A sentence for the first gridpoint where holding the arm still needs more effort
    than a joint's limit (``|g_j(q(s))| > effort_j``), or ''."""
    ratio = np.abs(coef.c) / limits.effort
    bad = np.argwhere(ratio > 1.0)
    if bad.size == 0:
        return ""
    i = int(bad[0, 0])
    j = int(np.argmax(ratio[i]))
    last = int(bad[-1, 0])
    span = "" if last == i else f" (and on to s = {coef.s[last]:.4f})"
    return (f"holding the arm against gravity at {where(path, coef, i)}{span} needs "
            f"{abs(coef.c[i, j]):.4g} {_unit(robot, j, 'effort')} at joint "
            f"{robot.joint_names[j]}, above its effort limit {limits.effort[j]:.4g} "
            f"{_unit(robot, j, 'effort')}")


def creep_failure(robot: Robot, path: JointPath, coef: PathCoefficients, rows: Rows) -> str:
    """A sentence for the first gridpoint where no path acceleration meets the rows even
    at zero speed (``a u + c <= g`` has no solution u), naming the rows that clash, or
    ''."""
    room = rows.g - rows.c  # (N+1, m): a u <= room
    eps = 1e-12 * np.maximum(np.abs(rows.a).max(axis=1, keepdims=True), 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = room / rows.a
    upper = np.where(rows.a > eps, bound, np.inf)
    lower = np.where(rows.a < -eps, bound, -np.inf)
    flat = (np.abs(rows.a) <= eps) & (room < 0)
    bad = np.flatnonzero((lower.max(axis=1) > upper.min(axis=1)) | flat.any(axis=1))
    if bad.size == 0:
        return ""
    i = int(bad[0])
    if flat[i].any():
        clash = [int(np.argmax(flat[i]))]
    else:
        clash = sorted({int(np.argmin(upper[i])), int(np.argmax(lower[i]))})
    names = sorted({f"the {rows.labels[k][1]} limit of {robot.joint_names[rows.labels[k][0]]}"
                    for k in clash})
    return (f"even at the lowest path speed, no path acceleration at {where(path, coef, i)} "
            f"keeps within {' and '.join(names)}")


def _stage_feasible(rows: Rows, s: np.ndarray, i: int, k_next, keep: np.ndarray) -> bool:
    """Is there (u, x) at stage i meeting the kept rows at gridpoints i and i+1, the
    velocity bound, and x + 2 ds u in ``k_next``?"""
    ds = s[i + 1] - s[i]
    A = [np.column_stack([rows.a[i], rows.b[i]])[keep],
         np.column_stack([rows.a[i + 1] + 2 * ds * rows.b[i + 1], rows.b[i + 1]])[keep]]
    rhs = [(rows.g - rows.c[i])[keep], (rows.g - rows.c[i + 1])[keep]]
    lo, hi = k_next
    A += [np.array([[2 * ds, 1.0], [-2 * ds, -1.0]])]
    rhs += [np.array([hi, -lo])]
    res = linprog(np.zeros(2), A_ub=np.vstack(A), b_ub=np.concatenate(rhs),
                  bounds=[(None, None), (0.0, rows.x_max[i])], method="highs")
    return res.status == 0


def _binding(robot: Robot, path: JointPath, coef: PathCoefficients, rows: Rows,
             velocity: np.ndarray) -> str:
    """'bound by ...': the limits that are active on the rest-to-rest timing of the path
    (what caps its speed), or ''."""
    profile = run_toppra(path, coef.s, rows, 0.0, 0.0)
    if not profile.ok:
        return ""
    x = profile.x
    u = np.diff(x) / (2 * np.diff(coef.s))
    value = rows.a[:-1] * u[:, None] + rows.b[:-1] * x[:-1, None] + rows.c[:-1]
    active = np.max(value / rows.g, axis=0) >= 1 - 1e-6
    found = {(rows.labels[k][1], rows.labels[k][0]) for k in np.flatnonzero(active)}
    at_vmax = x >= rows.x_max * (1 - 1e-6)
    if np.any(at_vmax):
        ratio = np.abs(coef.qs[at_vmax]) / velocity
        found |= {("velocity", int(j)) for j in np.argmax(ratio, axis=1)}
    order = {"velocity": 0, "acceleration": 1, "effort": 2}
    names = [f"the {kind} limit of {robot.joint_names[j]}"
             for kind, j in sorted(found, key=lambda f: (order[f[0]], f[1]))]
    return "bound by " + ", ".join(names) if names else ""


def explain(solve: RetimeSolve, rows: Rows, margins: bool) -> str:
    """Why the last TOPPRA solve of ``solve`` (on ``rows``) failed, in words (see the
    module docstring); ``margins``: whether its limits were tightened."""
    robot, path, coef, limits = solve.robot, solve.path, solve.coefficients, solve.limits
    profile, sd_start, sd_end = solve.profile, solve.sd_start, solve.sd_end
    prefix = "no timing of the path respects the limits"
    if margins:
        prefix += (" once the margins that keep the limits between gridpoints are applied "
                   "(more gridpoints may help)")
    hold = hold_failure(robot, path, coef, limits) or creep_failure(robot, path, coef, rows)
    if hold:
        return f"{prefix}: {hold}"
    K = profile.controllable
    if K is None:
        return f"{prefix}: TOPPRA failed ({profile.code})"
    empty = np.flatnonzero(np.isnan(K).any(axis=1))
    if empty.size == 0:
        x0 = sd_start**2
        if x0 > K[0, 1] or x0 < K[0, 0]:
            lo, hi = np.sqrt(np.maximum(K[0], 0.0))
            bound = _binding(robot, path, coef, rows, limits.velocity)
            return (
                f"{prefix}: from the start path speed {sd_start:.6g} 1/s the end path speed "
                f"{sd_end:.6g} 1/s cannot be met{f' ({bound})' if bound else ''}; the path "
                f"can be followed from start speeds between {lo:.6g} and {hi:.6g} 1/s only")
        return f"{prefix}: TOPPRA's forward pass failed ({profile.code})"
    i = int(empty[-1])
    k_next = K[i + 1] if i + 1 < len(K) else (0.0, 0.0)
    culprits = []
    for j in range(robot.n):
        for kind in ("effort", "acceleration"):
            keep = np.array([lab[:2] != (j, kind) for lab in rows.labels])
            if not keep.all() and _stage_feasible(rows, coef.s, i, k_next, keep):
                culprits.append(f"the {kind} limit of {robot.joint_names[j]}")
    what = " or ".join(culprits) if culprits else "the limits of several joints together"
    return (
        f"{prefix}: at {where(path, coef, i)} {what} cannot be met at any path speed from "
        "which the rest of the path can be followed")
