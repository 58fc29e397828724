"""Initial guesses: a smooth joint-space motion, or any trajectory, laid on the mesh.

The default guess runs through the start, the via points and the goal (tool targets
turned into joint positions by :func:`~planner.collocation.ik.solve_ik`) with one
quintic per phase (zero accelerations at its ends, the given velocities or rest), each
phase lasting what the velocity and acceleration limits need for its largest joint move.
Where a joint has no acceleration limit, the acceleration its effort limit gives against
gravity stands in.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.collocation.ik import solve_ik
from planner.collocation.nlp.structure import Layout
from planner.limits import Limits
from planner.problem import JointTarget, Problem, ToolTarget
from planner.robot import Robot
from planner.trajectory import Trajectory

# Peak |velocity| and |acceleration| of the rest-to-rest quintic over unit distance and
# unit time: 15/8 and 10/sqrt(3).
_QUINTIC_V = 1.875
_QUINTIC_A = 5.773502691896258
MIN_PHASE = 0.05  # shortest guessed phase [s]


@dataclass
class Motion:
    """A guessed motion.

    Attributes:
        phase_durations: (P,) [s].
        sample: t (m,) [s] -> (q, qd, qdd), each (m, n).
        waypoints: (P+1, n) joint positions at the phase ends.
        notes: how the guess was made.
    """

    phase_durations: np.ndarray
    sample: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    waypoints: np.ndarray
    notes: list[str]


def reachable_accelerations(robot: Robot, q: np.ndarray, limits: Limits) -> np.ndarray:
    """Per joint, the acceleration its effort limit gives against gravity at q (with
    a fifth of the limit at least), capped by the acceleration limit, shape (n,)."""
    M = robot.mass_matrix(q)
    head = np.maximum(limits.effort - np.abs(robot.gravity(q)), 0.2 * limits.effort)
    return np.minimum(head / np.maximum(np.diag(M), 1e-9), limits.acceleration)


def phase_duration(robot: Robot, q0: np.ndarray, q1: np.ndarray, limits: Limits) -> float:
    """Time [s] a rest-to-rest quintic from q0 to q1 needs to keep within the velocity
    limits and the reachable accelerations."""
    return travel_duration(robot, np.abs(q1 - q0), 0.5 * (q0 + q1), limits)


def travel_duration(robot: Robot, travel: np.ndarray, q_mid: np.ndarray,
                    limits: Limits) -> float:
    """Time [s] a rest-to-rest quintic timing needs for joint travels ``travel`` (n,)
    to keep within the velocity limits and the accelerations reachable at ``q_mid``."""
    a = reachable_accelerations(robot, q_mid, limits)
    t = np.maximum(_QUINTIC_V * travel / limits.velocity, np.sqrt(_QUINTIC_A * travel / a))
    return max(float(np.max(t)), MIN_PHASE)


def waypoints(problem: Problem) -> tuple[np.ndarray, list[str]]:
    """Joint positions of the start, via points and goal, shape (P+1, n)."""
    robot, lim = problem.robot, problem.limits
    points = [np.asarray(problem.start.positions, float)]
    notes = []
    for i, target in enumerate((*problem.via, problem.goal)):
        if isinstance(target, JointTarget):
            points.append(np.asarray(target.positions, float))
        else:
            q, err = solve_ik(robot, target, points[-1], lim.lower, lim.upper)
            notes.append(f"guess: target {i + 1} turned into joint positions by IK "
                         f"(residual {err:.2g})")
            points.append(q)
    return np.array(points), notes


def default_guess(problem: Problem) -> Motion:
    """The smooth joint-space guess."""
    pts, notes = waypoints(problem)
    n = pts.shape[1]
    targets = (problem.start, *problem.via, problem.goal)
    vel = np.array([np.zeros(n) if not isinstance(t, JointTarget) or t.velocities is None
                    else np.asarray(t.velocities, float) for t in targets])
    durations = np.array([phase_duration(problem.robot, pts[k], pts[k + 1], problem.limits)
                          for k in range(len(pts) - 1)])
    durations *= slowdowns(problem, pts, vel, durations)
    if problem.duration is not None and problem.objective.kind == "minimum_torque":
        durations *= problem.duration / durations.sum()
    elif problem.duration is not None and durations.sum() > problem.duration:
        durations *= problem.duration / durations.sum()
    starts = np.concatenate([[0.0], np.cumsum(durations)])

    def sample(t: np.ndarray):
        t = np.clip(np.asarray(t, float), 0.0, starts[-1])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(durations) - 1)
        T = durations[k][:, None]
        s = ((t - starts[k]) / durations[k])[:, None]
        return _quintic(pts[k], vel[k] * T, pts[k + 1], vel[k + 1] * T, s, T)

    notes.append("guess: quintic per phase, durations from the velocity and acceleration "
                 f"limits ({', '.join(f'{d:.3g}' for d in durations)} s)")
    return Motion(durations, sample, pts, notes)


def slowdowns(problem: Problem, pts: np.ndarray, vel: np.ndarray,
              durations: np.ndarray) -> np.ndarray:
    """Per phase, the factor (>= 1) on its guessed duration that the problem's
    constraints ask for (:meth:`planner.constraints.Constraint.guess_slowdown`: a tool
    speed limit slows the guess until its quintic keeps it), shape (P,)."""
    from planner.constraints import active

    out = np.ones(len(durations))
    constraints = active(problem)
    if not constraints:
        return out
    s = np.linspace(0.0, 1.0, 21)[:, None]
    for k, T in enumerate(durations):
        q, qd, _ = _quintic(pts[k], vel[k] * T, pts[k + 1], vel[k + 1] * T, s, T)
        for c in constraints:
            out[k] = max(out[k], c.guess_slowdown(problem, q, qd))
    return out


def _quintic(q0, dq0, q1, dq1, s, T):
    """Quintic on s in [0, 1] with end slopes dq0, dq1 (per unit s) and zero second
    derivatives; returns q, dq/dt, d2q/dt2."""
    d = q1 - q0
    c3 = 10 * d - 6 * dq0 - 4 * dq1
    c4 = -15 * d + 8 * dq0 + 7 * dq1
    c5 = 6 * d - 3 * dq0 - 3 * dq1
    q = q0 + dq0 * s + c3 * s**3 + c4 * s**4 + c5 * s**5
    dq = dq0 + 3 * c3 * s**2 + 4 * c4 * s**3 + 5 * c5 * s**4
    ddq = 6 * c3 * s + 12 * c4 * s**2 + 20 * c5 * s**3
    return q, dq / T, ddq / T**2


def trajectory_guess(problem: Problem, traj: Trajectory) -> Motion:
    """A given trajectory as the guess; with via points, each phase ends where the
    trajectory comes closest to its via point (in order)."""
    P = len(problem.via) + 1
    T = traj.duration
    ends = [0.0]
    if P > 1:
        t = np.linspace(0.0, T, 40 * P + 1)
        q = traj.evaluate(t).q
        tool = problem.robot.fk_batch(q)[:, :3, 3] if any(
            isinstance(v, ToolTarget) for v in problem.via) else None
        for via in problem.via:
            later = t > ends[-1] + 1e-9
            if isinstance(via, JointTarget):
                dist = np.linalg.norm(q - np.asarray(via.positions), axis=1)
            else:
                dist = np.linalg.norm(tool - np.asarray(via.position), axis=1)
            dist = np.where(later, dist, np.inf)
            ends.append(float(t[int(np.argmin(dist))]))
    ends.append(T)
    durations = np.maximum(np.diff(ends), 1e-3)

    def sample(tt: np.ndarray):
        s = traj.evaluate(np.asarray(tt, float) * T / durations.sum())
        return s.q, s.qd, s.qdd

    pts = traj.evaluate(np.array(ends)).q
    return Motion(durations, sample, pts, [f"guess: the given trajectory ({traj.scheme}, "
                                           f"{T:.4g} s)"])


def mesh_times(layout: Layout, fractions: np.ndarray, durations: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Times of the nodes (N+1,) and of the interval midpoints (N,) [s]."""
    h = fractions * durations[layout.phase_of]
    nodes = np.concatenate([[0.0], np.cumsum(h)])
    return nodes, nodes[:-1] + 0.5 * h


def initial_point(layout: Layout, scales, motion: Motion, fractions: np.ndarray
                  ) -> np.ndarray:
    """The guess as a scaled decision vector, shape (nx,)."""
    x0 = np.zeros(layout.nx)
    x0[layout.t_interval] = motion.phase_durations[layout.phase_of]
    t_nodes, t_mid = mesh_times(layout, fractions, motion.phase_durations)
    q, qd, qdd = motion.sample(t_nodes)
    x0[layout.node] = np.hstack([q, qd, qdd]) / scales.point
    if layout.midpoints:
        q, qd, qdd = motion.sample(t_mid)
        x0[layout.mid] = np.hstack([q, qd, qdd]) / scales.point
    return x0
