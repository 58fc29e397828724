r"""Minimum-time joint-space motion with the jerk as a piecewise-constant control.

On ``N`` equal intervals of a free duration ``T`` (``h = T / N``) the states are the
joint positions, velocities and accelerations ``x_k = (q_k, qd_k, qdd_k)`` at the nodes
and the control is the jerk ``u_k``, constant on interval k and integrated exactly:

.. math::
    q_{k+1} &= q_k + \dot q_k h + \ddot q_k h^2/2 + u_k h^3/6, \\
    \dot q_{k+1} &= \dot q_k + \ddot q_k h + u_k h^2/2, \qquad
    \ddot q_{k+1} = \ddot q_k + u_k h .

So ``q(t)`` is a C2 piecewise cubic: the exported accelerations are continuous, the jerk
bound ``|u_k| <= J`` holds at every instant and the acceleration bound, on the linear
``qdd``, at every instant too (both are bounds of the decision variables). Velocity and
position bounds also hold at every instant: on each interval the quadratic ``qd`` and
the cubic ``q`` lie in the convex hull of their Bernstein coefficients,

.. math::
    \dot q:\ (\dot q_k,\ \dot q_k + \ddot q_k h/2,\ \dot q_{k+1}), \qquad
    q:\ (q_k,\ q_k + \dot q_k h/3,\ q_k + 2\dot q_k h/3 + \ddot q_k h^2/6,\ q_{k+1}),

which are constrained within the bounds (sufficient, and tight as ``h -> 0``). Efforts
``tau = rnea(q, qd, qdd)`` and the effort rate ``d tau/dt``
(:func:`planner.jerk.usage.effort_rate_expr`, with the interval's own jerk) are
constrained at check points: both ends of each interval and ``checks`` evenly spaced
interior points. The motion starts and ends at rest with zero acceleration unless end
velocities and accelerations are given. With via points there is one phase per via
point and one to the goal, each of free duration with its share of the intervals; a
via point fixes the positions at its node or (a tool target) the tool's position and
approach axis there. The objective is ``time_weight T + torque_weight E``, ``E`` the
integral of ``sum_i (tau_i / effort_i)^2`` by the quadrature of the check points.

The exact piecewise cubic is checked on a dense grid; an effort or effort-rate limit
exceeded between check points is tightened by its excess and the problem re-solved from
the last solution.

The initial guess (``guess='seven_segment'``, the default) moves every joint along one
seven-segment profile (:mod:`planner.profiles.seven_segment`) of unit limits, slowed
until each joint is within its own velocity, acceleration and jerk limits: kinematically
feasible, the efforts unchecked, and cheap. ``guess='retime'`` is the jerk-limited
time-optimal timing of the straight joint line (:func:`planner.jerk.retime.retime_jerk`,
under the same limits): a feasible point, for motions that the efforts limit most; it
costs a solve of its own (on the reference motion of Chula 2 both reach the same minimum
time to 1e-5).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.interpolate import PPoly

from planner import interrupts
from planner.dynamics import tool_transform_expr
from planner.errors import InputError, NoSolutionError
from planner.jerk.margins import initial_factors, positive_bounds, tighten
from planner.jerk.usage import JerkUsage, dense_jerk_samples, effort_rate_expr, jerk_usage
from planner.limits import Limits
from planner.profiles.seven_segment import seven_segment
from planner.robot import Robot
from planner.trajectory import LimitUsage, Samples, Trajectory, compute_limit_usage

DENSE = 20
MAX_ROUNDS = 4
CHECKED = ("effort", "effort_rate")  # constrained at check points only


@dataclass(eq=False)
class JerkPlanStats:
    """Outcome of :func:`plan_jerk`.

    Attributes:
        duration: the minimum time [s]; guess_duration: that of the initial guess [s].
        status: IPOPT's return status of the last solve; iterations: all solves together;
        solves: IPOPT solves (1 when no limit needed tightening); intervals: N.
        usage: dense-grid usage of position, velocity, acceleration and effort limits.
        jerk_usage: dense-grid usage of the jerk and (when given) effort-rate limits.
        times: node times [s], shape (N+1,); q, qd, qdd: states at the nodes, (N+1, n);
            u: jerk on each interval, (N, n).
        build_time, solve_time: wall times [s]; notes: what was done.
        objective: the objective's value at the solution (T for minimum time).
        target_times: when each via point, then the goal, is reached [s].
    """

    duration: float
    guess_duration: float
    status: str
    iterations: int
    solves: int
    intervals: int
    usage: LimitUsage
    jerk_usage: JerkUsage
    times: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    u: np.ndarray
    build_time: float
    solve_time: float
    notes: list[str] = field(default_factory=list)
    objective: float | None = None
    target_times: tuple[float, ...] = ()



def seven_segment_guess(q_start: np.ndarray, q_goal: np.ndarray, velocity, acceleration,
                        jerk, N: int, duration: float | None = None):
    """Every joint on one unit seven-segment shape, slowed to the slowest joint's limits
    (or to ``duration`` [s] when that is longer): (T, q, qd, qdd, u) on N equal intervals
    ((N+1, n) states, (N, n) jerks)."""
    D = q_goal - q_start
    unit = seven_segment(1.0, 1.0, 1.0, 1.0)
    with np.errstate(divide="ignore"):
        c = max(1e-6, float(np.max(np.concatenate([
            np.abs(D) / velocity, np.sqrt(np.abs(D) / acceleration),
            np.cbrt(np.abs(D) / jerk)]))))
    if duration is not None:
        c = max(c, duration / unit.duration)
    T = c * unit.duration
    t = np.linspace(0.0, T, N + 1)
    p, v, a, _ = unit.evaluate(t / c)
    q = q_start + np.outer(p, D)
    qd, qdd = np.outer(v / c, D), np.outer(a / c**2, D)
    u = np.diff(qdd, axis=0) / (T / N)
    return T, q, qd, qdd, u


class _Collocation:
    """The NLP for one robot, mesh and set of check points."""

    def __init__(self, robot: Robot, N: int, checks: int, with_rate: bool,
                 weights: tuple[float, float] = (1.0, 0.0),
                 effort: np.ndarray | None = None, tools=(),
                 phases: tuple[int, ...] | None = None) -> None:
        n = robot.n
        self.N, self.n = N, n
        phases = (N,) if phases is None else tuple(phases)
        P = self.P = len(phases)
        self.phases = phases
        q, qd, qdd, u = (ca.SX.sym(name, n) for name in ("q", "qd", "qdd", "u"))
        rows = [robot.functions.rnea(q, qd, qdd)]
        self.kinds = ["effort"]
        if with_rate:
            rows.append(effort_rate_expr(robot.functions.rnea, q, qd, qdd, u))
            self.kinds.append("effort_rate")
        point = ca.Function("point", [q, qd, qdd, u], [ca.vertcat(*rows)])
        theta = np.linspace(0.0, 1.0, checks + 2)
        self.points = N * len(theta)

        self.p = ca.MX.sym("p", 1 + 4 * n)  # scales of T, q, qd, qdd, u
        self.nz = P + 3 * n * (N + 1) + n * N
        z = self.z = ca.MX.sym("z", self.nz)
        sc = [self.p[1 + m * n:1 + (m + 1) * n] for m in range(4)]
        X = ca.reshape(z[P:P + 3 * n * (N + 1)], 3 * n, N + 1)
        Q, QD, QDD = (X[m * n:(m + 1) * n, :] * ca.repmat(sc[m], 1, N + 1) for m in range(3))
        U = ca.reshape(z[P + 3 * n * (N + 1):], n, N) * ca.repmat(sc[3], 1, N)
        # interval lengths: phase p (a duration T_p of its own) has phases[p] equal intervals
        H = ca.horzcat(*(ca.repmat(z[k] * self.p[0] / m, 1, m) for k, m in enumerate(phases)))
        h = ca.repmat(H, n, 1)  # (n, N)
        dyn = [Q[:, 1:] - (Q[:, :-1] + QD[:, :-1] * h + QDD[:, :-1] * h**2 / 2
                           + U * h**3 / 6),
               QD[:, 1:] - (QD[:, :-1] + QDD[:, :-1] * h + U * h**2 / 2),
               QDD[:, 1:] - (QDD[:, :-1] + U * h)]
        dyn = [d / ca.repmat(sc[m], 1, N) for m, d in enumerate(dyn)]
        Ps = [[], [], [], []]
        for th in theta:
            d = th * h
            Ps[0].append(Q[:, :-1] + QD[:, :-1] * d + QDD[:, :-1] * d**2 / 2 + U * d**3 / 6)
            Ps[1].append(QD[:, :-1] + QDD[:, :-1] * d + U * d**2 / 2)
            Ps[2].append(QDD[:, :-1] + U * d)
            Ps[3].append(U)
        values = point.map(self.points, "serial")(*(ca.horzcat(*P) for P in Ps))
        # interior Bernstein coefficients of qd (one) and q (two) on each interval
        vel_hull = (QD[:, :-1] + QDD[:, :-1] * h / 2) / ca.repmat(sc[1], 1, N)
        pos_hull = ca.vertcat(Q[:, :-1] + QD[:, :-1] * h / 3,
                              Q[:, :-1] + 2 * QD[:, :-1] * h / 3 + QDD[:, :-1] * h**2 / 6)
        g = ca.vertcat(*(ca.vec(d) for d in dyn), ca.vec(vel_hull), ca.vec(pos_hull),
                       ca.vec(values))
        # tool targets: (node, position (3,), frame (9,) or None) each
        self.tools = tuple(tools)
        self.tool_rows: list[bool] = []  # per row: an inequality (along the axis, >= 0)
        if self.tools:
            q_sym = ca.SX.sym("q", n)
            fk = ca.Function("tool", [q_sym], [tool_transform_expr(robot.model, q_sym)])
        rows_tool = []
        for node, position, frame in self.tools:
            world_T_tool = fk(Q[:, node])
            rows_tool.append(world_T_tool[:3, 3] - ca.DM(position))
            self.tool_rows += [False] * 3
            if frame is not None:  # the approach axis along b: normal parts 0, along b > 0
                a = world_T_tool[:3, :3] @ ca.DM(robot.model.tool_axis_vector)
                rows_tool += [ca.dot(ca.DM(frame[i:i + 3]), a) for i in (0, 3, 6)]
                self.tool_rows += [False, False, True]
        if P > 1:
            rows_tool.append(ca.sum1(z[:P]))  # the whole duration / its scale
        g = ca.vertcat(g, *rows_tool)
        self.n_tool = len(self.tool_rows)
        time_weight, torque_weight = weights
        f = time_weight * ca.sum1(z[:P])  # T / its scale
        if torque_weight:
            # integral of sum_i (tau_i / effort_i)^2 dt by the quadrature of the check
            # points (Simpson's rule with one interior point, else the trapezoid rule)
            quad = (np.array([1.0, 4.0, 1.0]) / 6 if checks == 1 else
                    np.diff(theta, prepend=0.0) / 2 + np.diff(theta, append=1.0) / 2)
            load = ca.sum1((values[:n, :] / ca.DM(effort)) ** 2)  # (1, points)
            load = ca.reshape(load, N, len(theta))  # column m: check point m of every interval
            self.energy = ca.Function("energy", [z, self.p], [ca.mtimes(
                H, ca.mtimes(load, ca.DM(quad)))])
            f = f + torque_weight * self.energy(z, self.p) / self.p[0]
        self.n_dyn = 3 * n * N
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.max_iter": 3000, "ipopt.tol": 1e-6, "ipopt.constr_viol_tol": 1e-9,
                "ipopt.acceptable_tol": 1e-4, "ipopt.mu_strategy": "monotone",
                "ipopt.mu_init": 1e-2}
        if with_rate:  # exact second derivatives of d tau/dt cost more than they save
            opts["ipopt.hessian_approximation"] = "limited-memory"
        self.solver = ca.nlpsol("jerk_collocation", "ipopt",
                                {"x": z, "p": self.p, "f": f, "g": g}, opts)

    def solve(self, z0, scales, q_start, q_goal, box: dict[str, np.ndarray],
              rows: dict[str, tuple[np.ndarray, np.ndarray]], end_rates=None,
              duration: tuple[float, float] = (1e-6, np.inf), fixed=()):
        """Solve from ``z0``; ``box``: position (lower, upper), |qd|, |qdd|, |u| bounds,
        everywhere; ``rows``: (lo, hi) of each kind checked at the check points;
        ``scales``: (1 + 4 n,); ``end_rates``: ((qd, qdd) at the start, at the goal),
        default zero; ``duration``: the range of T [s]; ``fixed``: (node, positions) of
        the joint-space via points (their velocities and accelerations are free)."""
        n, N = self.n, self.N
        sc = [scales[1 + m * n:1 + (m + 1) * n] for m in range(4)]
        lo_x = np.zeros((3 * n, N + 1))
        hi_x = np.zeros((3 * n, N + 1))
        lo_x[:n], hi_x[:n] = (box["lower"] / sc[0])[:, None], (box["upper"] / sc[0])[:, None]
        lo_x[n:2 * n] = (-box["velocity"] / sc[1])[:, None]
        hi_x[n:2 * n] = (box["velocity"] / sc[1])[:, None]
        lo_x[2 * n:], hi_x[2 * n:] = (-box["acceleration"] / sc[2])[:, None], (
            box["acceleration"] / sc[2])[:, None]
        zero = (np.zeros(n), np.zeros(n))
        for col, qe, (qd_e, qdd_e) in zip((0, N), (q_start, q_goal), end_rates or (zero, zero),
                                          strict=True):
            lo_x[:n, col] = hi_x[:n, col] = qe / sc[0]
            lo_x[n:2 * n, col] = hi_x[n:2 * n, col] = qd_e / sc[1]
            lo_x[2 * n:, col] = hi_x[2 * n:, col] = qdd_e / sc[2]
        for node, _, _ in self.tools:  # a tool target's positions are free within the range
            lo_x[:n, node], hi_x[:n, node] = box["lower"] / sc[0], box["upper"] / sc[0]
        for node, qv in fixed:
            lo_x[:n, node] = hi_x[:n, node] = np.asarray(qv, float) / sc[0]
        lo_u = np.repeat((-box["jerk"] / sc[3])[:, None], N, axis=1)
        P = self.P
        t_lo, t_hi = ((duration[0], duration[1]) if P == 1 else (1e-6, np.inf))
        lbx = np.concatenate([np.full(P, t_lo / scales[0]), lo_x.ravel(order="F"),
                              lo_u.ravel(order="F")])
        ubx = np.concatenate([np.full(P, t_hi / scales[0]), hi_x.ravel(order="F"),
                              (-lo_u).ravel(order="F")])
        lo_p = np.concatenate([rows[k][0] for k in self.kinds])
        hi_p = np.concatenate([rows[k][1] for k in self.kinds])
        v = np.tile(box["velocity"] / sc[1], N)
        lo_q = np.tile(np.concatenate([box["lower"], box["lower"]]), N)
        hi_q = np.tile(np.concatenate([box["upper"], box["upper"]]), N)
        lo_tool, hi_tool = np.zeros(self.n_tool), np.zeros(self.n_tool)
        hi_tool[np.array(self.tool_rows, bool)] = np.inf
        if P > 1:
            lo_tool = np.append(lo_tool, duration[0] / scales[0])
            hi_tool = np.append(hi_tool, duration[1] / scales[0])
        lbg = np.concatenate([np.zeros(self.n_dyn), -v, lo_q, np.tile(lo_p, self.points),
                              lo_tool])
        ubg = np.concatenate([np.zeros(self.n_dyn), v, hi_q, np.tile(hi_p, self.points),
                              hi_tool])
        with interrupts.noted():  # a signal is not turned into a solver status
            sol = self.solver(x0=z0, p=scales, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        self.value = float(sol["f"])
        return np.asarray(sol["x"]).ravel(), self.solver.stats()


def retime_guess(robot: Robot, q_start, q_goal, limits: Limits, jerk, effort_rate, N: int):
    """The jerk-limited retiming of the straight joint line, sampled on N equal intervals:
    (T, q, qd, qdd, u)."""
    from planner.jerk.retime import retime_jerk
    from planner.retime.path import build_path

    path, _ = build_path(np.vstack([q_start, q_goal]), limits, robot.joint_names)
    traj, _ = retime_jerk(robot, path, limits.lower, limits.upper, limits.velocity,
                          limits.acceleration, limits.effort, jerk, effort_rate,
                          intervals=max(N, 20))
    t = np.linspace(0.0, traj.duration, N + 1)
    smp = traj.evaluate(t)
    qdd = smp.qdd
    qdd[[0, -1]] = 0.0
    return traj.duration, smp.q, smp.qd, qdd, np.diff(qdd, axis=0) / (t[1] - t[0])


def _pack(T, q, qd, qdd, u, scales, n):
    """z from phase durations ``T`` (a number or one per phase) and the states."""
    sc = [scales[1 + m * n:1 + (m + 1) * n] for m in range(4)]
    X = np.hstack([q / sc[0], qd / sc[1], qdd / sc[2]])  # (N+1, 3n): node-major
    return np.concatenate([np.atleast_1d(T) / scales[0], X.ravel(), (u / sc[3]).ravel()])


def _unpack(z, scales, n, N, P: int = 1):
    """(phase durations (P,), q, qd, qdd, u) from z."""
    sc = [scales[1 + m * n:1 + (m + 1) * n] for m in range(4)]
    T = z[:P] * scales[0]
    X = z[P:P + 3 * n * (N + 1)].reshape(N + 1, 3 * n)
    q, qd, qdd = (X[:, m * n:(m + 1) * n] * sc[m] for m in range(3))
    u = z[P + 3 * n * (N + 1):].reshape(N, n) * sc[3]
    return T, q, qd, qdd, u


def node_times(T, phases) -> np.ndarray:
    """Node times [s], shape (N+1,), of phases of durations ``T`` with ``phases`` equal
    intervals each."""
    t, start = [np.zeros(1)], 0.0
    for Tp, m in zip(T, phases, strict=True):
        t.append(start + Tp * np.arange(1, m + 1) / m)
        start += Tp
    return np.concatenate(t)


def cubic_trajectory(t, q, qd, qdd, u) -> PPoly:
    """The exact piecewise cubic of the states and jerks, a vector-valued PPoly."""
    c = np.stack([u / 6, qdd[:-1] / 2, qd[:-1], q[:-1]])  # (4, N, n)
    return PPoly(c, t, extrapolate=True)


def plan_jerk(robot: Robot, q_start, q_goal, lower, upper, velocity, acceleration, effort,
              jerk, effort_rate=None, *, intervals: int = 50, checks: int = 1,
              guess: str = "seven_segment", max_rounds: int = MAX_ROUNDS,
              qd_start=None, qd_goal=None, qdd_start=None, qdd_goal=None,
              duration: float | None = None, fixed_duration: bool = False,
              time_weight: float = 1.0, torque_weight: float = 0.0,
              goal_tool=None, via=()) -> tuple[Trajectory, JerkPlanStats]:
    """Minimum-time motion from ``q_start`` to ``q_goal`` under jerk and, optionally,
    effort-rate limits (see the module docstring); by default from rest to rest with zero
    acceleration at both ends, and the objective ``T``.

    Args:
        robot: the arm.
        q_start, q_goal: joint positions [rad or m], shape (n,).
        lower, upper: position bounds, shape (n,).
        velocity, acceleration, effort: |qd|, |qdd|, |tau| bounds, shape (n,) (inf: none).
        jerk: |qddd| bounds [rad/s^3 or m/s^3], shape (n,), finite.
        effort_rate: |d tau/dt| bounds [N m/s or N/s], shape (n,), or None.
        intervals: N; checks: interior check points per interval.
        guess: 'seven_segment' or 'retime' (see the module docstring).
        max_rounds: solves with tightened limits before giving up.
        qd_start, qd_goal, qdd_start, qdd_goal: velocities and accelerations at the ends,
            shape (n,) each (None: zero).
        duration: an upper bound of T [s], or the fixed T with ``fixed_duration``.
        time_weight, torque_weight: the objective ``time_weight T + torque_weight
            integral sum_i (tau_i / effort_i)^2 dt`` (the integral by Simpson's rule on
            the check points); minimum torque is (0, 1) with a fixed duration.
        goal_tool: a tool target for the goal, (position (3,) [m], unit axis (3,) or
            None), or None; ``q_goal`` is then the initial guess of the goal's joint
            positions (an inverse kinematics solution) and the final positions are free.
        via: points to pass in order at free times, each (positions (n,), tool) with
            tool None (the positions are passed) or (position (3,), axis (3,) or None)
            (the positions are a guess); velocities and accelerations there are free.
            The intervals are shared out evenly between the phases.

    Returns:
        (trajectory, stats): the exact piecewise cubic (scheme 'jerk_collocation', node
        times at the mesh) and the solve's statistics and dense-grid usage.

    Raises:
        InputError: malformed bounds, ends or options.
        NoSolutionError: IPOPT fails, or a limit is still exceeded on the dense grid
            after ``max_rounds`` solves.
    """
    n, N = robot.n, int(intervals)
    if N != intervals or N < 2:
        raise InputError(f"must be an integer >= 2, got {intervals}", key="intervals")
    if int(checks) != checks or checks < 0:
        raise InputError(f"must be an integer >= 0, got {checks}", key="checks")
    ends = []
    for name, qe in (("start", q_start), ("goal", q_goal)):
        qe = np.asarray(qe, float).reshape(-1)
        if qe.shape != (n,) or not np.all(np.isfinite(qe)):
            raise InputError(f"must be {n} finite positions", key=f"{name}.positions")
        ends.append(qe)
    limits = Limits(np.asarray(lower, float), np.asarray(upper, float),
                    positive_bounds("velocity", velocity, n),
                    positive_bounds("acceleration", acceleration, n),
                    positive_bounds("effort", effort, n))
    J = positive_bounds("jerk", jerk, n)
    if not np.all(np.isfinite(J)):
        raise InputError("must be finite for every joint (the jerk is the control)",
                         key="limits.jerk")
    rate = None if effort_rate is None else positive_bounds("effort_rate", effort_rate, n)
    for name, qe in zip(("start", "goal"), ends, strict=True):
        if not np.all(limits.contains(qe)):
            raise InputError("outside the joint range", key=f"{name}.positions")

    if guess not in ("retime", "seven_segment"):
        raise InputError(f"must be 'retime' or 'seven_segment', got {guess!r}", key="guess")
    via = list(via)
    P = len(via) + 1
    if N < 2 * P:
        raise InputError(f"needs at least {2 * P} intervals (2 per phase), got {N}",
                         key="intervals")
    if via and guess == "retime":
        raise InputError("the retimed guess is for motions without via points", key="guess")
    phases = tuple(N // P + (1 if k < N % P else 0) for k in range(P))
    nodes = np.cumsum(phases)  # the node of each via point, then the goal's
    via_q = []
    for i, (qv, _) in enumerate(via):
        qv = np.asarray(qv, float).reshape(-1)
        if qv.shape != (n,) or not np.all(np.isfinite(qv)):
            raise InputError(f"must be {n} finite positions", key=f"via[{i}].positions")
        via_q.append(qv)
    end_rates = []
    for name, qd_e, qdd_e in (("start", qd_start, qdd_start), ("goal", qd_goal, qdd_goal)):
        pair = []
        for what, value in (("velocities", qd_e), ("accelerations", qdd_e)):
            arr = np.zeros(n) if value is None else np.asarray(value, float).reshape(-1)
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise InputError(f"must be {n} finite numbers", key=f"{name}.{what}")
            pair.append(arr)
        end_rates.append(tuple(pair))
    if fixed_duration and duration is None:
        raise InputError("a fixed duration needs a value [s]", key="duration")
    if duration is not None and not duration > 0:
        raise InputError(f"must be greater than zero, got {duration}", key="duration")
    if not (time_weight >= 0 and torque_weight >= 0 and time_weight + torque_weight > 0):
        raise InputError("the weights must not be negative, and one must be positive",
                         key="objective")
    if time_weight == 0 and not fixed_duration:
        raise InputError("without a time weight the duration must be fixed", key="duration")
    t_range = ((duration, duration) if fixed_duration else
               (1e-6, np.inf if duration is None else duration))
    started = time.perf_counter()
    if guess == "retime":
        initial = retime_guess(robot, ends[0], ends[1], limits, J, rate, N)
    elif P == 1:
        initial = seven_segment_guess(ends[0], ends[1], limits.velocity,
                                      limits.acceleration, J, N,
                                      duration if fixed_duration else None)
    else:  # rest to rest between successive points, phase by phase
        points = [ends[0], *via_q, ends[1]]
        pieces = [seven_segment_guess(points[k], points[k + 1], limits.velocity,
                                      limits.acceleration, J, phases[k]) for k in range(P)]
        Ts = np.array([pc[0] for pc in pieces])
        if fixed_duration and Ts.sum() < duration:
            Ts = Ts * duration / Ts.sum()
            pieces = [seven_segment_guess(points[k], points[k + 1], limits.velocity,
                                          limits.acceleration, J, phases[k], Ts[k])
                      for k in range(P)]
        initial = (np.array([pc[0] for pc in pieces]),
                   *(np.vstack([pieces[0][m]] + [pc[m][1:] for pc in pieces[1:]])
                     for m in (1, 2, 3)),
                   np.vstack([pc[4] for pc in pieces]))
    finite = np.isfinite
    acc_scale = np.where(finite(limits.acceleration), limits.acceleration,
                         np.maximum(np.max(np.abs(initial[3]), axis=0), 1.0))
    vel_scale = np.where(finite(limits.velocity), limits.velocity, 1.0)
    guess_T = float(np.sum(initial[0]))
    scales = np.concatenate([[guess_T], np.ones(n), vel_scale, acc_scale, J])
    z = _pack(*initial, scales, n)
    from planner.collocation.bounds import axis_frame

    tools, fixed = [], []
    for node, (_, target) in zip(nodes, [*via, (None, goal_tool)], strict=True):
        if target is not None:
            position, axis = target
            tools.append((int(node), np.asarray(position, float),
                          None if axis is None else axis_frame(axis)))
    for node, qv, (_, target) in zip(nodes, via_q, via, strict=False):
        if target is None:
            fixed.append((int(node), qv))
    problem = _Collocation(robot, N, int(checks), rate is not None,
                           (float(time_weight), float(torque_weight)), limits.effort, tools,
                           phases)
    build_time = time.perf_counter() - started

    true = {"velocity": limits.velocity, "effort": limits.effort, "acceleration":
            limits.acceleration, "jerk": J}
    if rate is not None:
        true["effort_rate"] = rate
    factors = initial_factors(true, n)
    notes: list[str] = []
    iterations = 0
    solve_started = time.perf_counter()
    for solves in range(1, max_rounds + 1):
        b = {k: true[k] * factors[k] for k in true}
        b["lower"], b["upper"] = limits.lower, limits.upper
        rows = {k: (-b[k], b[k]) for k in CHECKED if k in b}
        z, st = problem.solve(z, scales, ends[0], ends[1], b, rows, end_rates, t_range, fixed)
        iterations += int(st.get("iter_count", 0))
        status = str(st.get("return_status"))
        if not st.get("success", False):
            raise NoSolutionError(f"the jerk-limited collocation did not converge: IPOPT "
                                  f"{status} after {iterations} iterations")
        T_phases, q, qd, qdd, u = _unpack(z, scales, n, N, P)
        t = node_times(T_phases, phases)
        T = t[-1]
        pq = cubic_trajectory(t, q, qd, qdd, u)
        dense = dense_jerk_samples(pq, DENSE)
        tau = robot.rnea_batch(dense.q, dense.qd, dense.qdd)
        usage = compute_limit_usage(Samples(dense.t, dense.q, dense.qd, dense.qdd, tau),
                                    limits, DENSE)
        jusage = jerk_usage(dense, robot, J, rate)
        used = {k: (usage.usage[k] if k in usage.usage else jusage.usage[k]) for k in true}
        if not tighten(factors, used, robot.joint_names, solves, notes):
            break
    else:
        raise NoSolutionError(f"the jerk-limited collocation still exceeds a limit on the "
                              f"dense grid after {max_rounds} solves (worst usage "
                              f"{max(usage.worst, jusage.worst):.6g})")
    traj = Trajectory(robot, pq, pq.derivative(1), pq.derivative(2),
                      scheme="jerk_collocation", node_times=t)
    stats = JerkPlanStats(
        duration=float(T), guess_duration=guess_T, status=status,
        iterations=iterations, solves=solves, intervals=N, usage=usage, jerk_usage=jusage,
        times=t, q=q, qd=qd, qdd=qdd, u=u, build_time=build_time,
        solve_time=time.perf_counter() - solve_started, notes=notes,
        objective=problem.value * float(scales[0]), target_times=tuple(float(t[k])
                                                                        for k in nodes))
    return traj, stats


__all__ = ["JerkPlanStats", "plan_jerk", "retime_guess", "seven_segment_guess"]
