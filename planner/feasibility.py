"""Sure failures found before solving: motions that no trajectory within the limits allows.

Each check is a necessary condition that holds for every trajectory, not a heuristic:
when one fails, no solver run can succeed, and the sentence says which joint, which
limit and by how much, with units.

- :func:`leaves_range`: a start (or goal, or via point) whose velocity carries a joint
  out of its position range before it can stop (at the range's end, or closer to it
  than the braking distance ``v^2 / (2 a)`` under the acceleration limit).
- :func:`duration_failure`: each joint needs at least ``|dq| / v`` to move by ``dq`` at
  its velocity limit ``v``; when that exceeds the longest plan allowed, or the fixed
  duration, the limit is impossible.
- :func:`check_rows`: the same bound times the output rate is the least number of rows
  the export will have; above ``MAX_ROWS`` that is an input error, told before solving.
- :func:`gravity_failure`: a prismatic joint whose axis stays parallel to gravity
  carries the links beyond it; over any motion from rest to rest its mean force is their
  weight (the vertical momentum starts and ends at zero), less at most what friction can
  take. When that exceeds the effort limit, the load is too heavy to move.
"""

from __future__ import annotations

import numpy as np

from planner.limits import Limits
from planner.problem import MAX_ROWS, JointTarget, Problem, reached_at_rest
from planner.robot import Robot

MAX_DURATION = 3600.0  # [s], the longest plan (as scenario.MAX_DURATION)
_SAMPLES = 24  # configurations on which a joint axis is checked to stay vertical
_TOL = 1e-9


def unit(robot: Robot, j: int, kind: str) -> str:
    """The SI unit of joint ``j``'s quantity ``kind`` (position, velocity, acceleration,
    effort)."""
    revolute = robot.model.joints[j].is_revolute
    return {"position": "rad" if revolute else "m",
            "velocity": "rad/s" if revolute else "m/s",
            "acceleration": "rad/s^2" if revolute else "m/s^2",
            "effort": "N m" if revolute else "N"}[kind]


def leaves_range(q: np.ndarray, qd: np.ndarray, robot: Robot, limits: Limits,
                 label: str) -> tuple[int, str] | None:
    """(joint index, sentence) when velocities ``qd`` at positions ``q`` (each shape (n,))
    must carry a joint outside its range; None when they need not.

    ``label`` is 'start', 'goal' or 'via point': at a start the motion goes on in the
    direction of ``qd``, at a goal it came from the opposite one, at a via point both.
    """
    directions = {"start": (1.0,), "goal": (-1.0,)}.get(label, (1.0, -1.0))
    for j, name in enumerate(robot.joint_names):
        for sign in directions:
            v = sign * float(qd[j])
            if v == 0.0:
                continue
            bound, which = (limits.upper[j], "upper") if v > 0 else (limits.lower[j], "lower")
            room = abs(bound - q[j])
            a = float(limits.acceleration[j])
            braking = v * v / (2 * a) if np.isfinite(a) else 0.0
            pu, vu, au = (unit(robot, j, k) for k in ("position", "velocity", "acceleration"))
            moving = "moves" if sign > 0 else "arrives"
            if room <= _TOL:
                return j, (f"joint {name} is at its {which} limit {bound:g} {pu} and {moving} "
                           f"{'outward' if sign > 0 else 'from beyond it'} at {qd[j]:g} {vu}: "
                           f"{'it would leave' if sign > 0 else 'it would come from outside'} "
                           "its range")
            if braking > room * (1 + 1e-9):
                return j, (f"joint {name} {moving} at {qd[j]:g} {vu}, {room:.6g} {pu} from "
                           f"its {which} limit {bound:g} {pu}; at its acceleration limit "
                           f"{a:g} {au} it needs {braking:.6g} {pu} to "
                           f"{'stop' if sign > 0 else 'reach that speed'}")
    return None


def _joint_points(problem: Problem) -> list[tuple[str, np.ndarray | None]]:
    """The points of the motion in order; None for a tool target (its joints unknown)."""
    points: list[tuple[str, np.ndarray | None]] = [("start", problem.start.positions)]
    for i, v in enumerate(problem.via):
        points.append((f"via[{i}]", v.positions if isinstance(v, JointTarget) else None))
    for i, p in enumerate(problem.path):
        points.append((f"path[{i}]", p))
    goal = problem.goal
    points.append(("goal", goal.positions if isinstance(goal, JointTarget) else None))
    return points


def _shortest_time(problem: Problem) -> tuple[float, int, float]:
    """A lower bound of the duration [s] from the velocity limits (each leg between
    joint-space points takes at least its slowest joint's ``|dq| / v``), with the joint
    and the distance of the longest leg's bound."""
    lim = problem.limits
    total, worst = 0.0, (0.0, 0, 0.0)
    points = _joint_points(problem)
    for (_, a), (_, b) in zip(points, points[1:], strict=False):
        if a is None or b is None:
            continue
        times = np.abs(np.asarray(b, float) - np.asarray(a, float)) / lim.velocity
        j = int(np.argmax(times))
        total += float(times[j])
        if times[j] > worst[0]:
            worst = (float(times[j]), j, float(abs(b[j] - a[j])))
    return total, worst[1], worst[2]


