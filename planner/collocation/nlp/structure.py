"""The structure of a collocation NLP, and where each quantity sits in its vectors.

A :class:`Structure` holds everything that shapes the NLP (robot, scheme, mesh size,
objective kind, kinds of targets); two problems with the same structure share one built
NLP, and only numbers (start, goal, limits, guess, weights) change between them. The
:class:`Layout` derived from it gives the indices of every variable, constraint row and
parameter.

The motion is split into phases at the via points, each with its own duration variable
``T_p`` and its own share of the intervals. The mesh nodes are shared across phase
junctions, so that positions, velocities and accelerations are continuous there. Inside
phase ``p`` the interval ``j`` lasts ``w_j T_p``, with fractions ``w_j`` (parameters,
uniform by default) summing to one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.collocation.settings import setting
from planner.model import RobotModel
from planner.problem import JointTarget, Problem, ToolTarget

# Parameters of one tool target: position (3), then the axis frame e1, e2, b (9).
TOOL_PARAMS = 12


@dataclass(frozen=True)
class Structure:
    """What shapes a collocation NLP (the key of the build cache).

    Attributes:
        model: the robot model.
        scheme: 'trapezoidal' or 'hermite_simpson'.
        phase_intervals: intervals in each phase (one phase per via point, plus one).
        objective: 'minimum_time', 'minimum_torque' or 'weighted'.
        targets: kind of the target that ends each phase (the via points, then the
            goal): 'joint', 'tool' or 'tool_axis'.
        regularized: whether the smoothing term of the objective is present.
        interior: whether the interior bounds (inner Bernstein coefficients of each
            interval's velocity, acceleration and effort) are constraints.
        obstacle_kinds: (kind, count) of the obstacles, in the order of
            :data:`planner.collocation.nlp.clearance.KINDS` (empty: none); the obstacles'
            numbers are parameters, set per solve.
        self_collision: whether the model's self-collision pairs have clearance rows
            (:func:`planner.geometry.keeps_links_apart`: the model has such pairs and
            the scenario gives an obstacle, kept or out of reach).
        clearance_between: whether the clearance bound between points is a constraint.
        constraints: the constraints of :mod:`planner.constraints` the problem sets,
            each laying out its own rows (:mod:`planner.collocation.nlp.constraints`):
            the tool targets and the clearance, then the limits (the order of their
            rows in the NLP); their numbers are parameters.
    """

    model: RobotModel
    scheme: str
    phase_intervals: tuple[int, ...]
    objective: str
    targets: tuple[str, ...]
    regularized: bool = False
    interior: bool = True
    obstacle_kinds: tuple[tuple[str, int], ...] = ()
    clearance_between: bool = True
    constraints: tuple = ()
    self_collision: bool = False

    @property
    def intervals(self) -> int:
        return sum(self.phase_intervals)

    @property
    def phases(self) -> int:
        return len(self.phase_intervals)


def target_kind(target: JointTarget | ToolTarget) -> str:
    if isinstance(target, ToolTarget):
        return "tool" if target.axis is None else "tool_axis"
    return "joint"


def split_intervals(total: int, phases: int) -> tuple[int, ...]:
    """``total`` intervals shared as evenly as possible among ``phases`` phases."""
    base, extra = divmod(total, phases)
    return tuple(base + (1 if p < extra else 0) for p in range(phases))


def structure_of(problem: Problem) -> Structure:
    """The structure of ``problem`` (its settings: :mod:`planner.collocation.settings`)."""
    from planner.collocation.nlp.clearance import KINDS
    from planner.constraints import active
    from planner.geometry import keeps_links_apart, obstacle_kind  # geometry sits above

    targets = tuple(target_kind(t) for t in (*problem.via, problem.goal))
    kind = problem.objective.kind
    kinds = [obstacle_kind(o) for o in problem.obstacles]
    counts = tuple((k, kinds.count(k)) for k in KINDS if k in kinds)
    return Structure(
        model=problem.robot.model,
        scheme=problem.collocation.scheme,
        phase_intervals=split_intervals(problem.collocation.intervals, len(targets)),
        objective=kind,
        targets=targets,
        regularized=kind == "minimum_time" and setting(problem, "regularization") > 0,
        interior=setting(problem, "interior_bounds"),
        obstacle_kinds=counts,
        clearance_between=bool(setting(problem, "clearance_between_points")),
        constraints=transcribed(active(problem, every=True)),
        self_collision=keeps_links_apart(problem),
    )


def transcribed(constraints: tuple) -> tuple:
    """``constraints`` in the order of their rows in the NLP: those that are not limits
    (the tool targets, the clearance) first, then the limits, each in its order."""
    return (tuple(c for c in constraints if not c.limit)
            + tuple(c for c in constraints if c.limit))


class Layout:
    """Indices of the NLP's variables, rows and parameters for one structure.

    Variables, stacked per interval j: its first node ``z_j`` (scaled q, qd, qdd: 3 n
    entries), with midpoints ``m_j`` (3 n), and ``T_j``, a copy of its phase's
    duration; then the last node. (Copies tied by equations keep the KKT matrix banded;
    one shared duration would couple every interval.) Rows, per interval: the first
    node's efforts, the interval's equations, its interior bounds, the midpoint's
    efforts and, when the next interval is in the same phase, ``T_{j+1} - T_j``; then
    the last node's efforts; each target's equations; with several phases, the sum of
    the durations.

    Attributes:
        n: joints. N: intervals. P: phases.
        t: (P,) index of each phase's duration (its first interval's copy).
        t_interval: (N,) index of each interval's copy of its phase duration.
        node: (N+1, 3n) indices of each node's variables.
        mid: (N, 3n) indices of each midpoint's variables (empty without midpoints).
        phase_of: (N,) phase of each interval. junction: (P+1,) node index where each
            phase starts (the last entry is N).
        rows_node, rows_mid: (N+1, n), (N, n) effort rows.
        rows_interval: (N, m) rows of each interval's equations.
        rows_interior: (N, mi) rows of each interval's interior bounds (mi may be 0).
        chain: (C, 2) variable pairs (T_j, T_j+1) tied equal; rows_chain: (C,) rows.
        rows_target: list of row index arrays, one per target.
        row_duration: the row of the duration sum, or None.
        p_w, p_inv_effort2, p_weights, p_reg: parameter indices.
        p_target: list of (TOOL_PARAMS,) parameter indices (None for joint targets).
        constraint_rows, p_constraint: per constraint of ``Structure.constraints``, its
            rows by place and its parameters, appended after the rows and parameters
            above by its blocks (:meth:`planner.constraints.Constraint.blocks`).
        clearance_rows: the clearance's rows ('node', 'mid', 'interval'; also its
            ``constraint_rows``); clearance_pairs: (w,) each interval column's column
            at the points; p_obstacle: by obstacle kind, (count, size) parameter
            indices of each obstacle's numbers
            (:func:`planner.geometry.obstacle_parameters`), both laid out by the
            clearance's blocks (:mod:`planner.constraints.clearance`).
    """

    def __init__(self, s: Structure, defects_per_interval: int, midpoints: bool,
                 interior_per_interval: int = 0) -> None:
        n = s.model.n
        N, P = s.intervals, s.phases
        self.n, self.N, self.P = n, N, P
        self.midpoints = midpoints
        self.phase_of = np.repeat(np.arange(P), s.phase_intervals)
        self.junction = np.concatenate([[0], np.cumsum(s.phase_intervals)])
        width = 3 * n
        self.width = width
        per = (2 * width if midpoints else width) + 1
        start = per * np.arange(N + 1)
        self.node = start[:, None] + np.arange(width)[None, :]
        self.mid = (start[:-1, None] + width + np.arange(width)[None, :]) if midpoints \
            else np.zeros((0, width), int)
        self.t_interval = start[:-1] + per - 1
        self.t = self.t_interval[self.junction[:-1]]
        self.nx = int(start[-1] + width)
        same = self.phase_of[1:] == self.phase_of[:-1]
        self.chain = np.stack([self.t_interval[:-1][same], self.t_interval[1:][same]], 1)

        m = defects_per_interval
        mi = interior_per_interval if s.interior else 0
        r = 0
        self.rows_node = np.zeros((N + 1, n), int)
        self.rows_interval = np.zeros((N, m), int)
        self.rows_interior = np.zeros((N, mi), int)
        self.rows_mid = np.zeros((N if midpoints else 0, n), int)
        chain_rows = []
        for j in range(N):
            self.rows_node[j] = np.arange(r, r + n)
            r += n
            self.rows_interval[j] = np.arange(r, r + m)
            r += m
            self.rows_interior[j] = np.arange(r, r + mi)
            r += mi
            if midpoints:
                self.rows_mid[j] = np.arange(r, r + n)
                r += n
            if j < N - 1 and same[j]:
                chain_rows.append(r)
                r += 1
        self.rows_chain = np.array(chain_rows, int)
        self.rows_node[N] = np.arange(r, r + n)
        row = r + n
        self.rows_target = []
        for kind in s.targets:
            size = {"joint": 0, "tool": 3, "tool_axis": 6}[kind]
            self.rows_target.append(np.arange(row, row + size))
            row += size
        self.row_duration = row if P > 1 else None
        self.ng = row + (1 if P > 1 else 0)

        self.p_w = np.arange(N)
        self.p_inv_effort2 = N + np.arange(n)
        self.p_weights = N + n + np.arange(2)
        par = N + n + 2
        self.p_reg = par + np.arange(N) if s.regularized else np.zeros(0, int)
        par += len(self.p_reg)
        self.p_target = []
        for kind in s.targets:
            if kind == "joint":
                self.p_target.append(None)
            else:
                self.p_target.append(par + np.arange(TOOL_PARAMS))
                par += TOOL_PARAMS
        self.np = par
        # the constraints' own rows and parameters, appended by their blocks
        # (planner.collocation.nlp.constraints)
        self.constraint_rows: dict[str, dict[str, np.ndarray]] = {}
        self.p_constraint: dict = {}
        self.clearance_rows: dict[str, np.ndarray] = {}
        self.clearance_pairs = np.zeros(0, int)
        self.p_obstacle: dict[str, np.ndarray] = {}

    def target_node(self, i: int) -> int:
        """Node index where target i (via points, then the goal) is reached."""
        return int(self.junction[i + 1])
