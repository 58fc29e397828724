r"""The collocation NLP in stage form, for solvers that exploit its structure (FATROP).

The variables are ordered stage by stage, ``x_0, u_0, x_1, u_1, ..., x_N``: the state of
node k is ``x_k = (q / s_q, qd / s_qd, qdd / s_qdd, T)`` (scaled by the model's
:class:`~planner.collocation.nlp.scaling.Scales`; the free duration ``T`` is a state with
zero derivative, ``T_{k+1} = T_k``) and the control of interval k is the scaled
acceleration's increment over the interval:

- trapezoidal: ``u_k = (a_{k+1} - a_k) / s_qdd``; the acceleration is linear over the
  interval and the next node's position and velocity are its exact integrals, which are
  the trapezoidal scheme's two equations (:mod:`planner.collocation.schemes.trapezoidal`)
  written explicitly;
- Hermite–Simpson: ``u_k = (q_m / s_q, qd_m / s_qd, (a_m - a_k) / s_qdd,
  (a_{k+1} - a_k) / s_qdd)``: the acceleration is the quadratic through node, midpoint
  and node, the next node is its exact integral, and the midpoint's position and
  velocity are controls tied to that integral by equality path constraints (so that the
  midpoint's inverse dynamics takes plain variables).

The constraints are ordered stage by stage too: the dynamics gap ``x_{k+1} - F(x_k,
u_k)``, then the start conditions (stage 0; a fixed duration as one more equality
there), then the stage's path constraints (the efforts at the node, the inner Bernstein
coefficient of the interval's velocity for the trapezoidal scheme, the midpoint's
equalities, efforts, velocity and acceleration for Hermite–Simpson), then (trapezoidal)
the rows of the constraints of :mod:`planner.constraints` (the limits, then the
clearance), each constraint's :meth:`~planner.constraints.Constraint.stage_rows`: those
at the node, and those over the interval, whose end is the stage's exact integral so that
they are path constraints of stage k (the kernels of
:mod:`planner.collocation.nlp.constraints` and :mod:`planner.collocation.nlp.clearance`,
with ``z_1`` the integrated state and the interval's fraction 1 / N); the goal's
position (joint goals) and velocity (and acceleration where fixed), the last node's
efforts and point rows, and a tool goal's equalities (the constraint
:mod:`planner.constraints.targets`, on the kernels of
:mod:`planner.collocation.nlp.kernels`) close the list. The objective is a sum of
stage terms: ``w_time T_0``, the torque integral by the scheme's quadrature with each
stage's own ``T_k`` (equal at a solution), and for minimum-time problems the smoothing
term of the planner's other NLP, ``eps h_j ||u_j||^2`` (trapezoidal).

The NLP's symbols depend on the model, the mesh size, the scheme and which objective
terms are present; the problem's numbers (bounds, targets, weights) are in
:func:`numbers`, so that one built NLP serves every problem of the same
:class:`StageStructure`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from planner.collocation.bounds import POSITION_MARGIN
from planner.collocation.nlp.kernels import build_kernels
from planner.collocation.nlp.scaling import Scales
from planner.collocation.solution import Solution
from planner.model import RobotModel, range_middle

T_MIN = 1e-3  # shortest duration [s]
T_MAX = 1e3  # longest duration when nothing else bounds it [s]


def integrate(scheme: str, q0, v0, a0, da, h):
    """The state at the interval's end, and the midpoint (q, v, a) for Hermite–Simpson.

    Args:
        scheme: 'trapezoidal' (``da = a1 - a0``) or 'hermite_simpson'
            (``da = (am - a0, a1 - a0)`` stacked), physical units.
        q0, v0, a0: the node's state; h: the interval's length.

    Returns:
        (q1, v1, a1, mid): mid None for the trapezoidal scheme, else (qm, vm, am).
    """
    n = q0.shape[0]
    if scheme == "trapezoidal":
        a1 = a0 + da
        v1 = v0 + h * (a0 + da / 2)
        q1 = q0 + h * v0 + h**2 * (a0 / 2 + da / 6)
        return q1, v1, a1, None
    am = a0 + da[:n]
    a1 = a0 + da[n:]
    v1 = v0 + h / 6 * (a0 + 4 * am + a1)
    q1 = q0 + h * v0 + h**2 * (a0 / 6 + am / 3)
    vm = v0 + h * (5 * a0 / 24 + am / 3 - a1 / 24)
    qm = q0 + h * v0 / 2 + h**2 * (7 * a0 + 6 * am - a1) / 96
    return q1, v1, a1, (qm, vm, am)


@dataclass(frozen=True)
class StageStructure:
    """What the stage-form NLP's symbols depend on.

    Attributes:
        model: the robot model (payload included); a frozen dataclass, compared and
            hashed by its numbers, so equal models share one built NLP.
        N: mesh intervals.
        scheme: 'trapezoidal' or 'hermite_simpson'.
        torque: whether the torque integral is in the objective.
        smooth: whether the smoothing term is (trapezoidal only).
        fixed_duration: whether the duration is an equality of stage 0.
        interior: whether the trapezoidal interval velocity's inner Bernstein coefficient
            is bounded.
        goal: the goal's kind, 'joint', 'tool' or 'tool_axis' (as
            :func:`planner.collocation.nlp.structure.target_kind` names it).
        fixed_accelerations: (start, goal): whether the end's acceleration is an
            equality (given, or zero under a jerk or effort-rate limit).
        constraints: the constraints of :mod:`planner.constraints` the problem sets, the
            limits then the tool targets and the clearance (trapezoidal only; their
            numbers are parameters).
        obstacle_kinds: (kind, count) of the obstacles, as
            :attr:`planner.collocation.nlp.structure.Structure.obstacle_kinds`
            (trapezoidal only; their numbers are parameters).
        clearance_between: whether the clearance bound between nodes is a constraint.
        self_collision: whether the model's self-collision pairs have clearance rows, as
            :attr:`planner.collocation.nlp.structure.Structure.self_collision`.
    """

    model: RobotModel
    N: int
    scheme: str
    torque: bool
    smooth: bool
    fixed_duration: bool
    interior: bool
    goal: str = "joint"
    fixed_accelerations: tuple[bool, bool] = (False, False)
    constraints: tuple = ()
    obstacle_kinds: tuple[tuple[str, int], ...] = ()
    clearance_between: bool = True
    self_collision: bool = False


@dataclass(eq=False)
class StageNLP:
    """A built stage-form NLP and where everything is in it.

    Attributes:
        structure: what it was built for.
        nlp: {'x', 'p', 'f', 'g'} CasADi SX expressions.
        equality: per constraint row, whether it is an equality (FATROP's ``equality``).
        scales: the variables' scales.
        x_index: (N+1, 3n+1) the states' entries in x; u_index: (N, nu) the controls'.
        rows: name -> row indices of g ('effort' (N+1, n), 'interior' (N, n), 'start',
            'goal', 'duration', 'mid_effort' (N, n), 'mid_velocity',
            'mid_acceleration').
        p_index: name -> parameter indices ('weights' (2,), 'inv_effort2' (n,),
            'smoothing' (N,)).
        constraint_rows: constraint name -> place -> (places, m) row indices, the
            places its :meth:`~planner.constraints.Constraint.stage_rows` names ('node',
            'interval'; the tool goal's 'target' and 'target_along', its axis along the
            target's); p_constraint: name -> its parameters, as its
            :meth:`~planner.constraints.Constraint.stage_parameters` took them.
        clearance_rows: the clearance's constraint_rows, 'node' (N+1, m), 'interval'
            (N, w) (empty without obstacles); p_obstacle: its parameters, kind ->
            (count, size) indices.
        n: joints; nx: stage state size; nu: control size.
        solvers: per solver name, what the caller made of it (kept with the NLP).
    """

    structure: StageStructure
    nlp: dict
    equality: list[bool]
    scales: Scales
    x_index: np.ndarray
    u_index: np.ndarray
    rows: dict[str, np.ndarray]
    n: int
    nx: int
    nu: int
    p_index: dict[str, np.ndarray] = field(default_factory=dict)
    constraint_rows: dict = field(default_factory=dict)
    p_constraint: dict = field(default_factory=dict)
    clearance_rows: dict = field(default_factory=dict)
    p_obstacle: dict = field(default_factory=dict)
    solvers: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        return int(self.nlp["x"].shape[0])

    @property
    def ng(self) -> int:
        return len(self.equality)

    @property
    def N(self) -> int:
        return self.structure.N


def _parameters(structure: StageStructure, n: int):
    """The parameter vector's symbol and its index map: the time and torque weights,
    1 / effort limit^2 per joint, the smoothing weights per interval, then each
    constraint's numbers (:meth:`~planner.constraints.Constraint.stage_parameters`)."""
    N, at = structure.N, 0
    index: dict[str, np.ndarray] = {}

    def take(size: int) -> np.ndarray:
        nonlocal at
        out = at + np.arange(size)
        at += size
        return out

    index["weights"], index["inv_effort2"], index["smoothing"] = take(2), take(n), take(N)
    p_constraint = {c.name: c.stage_parameters(structure, take)
                    for c in structure.constraints}
    return ca.SX.sym("p", at), index, p_constraint


def _place_rows(structure: StageStructure, P, p_constraint):
    """The rows the constraints put at a node, over an interval and at the last node:
    ``(node(z), interval(u), end(z))``, each returning [(name, expression, equality)],
    ``z`` a node's scaled (q, qd, qdd) and ``u`` an interval's scaled ``(z_0, T, z_1)``
    (each constraint's :meth:`~planner.constraints.Constraint.stage_rows`: the kernels
    of the IPOPT transcription, with the interval's fraction 1 / N of the duration),
    named ``<constraint>:<place>``."""
    places = [(c.name, *c.stage_rows(structure, P, p_constraint[c.name]))
              for c in structure.constraints]

    def rows(which: int):
        def of(arg) -> list:
            return [(f"{name}:{place}", expr, equality) for name, *fs in places
                    for place, expr, equality in fs[which](arg)]
        return of

    return rows(0), rows(1), rows(2)


def build(structure: StageStructure) -> StageNLP:
    """The stage-form NLP of ``structure`` (see the module's docstring)."""
    from planner.robot import Robot

    model, N, scheme = structure.model, structure.N, structure.scheme
    trapezoidal = scheme == "trapezoidal"
    if not trapezoidal and (structure.constraints or structure.obstacle_kinds
                            or structure.self_collision or structure.goal != "joint"):
        raise ValueError("the stage form has constraint, clearance and tool-target rows "
                         "for the trapezoidal scheme only")
    robot = Robot(model)
    n = model.n
    kernels = build_kernels(model, scheme)  # the IPOPT transcription's scales and kernels
    sc = kernels.scales
    rnea = robot.functions.rnea
    nx, nu = 3 * n + 1, (n if trapezoidal else 4 * n)
    X = [ca.SX.sym(f"x{k}", nx) for k in range(N + 1)]
    U = [ca.SX.sym(f"u{k}", nu) for k in range(N)]
    P, p_index, p_constraint = _parameters(structure, n)
    w_time, w_torque = P[p_index["weights"][0]], P[p_index["weights"][1]]
    inv_effort2 = P[p_index["inv_effort2"]]
    node_rows, interval_rows, end_rows = _place_rows(structure, P, p_constraint)
    w, x_index, u_index = [], np.zeros((N + 1, nx), int), np.zeros((N, nu), int)
    at = 0
    for k in range(N + 1):
        w.append(X[k])
        x_index[k] = at + np.arange(nx)
        at += nx
        if k < N:
            w.append(U[k])
            u_index[k] = at + np.arange(nu)
            at += nu

    def split(xk):
        return xk[:n] * sc.q, xk[n:2 * n] * sc.qd, xk[2 * n:3 * n] * sc.qdd, xk[3 * n]

    g: list = []
    eq: list[bool] = []
    rows: dict[str, list] = {}

    def add(name, expr, equality):
        if expr.shape[0] == 0:
            return
        start = len(eq)
        g.append(expr)
        eq.extend([equality] * expr.shape[0])
        rows.setdefault(name, []).append(np.arange(start, len(eq)))

    def load(tau_scaled):  # sum_i (tau_i / effort_i)^2 under the limits in force
        return ca.dot(tau_scaled**2, ca.DM(sc.tau**2) * inv_effort2)

    fix_start, fix_goal = structure.fixed_accelerations
    # the torque integral's quadrature weights per node (times h): trapezoidal 1/2 at the
    # ends, 1 inside; Simpson 1/6 at the ends, 1/3 inside (and 2/3 at each midpoint)
    ends, inner = (0.5, 1.0) if trapezoidal else (1 / 6, 1 / 3)
    f = w_time * X[0][3 * n]
    for k in range(N):
        q, v, a, T = split(X[k])
        h = T / N
        if trapezoidal:
            da = U[k] * sc.qdd
        else:
            da = ca.vertcat(U[k][2 * n:3 * n] * sc.qdd, U[k][3 * n:] * sc.qdd)
        q1, v1, a1, mid = integrate(scheme, q, v, a, da, h)
        z1 = ca.vertcat(q1 / sc.q, v1 / sc.qd, a1 / sc.qdd)
        add("gap", X[k + 1] - ca.vertcat(z1, T), True)
        if k == 0:
            add("start", X[0][:(3 if fix_start else 2) * n], True)
            if structure.fixed_duration:
                add("duration", X[0][3 * n:], True)
        tau = rnea(q, v, a) / sc.tau
        add("effort", tau, False)
        if structure.torque:
            f += w_torque * (ends if k == 0 else inner) * h * load(tau)
        if trapezoidal:
            if structure.interior:
                add("interior", (v + h * a / 2) / sc.qd, False)
            if structure.smooth:
                f += P[p_index["smoothing"][k]] * ca.sumsqr(U[k])
            # the interval's end is the exact integral of this stage (x_k, u_k), so that
            # rows over interval k are path constraints of stage k
            for name, expr, equality in node_rows(X[k][:3 * n]):
                add(name, expr, equality)
            for name, expr, equality in interval_rows(ca.vertcat(X[k][:3 * n], T, z1)):
                add(name, expr, equality)
        else:
            qm, vm, am = mid
            qm_var, vm_var = U[k][:n] * sc.q, U[k][n:2 * n] * sc.qd
            add("mid_tie", ca.vertcat((qm_var - qm) / sc.q, (vm_var - vm) / sc.qd), True)
            tau_m = rnea(qm_var, vm_var, am) / sc.tau
            add("mid_effort", tau_m, False)
            add("mid_velocity", vm_var / sc.qd, False)
            add("mid_acceleration", am / sc.qdd, False)
            if structure.torque:
                f += w_torque * (2 / 3) * h * load(tau_m)
    q, v, a, T = split(X[N])
    last = 3 if fix_goal else 2
    add("goal", X[N][:last * n] if structure.goal == "joint" else X[N][n:last * n], True)
    tau = rnea(q, v, a) / sc.tau
    add("effort", tau, False)
    if trapezoidal:
        for name, expr, equality in node_rows(X[N][:3 * n]) + end_rows(X[N][:3 * n]):
            add(name, expr, equality)  # a tool goal's rows last
    if structure.torque:
        f += w_torque * ends * (T / N) * load(tau)
    nlp = {"x": ca.vertcat(*w), "p": P, "f": f, "g": ca.vertcat(*g)}
    stacked = {k: np.vstack(v) for k, v in rows.items()}
    constraint_rows: dict[str, dict[str, np.ndarray]] = {c.name: {}
                                                         for c in structure.constraints}
    for key in [k for k in stacked if ":" in k]:  # each constraint's, by place
        name, place = key.split(":")
        constraint_rows[name][place] = stacked.pop(key)
    return StageNLP(structure, nlp, eq, sc, x_index, u_index, stacked, n, nx, nu,
                    p_index, constraint_rows, p_constraint,
                    constraint_rows.get("clearance", {}), p_constraint.get("clearance", {}))


@dataclass
class StageNumbers:
    """The bounds and parameters of one solve of a stage-form NLP."""

    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    p: np.ndarray


def numbers(stage: StageNLP, *, lower, upper, velocity, acceleration, effort,
            start: tuple, goal: tuple, duration: float | None, fixed: bool,
            weights: tuple[float, float], effort_weight: np.ndarray | None = None,
            smoothing: np.ndarray | None = None,
            node_factors: dict[str, np.ndarray] | None = None,
            ) -> StageNumbers:
    """The bounds and parameters of one problem in ``stage`` (those of the constraints
    of :mod:`planner.constraints`, the tool goal's and the clearance's included, are
    filled in by each constraint,
    :func:`planner.collocation.nlp.constraints.fill_constraint_numbers`).

    Args:
        lower, upper, velocity, acceleration, effort: the limits in force, each (n,).
        start, goal: (positions, velocities[, accelerations]) of the ends, each (n,);
            the accelerations where the structure fixes them, the goal's positions
            unused for a tool target.
        duration: an upper bound on the duration, or the fixed duration (``fixed``).
        weights: (time, torque) weights, already multiplied by any objective scale.
        effort_weight: (n,) the torque term's 1 / effort^2 (default: of ``effort``).
        smoothing: (N,) weights of the smoothing term (trapezoidal, minimum time).
        node_factors: kind -> (N+1, n) fractions of each limit enforced at the nodes
            (default 1; see :class:`planner.collocation.bounds.PointFactors`).
    """
    s, n, N = stage.scales, stage.n, stage.structure.N
    ones = np.ones((N + 1, n))
    f = node_factors or {}
    fp, fv, fa, fe = (f.get(k, ones) for k in ("position", "velocity", "acceleration",
                                               "effort"))
    lbx = np.full(stage.size, -np.inf)
    ubx = np.full(stage.size, np.inf)
    mid, half = range_middle(lower, upper)  # (a continuous joint: 0, inf, no bound)
    # inside the range by the IPOPT transcription's margin (a range is a hard stop)
    half = np.where(np.isfinite(half), half * fp * (1.0 - POSITION_MARGIN), np.inf)
    xi = stage.x_index
    lbx[xi[:, :n]] = (mid - half) / s.q
    ubx[xi[:, :n]] = (mid + half) / s.q
    lbx[xi[:, n:2 * n]], ubx[xi[:, n:2 * n]] = -velocity * fv / s.qd, velocity * fv / s.qd
    a = acceleration * fa / s.qdd
    lbx[xi[:, 2 * n:3 * n]], ubx[xi[:, 2 * n:3 * n]] = -a, a
    lbx[xi[:, 3 * n]] = T_MIN
    ubx[xi[:, 3 * n]] = T_MAX if (duration is None or fixed) else duration
    lbg, ubg = np.zeros(stage.ng), np.zeros(stage.ng)
    r = stage.rows
    e = effort * fe / s.tau
    lbg[r["effort"]], ubg[r["effort"]] = -e, e
    if "interior" in r:
        vi = velocity * np.minimum(fv[:-1], fv[1:]) / s.qd
        lbg[r["interior"]], ubg[r["interior"]] = -vi, vi
    if "mid_effort" in r:
        lbg[r["mid_effort"]], ubg[r["mid_effort"]] = -effort / s.tau, effort / s.tau
        lbg[r["mid_velocity"]], ubg[r["mid_velocity"]] = -velocity / s.qd, velocity / s.qd
        am = acceleration / s.qdd
        lbg[r["mid_acceleration"]], ubg[r["mid_acceleration"]] = -am, am
    units = (s.q, s.qd, s.qdd)
    fix_start, fix_goal = stage.structure.fixed_accelerations
    tool_goal = stage.structure.goal != "joint"
    for name, values, fix, skip, node in (("start", start, fix_start, 0, 0),
                                          ("goal", goal, fix_goal, int(tool_goal), N)):
        parts = range(skip, 3 if fix else 2)
        value = np.concatenate([np.asarray(values[i], float) / units[i] for i in parts])
        lbg[r[name].ravel()] = ubg[r[name].ravel()] = value
        # what the equalities fix is not bounded too (as the IPOPT transcription's fixed
        # variables): a tightened bound would cut off a start or goal on a limit
        fixed_part = xi[node, skip * n:(3 if fix else 2) * n]
        lbx[fixed_part], ubx[fixed_part] = -np.inf, np.inf
    if fixed:
        lbg[r["duration"].ravel()] = ubg[r["duration"].ravel()] = duration
    p = np.zeros(stage.nlp["p"].shape[0])
    pi = stage.p_index
    p[pi["weights"]] = weights
    p[pi["inv_effort2"]] = 1.0 / effort**2 if effort_weight is None else effort_weight
    if smoothing is not None:
        p[pi["smoothing"]] = smoothing
    return StageNumbers(lbx, ubx, lbg, ubg, p)


def point(stage: StageNLP, T: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
          mid: tuple | None = None) -> np.ndarray:
    """A decision vector from node values (N+1, n) over the duration ``T`` (and, for
    Hermite–Simpson, the midpoints' (q, qd, qdd), each (N, n))."""
    s = stage.scales
    x = np.zeros(stage.size)
    x[stage.x_index] = np.hstack([q / s.q, qd / s.qd, qdd / s.qdd,
                                  np.full((len(q), 1), T)])
    da = np.diff(qdd, axis=0) / s.qdd
    if stage.structure.scheme == "trapezoidal":
        x[stage.u_index] = da
    else:
        qm, vm, am = mid
        x[stage.u_index] = np.hstack([qm / s.q, vm / s.qd, (am - qdd[:-1]) / s.qdd, da])
    return x


def read(stage: StageNLP, x: np.ndarray) -> Solution:
    """The solution ``x`` in physical units (uniform mesh over the duration)."""
    s, n, N = stage.scales, stage.n, stage.structure.N
    z = x[stage.x_index]
    T = float(z[0, 3 * n])
    t = np.linspace(0.0, T, N + 1)
    q, qd, qdd = z[:, :n] * s.q, z[:, n:2 * n] * s.qd, z[:, 2 * n:3 * n] * s.qdd
    if stage.structure.scheme == "trapezoidal":
        empty = np.zeros((0, n))
        return Solution(np.array([T]), t, np.zeros(0), q, qd, qdd, empty, empty, empty)
    u = x[stage.u_index]
    am = qdd[:-1] + u[:, 2 * n:3 * n] * s.qdd
    return Solution(np.array([T]), t, t[:-1] + 0.5 * np.diff(t), q, qd, qdd,
                    u[:, :n] * s.q, u[:, n:2 * n] * s.qd, am)
