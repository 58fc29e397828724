"""What failed, in words: for a solve that found no solution.

The message names what can be found out from the problem and from IPOPT's last iterate:
a rest point where gravity alone needs more effort than a joint has, a tool target left
unreached (with the distance), or else the largest violated constraint (which joint and
limit, when, by how much).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.collocation.bounds import NumericNLP
from planner.collocation.nlp.transcription import BuiltNLP
from planner.collocation.solution import Solution
from planner.problem import JointTarget, Problem, ToolTarget

if TYPE_CHECKING:  # annotation only: the method object calls this module
    from planner.collocation.method import Attempt

STATUS_WORDS = {
    "Infeasible_Problem_Detected": "IPOPT found the constraints infeasible",
    "Restoration_Failed": "IPOPT could not restore feasibility",
    "Maximum_Iterations_Exceeded": "IPOPT stopped at its iteration limit",
    "Maximum_CpuTime_Exceeded": "IPOPT stopped at its time limit",
    "Search_Direction_Becomes_Too_Small": "IPOPT's steps became too small",
    "Error_In_Step_Computation": "IPOPT failed to compute a step",
    "Invalid_Number_Detected": "a function returned NaN or infinity",
}


def gravity_overloads(problem: Problem) -> list[str]:
    """Rest points (the start and a goal at rest, given in joint space) where holding the
    arm against gravity needs more effort than a joint's limit."""
    robot, lim = problem.robot, problem.limits
    out = []
    points = [("start", problem.start)]
    if isinstance(problem.goal, JointTarget):
        points.append(("goal", problem.goal))
    for label, target in points:
        if target.velocities is not None and np.any(target.velocities):
            continue
        g = np.abs(robot.gravity(np.asarray(target.positions, float)))
        for j in np.flatnonzero(g > lim.effort):
            unit = "N m" if robot.model.joints[j].is_revolute else "N"
            out.append(f"gravity at the {label} needs {g[j]:.4g} {unit} on "
                       f"{robot.joint_names[j]} but its effort limit is {lim.effort[j]:.4g} "
                       f"{unit}")
    return out


OUT_OF_REACH = "is out of reach within the joint ranges"  # the phrase of that diagnosis
IK_REACHED = 1e-6  # an IK residual below this [m, plus the axis error] reaches the target


def ik_reaches(problem: Problem, target: ToolTarget, reference: np.ndarray
               ) -> tuple[bool, float, np.ndarray]:
    """Whether inverse kinematics alone, within the joint ranges, reaches ``target``
    (from ``reference`` and seeded starts), its residual [m, plus the axis error] and
    its joint positions, shape (n,)."""
    from planner.collocation.ik import solve_ik

    lim = problem.limits
    q, err = solve_ik(problem.robot, target, np.clip(reference, lim.lower, lim.upper),
                      lim.lower, lim.upper, tries=12)
    return err < IK_REACHED, err, np.asarray(q, float)


def within_margin(problem: Problem, q: np.ndarray) -> str:
    """The pair (``'link 3 d4 with link 0 post'``) closest to collision at ``q`` when it
    is within the clearance margin (obstacles and self-collision alike), else ''."""
    from planner.geometry import problem_clearances  # the geometry sits above

    clear = problem_clearances(problem, exact=True)
    if clear is None or clear.size == 0:
        return ""
    values = clear(q)
    i = int(np.argmin(values))
    if values[i] >= problem.clearance:
        return ""
    return clear.pairs[i].name.replace(" vs ", " with ")


def reach_sentence(problem: Problem, target: ToolTarget, which: str, q: np.ndarray,
                   dist: float) -> str:
    """Why the solve's last iterate missed a tool target: out of reach (inverse
    kinematics alone cannot reach it within the joint ranges), or reachable and the
    solver did not converge."""
    where = (f"the tool target of the {which} at {np.round(target.position, 4).tolist()} m"
             + ("" if target.axis is None else
                f" with axis {np.round(target.axis, 4).tolist()}"))
    reached, err, ik = ik_reaches(problem, target, q)
    if not reached:
        unit = "m" if target.axis is None else "m, plus the axis error"
        return (f"{where} {OUT_OF_REACH}: inverse kinematics gets no closer than "
                f"{err:.3g} ({unit})")
    pair = within_margin(problem, ik)
    if pair:
        return (f"{where} is reached by inverse kinematics within the joint ranges, but "
                f"at a configuration that puts {pair} within the clearance margin; the "
                f"solver did not converge to a clear motion that ends there (closest "
                f"{dist:.3g} m)")
    return (f"{where} is reachable (inverse kinematics reaches it within the joint ranges), "
            f"but the solver did not converge to a motion that ends there (closest "
            f"{dist:.3g} m)")


def failure_message(problem: Problem, built: BuiltNLP, attempt: Attempt) -> str:
    """One sentence (or two) on why the solve ``attempt`` failed."""
    status, g, numeric, sol = attempt.status, attempt.g, attempt.numeric, attempt.solution
    head = STATUS_WORDS.get(status, f"IPOPT returned {status}")
    reasons = gravity_overloads(problem)
    lay = built.layout
    robot = problem.robot
    for i, target in enumerate((*problem.via, problem.goal)):
        if isinstance(target, ToolTarget):
            q = sol.q[lay.target_node(i)]
            dist = float(np.linalg.norm(robot.fk(q)[:3, 3] - target.position))
            if dist > 1e-4:
                which = "goal" if i == len(problem.via) else f"via point {i + 1}"
                reasons.append(reach_sentence(problem, target, which, q, dist))
    if not reasons:
        worst = worst_violation(problem, built, g, numeric, sol)
        if worst:
            reasons.append(worst)
    return head + (": " + "; ".join(reasons) if reasons else "") + "."


def worst_violation(problem: Problem, built: BuiltNLP, g: np.ndarray, numeric: NumericNLP,
                    sol: Solution) -> str:
    """The most violated effort limit or defect at the last iterate, in words."""
    lay, sc = built.layout, built.kernels.scales
    names = problem.robot.joint_names
    viol = np.maximum(numeric.lbg - g, g - numeric.ubg)
    if viol.size == 0 or np.max(viol) <= 1e-6:
        return ""
    eff_rows = [(lay.rows_node, sol.t)] + ([(lay.rows_mid, sol.t_mid)] if lay.midpoints else [])
    best = ("", -1.0)
    for rows, times in eff_rows:
        v = viol[rows] * sc.tau / problem.limits.effort  # in units of the limit
        k, j = np.unravel_index(int(np.argmax(v)), v.shape)
        if v[k, j] > best[1]:
            best = (f"the effort of {names[j]} exceeds its limit by {100 * v[k, j]:.3g} % "
                    f"at {times[k]:.4g} s", float(v[k, j]))
    if best[1] > 1e-6:
        return best[0]
    d = viol[lay.rows_interval]
    if d.size and np.max(d) > 1e-6:
        k = int(np.unravel_index(int(np.argmax(d)), d.shape)[0])
        return (f"the motion equations are violated (scaled residual {np.max(d):.3g}) in the "
                f"interval starting at {sol.t[k]:.4g} s")
    return ""