def duration_failure(problem: Problem) -> str:
    """A sentence when the velocity limits alone make the motion longer than a plan may
    last (or than its fixed duration), else ''."""
    lim, robot = problem.limits, problem.robot
    total, j, dist = _shortest_time(problem)
    if total <= 0:
        return ""
    limit = problem.duration if problem.duration is not None else MAX_DURATION
    if total <= limit * (1 + 1e-9):
        return ""
    name = robot.joint_names[j]
    why = (f"joint {name} must move {dist:.6g} {unit(robot, j, 'position')} at a velocity "
           f"limit of {lim.velocity[j]:.6g} {unit(robot, j, 'velocity')}")
    if problem.duration is not None:
        return (f"the duration {problem.duration:g} s is too short: the velocity limits alone "
                f"need at least {total:.6g} s ({why})")
    return (f"the velocity limits are too low for this motion: it takes at least {total:.6g} "
            f"s ({why}), more than the {MAX_DURATION:g} s a plan may last")


def check_rows(problem: Problem) -> None:
    """Raise InputError when the motion lasts so long at the velocity limits that its
    export at the output rate would exceed MAX_ROWS (known before solving).

    Raises:
        InputError: at key ``output.rate``.
    """
    from planner.errors import InputError

    shortest = _shortest_time(problem)[0]
    if shortest * problem.output_rate > MAX_ROWS:
        raise InputError(f"the motion takes at least {shortest:.6g} s at the velocity limits: "
                         f"at {problem.output_rate:g} samples per second more than the "
                         f"{MAX_ROWS} rows written at most (lower the rate)",
                         file=problem.source or None, key="output.rate")



def gravity_failure(problem: Problem) -> str:
    """A sentence when a vertical prismatic joint cannot carry its load from rest to
    rest within its effort limit, else ''."""
    if not (reached_at_rest(problem.start) and reached_at_rest(problem.goal)):
        return ""
    if problem.method == "retime" and (problem.retime.start_speed or problem.retime.end_speed):
        return ""
    robot, lim, model = problem.robot, problem.limits, problem.robot.model
    g = np.asarray(model.gravity, float)
    if not np.linalg.norm(g) > 0:
        return ""
    g_hat = g / np.linalg.norm(g)
    rng = np.random.default_rng(0)
    qs = rng.uniform(*model.sampling_range(lim.lower, lim.upper), size=(_SAMPLES, robot.n))
    qs[0] = problem.start.positions
    frames = [robot.frames(q) for q in qs]
    loads = np.abs(np.array([robot.gravity(q) for q in qs]))
    for j, joint in enumerate(model.joints):
        if joint.is_revolute:
            continue
        # the joint's axis in the base frame (fixed in its own frame)
        axes = [f[j][:3, :3] @ np.array(joint.axis, float) for f in frames]
        if not all(abs(abs(float(z @ g_hat)) - 1.0) < 1e-9 for z in axes):
            continue
        weight = loads[0, j]
        if np.ptp(loads[:, j]) > 1e-9 * max(1.0, weight):
            continue  # not a constant load (should not happen for a vertical axis)
        relief = joint.viscous * lim.velocity[j] + joint.coulomb
        if weight - relief <= lim.effort[j] * (1 + 1e-9):
            continue
        carried = ""
        if model.payload.mass > 0:
            carried = f" with a payload of {model.payload.mass:g} kg"
        scaled = ""
        if lim.effort[j] != joint.limits.effort:
            scaled = f" (its model limit {joint.limits.effort:g} N times effort_scale)"
        friction = f", less at most {relief:.4g} N that friction can take" if relief else ""
        return (f"the load is too heavy for {joint.name}: moving from rest to rest{carried} "
                f"needs a mean force of {weight:.4g} N on {joint.name} (the weight it "
                f"carries{friction}), but its effort limit is {lim.effort[j]:.4g} N{scaled}")
    return ""


def constraint_failure(problem: Problem) -> str:
    """The first sure failure a constraint of :mod:`planner.constraints` finds in the
    problem's given points (:meth:`~planner.constraints.Constraint.sure_failure`), or ''."""
    from planner.constraints import active

    for c in active(problem):
        why = c.sure_failure(problem)
        if why:
            return why
    return ""


def sure_failure(problem: Problem) -> str:
    """The first sure failure of :func:`duration_failure`, :func:`gravity_failure` and
    :func:`constraint_failure`, or ''."""
    return duration_failure(problem) or gravity_failure(problem) or constraint_failure(problem)


__all__ = ["check_rows", "duration_failure", "gravity_failure", "leaves_range", "sure_failure",
           "unit"]
