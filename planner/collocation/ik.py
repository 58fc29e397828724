"""Inverse kinematics for the initial guess only.

A tool target is a constraint of the main NLP; to start that NLP near a solution, the
guess needs joint positions that put the tool there. :func:`solve_ik` finds the joint
positions closest to a reference configuration (in scaled joint distance) that reach a
tool position (and axis) within the joint ranges, with a small IPOPT problem built once
per model, from a few deterministic starting points.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner import caches, interrupts
from planner.collocation.bounds import axis_frame
from planner.collocation.ipopt import native_output_captured
from planner.dynamics import tool_transform_expr
from planner.model import RobotModel, range_middle, range_scale
from planner.problem import ToolTarget
from planner.robot import Robot
from planner.threads import limit_blas_threads

IK_OUTPUT: list[str] = []  # what the IK's CasADi and IPOPT printed (not the terminal)
_OPTIONS = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
            "ipopt.tol": 1e-10, "ipopt.max_iter": 200}


def take_messages() -> str:
    """What CasADi and IPOPT printed while solving the IK since the last call (kept for
    the solver's log instead of the terminal), as log text; empties it."""
    text = "".join(dict.fromkeys(IK_OUTPUT))  # each distinct message once
    IK_OUTPUT.clear()
    return f"inverse kinematics of the initial guess:\n{text}" if text.strip() else ""


@caches.memoize("collocation.ik", 16)
def _ik_solver(model: RobotModel, with_axis: bool) -> ca.Function:
    n = model.n
    q = ca.SX.sym("q", n)
    ref = ca.SX.sym("ref", n)
    scale = ca.SX.sym("scale", n)
    pos = ca.SX.sym("pos", 3)
    frame = ca.SX.sym("frame", 9)
    T = tool_transform_expr(model, q)
    g = [T[:3, 3] - pos]
    if with_axis:
        a = T[:3, :3] @ ca.DM(model.tool_axis_vector)
        g += [ca.dot(frame[:3], a), ca.dot(frame[3:6], a), ca.dot(frame[6:], a)]
    f = ca.sumsqr((q - ref) / scale)
    nlp = {"x": q, "p": ca.vertcat(ref, scale, pos, frame), "f": f, "g": ca.vertcat(*g)}
    limit_blas_threads()
    return ca.nlpsol("plc_ik", "ipopt", nlp, dict(_OPTIONS, expand=True))


def solve_ik(robot: Robot, target: ToolTarget, reference: np.ndarray,
             lower: np.ndarray, upper: np.ndarray, tries: int = 6
             ) -> tuple[np.ndarray, float]:
    """Joint positions that reach ``target``, near ``reference``.

    Args:
        robot: the robot.
        target: the tool target.
        reference: preferred joint positions, shape (n,) [rad or m].
        lower, upper: joint position bounds, shape (n,) (infinite: a continuous joint).
        tries: starting points (the reference, the range's middle, then seeded random
            points in the ranges; a continuous joint's middle is 0 and its random points
            are within [-pi, pi]).

    Returns:
        (q, error): of the solutions that reach the target (error below 1e-8), the one
        nearest the reference (scaled by the ranges); else the one nearest the target;
        shape (n,), and its distance from the target [m] (with the axis: plus the norm
        of the axis error).
    """
    with_axis = target.axis is not None
    solver = _ik_solver(robot.model, with_axis)
    scale = np.maximum(range_scale(lower, upper), 1e-3)  # pi: a continuous joint
    frame = axis_frame(target.axis) if with_axis else np.zeros(9)
    p = np.concatenate([reference, scale, target.position, frame])
    lbg = np.zeros(6 if with_axis else 3)
    ubg = lbg.copy()
    if with_axis:
        ubg[-1] = np.inf
    rng = np.random.default_rng(12345)
    middle, half = range_middle(lower, upper)  # (0, inf: a continuous joint)
    box = (np.where(np.isfinite(half), lower, -np.pi), np.where(np.isfinite(half), upper, np.pi))
    starts = [np.clip(reference, lower, upper), middle]
    starts += [rng.uniform(*box) for _ in range(max(tries - 2, 0))]
    nearest = None  # (distance from the reference, q, error) of a solution that reaches
    closest = (np.inf, starts[0])  # (error, q) of the best try otherwise
    for x0 in starts[:tries]:
        with interrupts.noted(), native_output_captured(IK_OUTPUT):
            sol = solver(x0=x0, p=p, lbx=lower, ubx=upper, lbg=lbg, ubg=ubg)
        del IK_OUTPUT[:-20]  # keep the last few (take_messages empties it)
        q = np.array(sol["x"]).ravel()
        err = ik_error(robot, q, target)
        # Every start is tried: from a reference on a singularity (an elbow straight) one
        # solve may end on either branch by round-off; the nearest solution does not.
        if solver.stats()["success"] and err < 1e-8:
            far = float(np.sum(((q - reference) / scale) ** 2))
            if nearest is None or far < nearest[0] - 1e-12:
                nearest = (far, q, err)
        elif err < closest[0]:
            closest = (err, q)
    if nearest is not None:
        return nearest[1], nearest[2]
    return closest[1], closest[0]


def ik_error(robot: Robot, q: np.ndarray, target: ToolTarget) -> float:
    """Distance of the tool from ``target`` at ``q`` [m], plus the norm of the axis
    error when the target has an axis."""
    T = robot.fk(q)
    err = float(np.linalg.norm(T[:3, 3] - target.position))
    if target.axis is not None:
        b = np.asarray(target.axis, float) / np.linalg.norm(target.axis)
        err += float(np.linalg.norm(T[:3, :3] @ robot.model.tool_axis_vector - b))
    return err


SINGULAR_RATIO = 1e-6  # smallest / largest singular value of the tool's position Jacobian


def singular_targets_pinned(problem) -> tuple[object | None, list[str]]:
    """``problem`` with every tool target (via points, goal) whose inverse kinematics
    (the solution nearest the point before) is a singular configuration replaced by
    those joint positions, and a note per target; (None, []) when there is none. (Other
    configurations that reach the target are not looked for: at full reach there are
    none; elsewhere the plan is one of the ways to the target, and the note says so.)

    A tool position at the edge of the workspace (full reach: the elbow straight, the
    quill at its end) is reached at a single, singular configuration: the rows that
    pin the tool there lose rank at the solution, their multipliers grow without bound
    and IPOPT stops with 'failed to compute a step'. Pinning the joints that IK found
    (to 1e-8 m) states the same target with rows of full rank.
    """
    import dataclasses

    from planner.problem import JointTarget

    lim = problem.limits
    reference = np.asarray(problem.start.positions, float)
    targets = list((*problem.via, problem.goal))
    notes, changed = [], False
    for i, target in enumerate(targets):
        if isinstance(target, JointTarget):
            reference = np.asarray(target.positions, float)
            continue
        q, err = solve_ik(problem.robot, target, reference, lim.lower, lim.upper)
        s = np.linalg.svd(problem.robot.jacobian(q)[:3], compute_uv=False)
        if err < 1e-8 and s[-1] < SINGULAR_RATIO * s[0]:
            targets[i] = JointTarget(positions=q)
            changed = True
            where = "the goal" if i == len(targets) - 1 else f"via point {i + 1}"
            notes.append(f"{where}'s tool target is reached by inverse kinematics at a "
                         f"singular configuration (full reach?), where the tool rows lose "
                         f"rank; planned to those joint positions "
                         f"[{', '.join(f'{v:.6g}' for v in q)}] (tool within {err:.2g} m)")
        reference = q
    if not changed:
        return None, []
    return dataclasses.replace(problem, via=tuple(targets[:-1]), goal=targets[-1]), notes
