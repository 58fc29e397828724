"""The numbers of one problem in a built NLP: bounds, parameters.

:class:`PointFactors` holds, per collocation point and joint, the fraction of each limit
that the NLP enforces there (1 by default; below 1 where the check between points asked
for a margin, see :meth:`PointFactors.tighten` and :mod:`planner.check`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.check import Check
from planner.collocation.nlp.constraints import fill_constraint_numbers
from planner.collocation.nlp.constraints import ones as constraint_ones
from planner.collocation.nlp.structure import Layout
from planner.collocation.nlp.transcription import BuiltNLP, smoothing_weights
from planner.constraints import joint_limit_constraints
from planner.constraints.joint_limits import POSITION_MARGIN
from planner.model import range_middle
from planner.problem import JointTarget, Problem

T_MIN = 1e-3  # shortest phase [s]
T_MAX = 1e3  # longest phase when nothing else bounds it [s]
JOINT_LIMITS = joint_limit_constraints()  # the constraints bounding a point's q, qd, qdd and tau
KINDS = tuple(c.name for c in JOINT_LIMITS)  # their names
PART = {"q": 0, "qd": 1, "qdd": 2}  # where each bounded variable sits in a point's block


@dataclass
class PointFactors:
    """Fractions of the limits enforced at the collocation points.

    Attributes:
        node: kind -> (N+1, n) fractions at the nodes.
        mid: kind -> (N, n) fractions at the midpoints (empty without midpoints).
        clearance: (N,) [m] added to the clearance margin on each interval (raised where
            the check between points found the clearance short).
        constraints: name -> place ('node', 'mid' or 'interval') -> (places, items)
            fractions of each constraint of :mod:`planner.constraints` the problem sets.
    """

    node: dict[str, np.ndarray]
    mid: dict[str, np.ndarray]
    clearance: np.ndarray | None = None
    constraints: dict = field(default_factory=dict)

    @classmethod
    def ones(cls, layout: Layout, structure=None) -> PointFactors:
        n, N = layout.n, layout.N
        M = N if layout.midpoints else 0
        rows = constraint_ones(layout, structure) if structure is not None else {}
        return cls({k: np.ones((N + 1, n)) for k in KINDS}, {k: np.ones((M, n)) for k in KINDS},
                   np.zeros(N), rows)

    def tighten(self, check: Check, midpoints: bool, margin: float) -> int:
        """Lower the fractions at the collocation points of every interval where
        ``check`` found a joint limit exceeded by more than its tolerance (in place).

        For an interval j where a limit reaches usage u between its points while its
        collocation points (nodes j and j+1, and its midpoint) reach p, the fraction of
        that limit enforced at those points becomes at most the kind's
        ``tightened(p, u, margin)`` (``p (1 - margin) / u``: the excess between points
        is taken to scale with the values at the points).

        Returns:
            The number of (interval, joint, kind) entries tightened.
        """
        per = check.per_interval
        points = [0, per // 2, per] if midpoints else [0, per]
        count = 0
        for c in JOINT_LIMITS:
            name = c.name
            over = check.over(name)
            if not np.any(over):
                continue
            u = check.usage(name)
            with np.errstate(divide="ignore", invalid="ignore"):  # only entries over 1 are used
                new = c.tightened(check.at_samples(name, points), u, margin)
            node = self.node[name]
            for j, i in zip(*np.nonzero(over), strict=True):
                node[j, i] = min(node[j, i], new[j, i])
                node[j + 1, i] = min(node[j + 1, i], new[j, i])
                if midpoints:
                    self.mid[name][j, i] = min(self.mid[name][j, i], new[j, i])
                count += 1
        return count


@dataclass
class NumericNLP:
    """Bounds and parameters of one solve."""

    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    p: np.ndarray


def axis_frame(axis: np.ndarray) -> np.ndarray:
    """(e1, e2, b) stacked, shape (9,): b the unit axis, e1, e2 unit normals to it."""
    b = np.asarray(axis, float) / np.linalg.norm(axis)
    helper = np.eye(3)[int(np.argmin(np.abs(b)))]
    e1 = np.cross(b, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(b, e1)
    return np.concatenate([e1, e2, b])


def numeric_nlp(problem: Problem, built: BuiltNLP, *, factors: PointFactors,
                fractions: np.ndarray, phase_guess: np.ndarray,
                regularization: float, objective_scale: float = 1.0) -> NumericNLP:
    """The bounds and parameters of ``problem`` in ``built``.

    Args:
        problem: the problem.
        built: its built NLP.
        factors: the fractions of the limits to enforce at each point.
        fractions: (N,) each interval's share of its phase (summing to 1 per phase).
        phase_guess: (P,) guessed phase durations [s] (weights of the smoothing term).
        regularization: weight of the smoothing term (minimum time only).
        objective_scale: factor on the whole objective (see
            :func:`objective_scale`).
    """
    lay, sc = built.layout, built.kernels.scales
    lim = problem.limits
    n, P = lay.n, lay.P
    lbx = np.full(lay.nx, -np.inf)
    ubx = np.full(lay.nx, np.inf)

    lbg = np.zeros(lay.ng)
    ubg = np.zeros(lay.ng)

    def point_bounds(index: np.ndarray, effort_rows: np.ndarray,
                     f: dict[str, np.ndarray]) -> None:
        """Each joint limit at the points ``index``: a bound of their variable, or of
        their inverse-dynamics rows ``effort_rows`` for the effort."""
        for c in JOINT_LIMITS:
            low, high = c.point_bounds(problem, f[c.name])
            unit = getattr(sc, c.variable)
            if c.variable == "tau":
                lbg[effort_rows], ubg[effort_rows] = low / unit, high / unit
            else:
                cols = index[:, PART[c.variable] * n:(PART[c.variable] + 1) * n]
                lbx[cols], ubx[cols] = low / unit, high / unit

    point_bounds(lay.node, lay.rows_node, factors.node)
    if lay.midpoints:
        point_bounds(lay.mid, lay.rows_mid, factors.mid)

    def fix(node: int, q=None, qd=None, qdd=None) -> None:
        for part, value, unit in ((0, q, sc.q), (1, qd, sc.qd), (2, qdd, sc.qdd)):
            if value is not None:
                index = lay.node[node, part * n:(part + 1) * n]
                lbx[index] = ubx[index] = np.asarray(value) / unit

    # Under a jerk or effort-rate limit the motion starts and ends with zero
    # acceleration unless one is given (an acceleration step is an infinite jerk).
    smooth = lim.has_rates
    rest = np.zeros(n)

    def end_acceleration(target) -> np.ndarray | None:
        given = getattr(target, "accelerations", None)
        return given if given is not None else (rest if smooth else None)

    def fix_at_stops(node: int, q) -> None:
        """A via point's joints at a stop of their range (within the POSITION_MARGIN the
        points keep from it) pass it at rest, that margin inside the stop as every
        point: a motion that stays in the range has a zero velocity where it touches a
        bound, and any other velocity there carries the interpolant past it (by tens of
        micrometres); at the stop itself the scheme's equations, met to a rounding, put
        the interpolant past it by that rounding (the range has tolerance 0)."""
        mid, half = range_middle(lim.lower, lim.upper)
        q = np.asarray(q, float)
        inner = half * (1.0 - POSITION_MARGIN)
        stop = np.isfinite(half) & (np.abs(q - mid) >= inner)
        if np.any(stop):
            lbx[lay.node[node, :n][stop]] = ubx[lay.node[node, :n][stop]] = (
                np.clip(q, mid - inner, mid + inner)[stop] / sc.q[stop])
            lbx[lay.node[node, n:2 * n][stop]] = ubx[lay.node[node, n:2 * n][stop]] = 0.0

    start = problem.start
    fix(0, start.positions, rest if start.velocities is None else start.velocities,
        end_acceleration(start))
    targets = (*problem.via, problem.goal)
    for i, target in enumerate(targets):
        node = lay.target_node(i)
        is_goal = i == len(targets) - 1
        qdd = end_acceleration(target) if is_goal else getattr(target, "accelerations", None)
        if isinstance(target, JointTarget):
            v = target.velocities
            fix(node, target.positions, rest if v is None and is_goal else v, qdd)
            if v is None and not is_goal:
                fix_at_stops(node, target.positions)
        elif is_goal:
            fix(node, qd=rest, qdd=qdd)

    duration = problem.duration
    fixed = problem.objective.kind == "minimum_torque"
    lbx[lay.t_interval] = T_MIN
    ubx[lay.t_interval] = T_MAX if duration is None else duration
    if P == 1 and fixed:
        lbx[lay.t_interval] = ubx[lay.t_interval] = duration

    if lay.rows_interior.size:  # the interior rows: the limit over the interval's points
        interval_bounds = {}
        for c in JOINT_LIMITS:
            if c.interior:
                f = np.minimum(factors.node[c.name][:-1], factors.node[c.name][1:])
                if lay.midpoints:
                    f = np.minimum(f, factors.mid[c.name])
                unit = getattr(sc, c.variable)
                low, high = c.point_bounds(problem, f)
                interval_bounds[c.name] = (low / unit, high / unit)
        for r, (kind, j) in enumerate(built.kernels.interior_kinds):
            low, high = interval_bounds[kind]
            lbg[lay.rows_interior[:, r]], ubg[lay.rows_interior[:, r]] = low[:, j], high[:, j]
    if lay.row_duration is not None:
        lbg[lay.row_duration] = duration if (fixed and duration is not None) else 0.0
        ubg[lay.row_duration] = np.inf if duration is None else duration

    p = np.zeros(lay.np)
    p[lay.p_w] = fractions
    p[lay.p_inv_effort2] = 1.0 / lim.effort**2
    p[lay.p_weights] = objective_scale * np.array([problem.objective.time_weight,
                                                   problem.objective.torque_weight])
    if len(lay.p_reg):
        p[lay.p_reg] = objective_scale * smoothing_weights(lay, fractions, phase_guess,
                                                           regularization)
    # each constraint's rows and parameters: the tool targets, the clearance, the limits
    fill_constraint_numbers(problem, built, factors, lbg, ubg, p)
    return NumericNLP(lbx, ubx, lbg, ubg, p)


# The objective is scaled to this value at the initial guess. IPOPT's barrier term grows
# with the number of bounded quantities (thousands); against an objective of order one
# (a duration in seconds) it pulls the early iterates far from the optimum (durations ten
# times too long), which costs iterations.
OBJECTIVE_AT_GUESS = 100.0


def objective_scale(built: BuiltNLP, x0: np.ndarray, p_unscaled: np.ndarray) -> float:
    """The factor that makes the objective OBJECTIVE_AT_GUESS at the guess ``x0``."""
    f, _ = built.nlp.grad_f(x0, p_unscaled)
    return OBJECTIVE_AT_GUESS / max(abs(float(f)), 1e-9)


def uniform_fractions(layout: Layout) -> np.ndarray:
    """Equal intervals within each phase, shape (N,)."""
    counts = np.bincount(layout.phase_of, minlength=layout.P)
    return 1.0 / counts[layout.phase_of]
