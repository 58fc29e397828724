r"""Clearance constraints of the collocation NLP: at every collocation point, and a
guaranteed bound between consecutive points.

The entries are every moving link shape against every obstacle, then the
self-collision pairs (the model's :class:`~planner.geometry.LinkGeometry`). Per kind of
obstacle (sphere, capsule, box, half-space) and for the self pairs, three blocks are
added, their rows after every other row of the NLP:

- ``clear_node`` / ``clear_mid``: ``c(q) / UNIT`` at every node and (Hermite–Simpson)
  midpoint, bounded below by the margin;
- ``clear_interval``: on every interval, for each of its pieces (:data:`PIECES`: two
  or four equal pieces for Hermite–Simpson, whose ends are the nodes, the midpoint and
  the interpolant's positions at the quarter points; half as many for trapezoidal), the
  lower bound of the clearance over the piece

  .. math:: \underline c = \tfrac12 \left(c_0 + c_1 - W \, D\right), \qquad
            D_i \ge \int_{sub} |\dot q_i| \, dt,

  bounded below by the margin. ``W`` is :attr:`Clearances.speed_weights` (no point of
  an entry's shapes approaches the other faster than ``W |qd|``, so the clearance
  changes by at most ``W D`` over the sub-interval: from either end it can fall by no
  more than the travel to that end, and the two cones meet no lower than the bound).
  ``D_i`` bounds the travel of joint i along the scheme's own interpolant: its velocity
  is a polynomial with Bernstein coefficients ``b_k`` (``Scheme.velocity_bernstein``,
  split for each piece by de Casteljau's rule), and since
  ``|sum_k b_k B_k| <= sum_k |b_k| B_k`` and each of the K basis polynomials integrates
  to ``s / K``, ``D_i = s / K sum_k sqrt(b_k^2 + e^2)`` (``e`` = VELOCITY_FLOOR: a
  smooth upper bound of ``|b_k|`` with exact derivatives). Requiring it on every
  sub-interval certifies the interpolant's clearance everywhere (up to IPOPT's
  constraint tolerance), not only at the points. A sum of smooth absolute values is
  both tighter than the interval's largest speed times its length and much easier on
  IPOPT than a smoothed maximum (which, as an 8-norm, took the thin-pin test case from
  65 to about 1500 iterations).

The obstacles are parameters of the built NLP: each copy of a kind's kernels takes one
obstacle's numbers (:func:`planner.geometry.obstacle_parameters`) from the parameter
vector, so the kernels depend on the model and scheme alone (and are compiled once into
the kernel cache, :func:`planner.collocation.nlp.compiled.compiled_clearance`), and the
structure key holds only how many obstacles of each kind there are
(:attr:`Structure.obstacle_kinds`): moving an obstacle re-uses the built NLP. The
margins are bounds, set per solve (and raised per interval by the check between points,
:func:`tighten_clearance`).

The columns of ``lay.clearance_rows`` (and of the per-interval rows) are, in order: for
each kind of :data:`KINDS` present, each obstacle of that kind (in the problem's order)
and each moving shape; then the self pairs.

A solve may leave out of its NLP the rows far from active at its start
(:func:`screened_rows`; the built NLP holds the others, from the same blocks and
compiled kernels: :func:`~planner.collocation.nlp.transcription.build_nlp`). They are
evaluated on each solution by the kernels the NLP's rows are
(:func:`clearance_row_values`), held to their bounds exactly
(:func:`left_row_shortfall`), and taken in where one falls short
(:func:`rows_still_left_out`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner import caches
from planner.collocation.nlp.blocks import Block

UNIT = 0.1  # [m]: clearance rows are c / UNIT
# [rad/s or m/s]: e in the smooth |b|. It makes D larger than the travel by at most
# e times the piece's length per joint (at 1e-2, on the reference motion's pieces of
# 4 to 7 ms, about 0.05 mm of clearance): the bound stays a bound, a little more
# cautious, and far easier on IPOPT than a sharper corner at b = 0. Over the obstacle
# cases of benchmarks/RESULTS.md (the ball at 30 to 100 intervals, the pillar, the
# shipped obstacle scenarios) 1e-3 took 1278 IPOPT iterations in all, 3e-3 828, 1e-2
# 639 and 3e-2 641; the durations grew by at most 7e-5 of their value at 1e-2 (2e-4 at
# 3e-2), against about 1 % between 30 and 100 intervals.
VELOCITY_FLOOR = 1e-2


def split_bernstein(coeffs: list) -> tuple[list, list]:
    """The Bernstein coefficients of a polynomial on each half of its interval (de
    Casteljau's subdivision at the middle; exact, linear in the coefficients)."""
    rows = [list(coeffs)]
    while len(rows[-1]) > 1:
        last = rows[-1]
        rows.append([0.5 * (x + y) for x, y in zip(last[:-1], last[1:], strict=True)])
    return [r[0] for r in rows], [r[-1] for r in reversed(rows)]


def travel_bound_expr(coeffs: list, length):
    r"""A smooth upper bound of ``\int |qd_i| dt`` over a piece of length ``length``
    whose velocity has the Bernstein coefficients ``coeffs`` (K of them), per joint:
    ``length / K * sum_k sqrt(b_k^2 + e^2)`` (each basis polynomial integrates to
    ``length / K``, and ``|sum_k b_k B_k| <= sum_k |b_k| B_k``)."""
    K = len(coeffs)
    return length / K * sum((b * b + VELOCITY_FLOOR**2) ** 0.5 for b in coeffs)


KINDS = ("sphere", "capsule", "box", "halfspace")  # obstacle kinds, in column order
# Pieces each interval is cut into for the bound, per kernel (a power of two, at least 2
# with midpoints): more pieces, a tighter bound (the extra clearance asked at the points
# halves with each doubling) but a larger kernel. Four for the cheap distances; two
# (node to midpoint to node) for the others, whose kernels' C code would otherwise take
# minutes to compile.
PIECES = {"sphere": 4, "halfspace": 4, "capsule": 2, "box": 2, "self": 2}
SELF = "self"  # the self-collision pairs' kernels
_KERNELS = caches.cache("collocation.clearance_kernels", 32)


def clearance_kernels(model, scheme_name: str, kind: str) -> tuple[ca.Function, ca.Function]:
    """The point kernel ``(q/q_s (n,), par) -> c / UNIT`` and the interval kernel
    ``(interval vars, (w, par)) -> lower bounds / UNIT`` of one obstacle of ``kind``
    (``par`` its numbers; one row per moving shape, per sub-interval) or of the self
    pairs (``kind`` = SELF, no numbers), for ``model`` and its scheme (built once per
    process)."""
    return _KERNELS.get_or_make((model, scheme_name, kind),
                                lambda: _clearance_kernels(model, scheme_name, kind))


def _clearance_kernels(model, scheme_name: str, kind: str) -> tuple[ca.Function, ca.Function]:
    from planner.collocation.nlp.kernels import build_kernels
    from planner.geometry import OBSTACLE_PARAMETERS, model_geometry

    ker = build_kernels(model, scheme_name)
    scheme, scales, n = ker.scheme, ker.scales, model.n
    geo = model_geometry(model)
    par = ca.SX.sym("par", 0 if kind == SELF else OBSTACLE_PARAMETERS[kind])
    if kind == SELF:
        distance = geo.self_function()
        weights = np.array([geo.self_weights(k, m) for k, m in geo.self_pairs])
    else:
        distance = geo.obstacle_function(kind)
        weights = geo.weights[geo.moving]
    W = ca.DM(weights.reshape(-1, n))
    qs = ca.DM(scales.q)
    zq = ca.SX.sym("zq", n)
    point = ca.Function(clearance_kernel_name(kind, "point"), [zq, par],
                        [distance(zq * qs, par) / UNIT])

    def split(z):
        return z[:n] * qs, z[n:2 * n] * ca.DM(scales.qd), z[2 * n:] * ca.DM(scales.qdd)

    z0, z1 = ca.SX.sym("z0", 3 * n), ca.SX.sym("z1", 3 * n)
    zm = ca.SX.sym("zm", 3 * n) if scheme.midpoints else None
    T, w = ca.SX.sym("T"), ca.SX.sym("w")
    h = T * w
    u = ca.vertcat(z0, *([zm] if zm is not None else []), T, z1)
    (q0, v0, a0), (q1, v1, a1) = split(z0), split(z1)
    am = split(zm)[2] if zm is not None else None
    pieces = PIECES[kind] if scheme.midpoints else max(PIECES[kind] // 2, 1)
    # the clearance at the pieces' ends: the nodes', the midpoint's (its variables), and
    # in between the interpolant's positions
    position = scheme.position_coefficients(q0, v0, a0, am, a1, h)
    ends = []
    for i in range(pieces + 1):
        if i == 0:
            q = q0
        elif i == pieces:
            q = q1
        elif zm is not None and 2 * i == pieces:
            q = split(zm)[0]
        else:
            tau = h * i / pieces
            q = sum(c * tau**j for j, c in enumerate(position))
        ends.append(distance(q, par))
    coeffs = [scheme.velocity_bernstein(v0, a0, v1, a1, h)]
    while len(coeffs) < pieces:
        coeffs = [half for c in coeffs for half in split_bernstein(c)]
    rows = [0.5 * (ends[i] + ends[i + 1] - ca.mtimes(W, travel_bound_expr(coeffs[i], h / pieces)))
            for i in range(pieces)]
    interval = ca.Function(clearance_kernel_name(kind, "interval"), [u, ca.vertcat(w, par)],
                           [ca.vertcat(*rows) / UNIT])
    return point, interval


def clearance_kernel_name(kind: str, which: str) -> str:
    """The name of the ``which`` ('point' or 'interval') clearance kernel of ``kind``
    (also its symbol in the compiled library)."""
    return f"plc_clear_{which}_{kind}"


def evaluated_kernels(model, scheme_name: str, kind: str) -> tuple[ca.Function, ca.Function]:
    """The point and interval kernels of ``kind`` as the NLP evaluates them: the compiled
    ones where their library exists (loaded without making the SX kernels:
    :func:`planner.collocation.nlp.compiled.compiled_clearance`), else the SX ones of
    :func:`clearance_kernels`; the same signatures and numbers."""
    from planner.collocation.nlp.compiled import compiled_clearance

    fast = [compiled_clearance(model, scheme_name, kind, which)
            for which in ("point", "interval")]
    if any(f is None for f in fast):
        return clearance_kernels(model, scheme_name, kind)
    return fast[0][0], fast[1][0]


def clearance_groups(structure) -> list[tuple[str, int]]:
    """(kind, copies) of the clearance kernels of ``structure``: its obstacle kinds with
    their counts, then (SELF, 1) when its self pairs have rows
    (``structure.self_collision``: with any obstacle given, even every one out of
    reach); empty with nothing to check."""
    from planner.geometry import model_geometry

    geo = model_geometry(structure.model)
    groups = [(k, c) for k, c in structure.obstacle_kinds if geo.moving]
    if structure.self_collision and geo.self_pairs:
        groups.append((SELF, 1))
    return groups


def add_clearance_blocks(lay, structure, interval_vars: np.ndarray, w_index: np.ndarray,
                         between: bool = True) -> list[Block]:
    """The clearance blocks of ``lay``'s NLP; appends their rows to the layout
    (``lay.ng`` grows; ``lay.clearance_rows`` maps 'node', 'mid', 'interval' to row
    arrays of shapes (N+1, m), (N, m), (N, w): the interval rows are, kernel after
    kernel, its pieces times its columns; columns as the module's docstring says;
    ``lay.clearance_pairs`` (w,) is each interval column's column at the points)."""
    n, N = lay.n, lay.N
    groups = clearance_groups(structure)
    kernels = {kind: evaluated_kernels(structure.model, structure.scheme, kind)
               for kind, _ in groups}
    widths = [(kind, count, kernels[kind][0].size1_out(0)) for kind, count in groups]
    m = sum(count * k for _, count, k in widths)
    rows: dict[str, np.ndarray] = {}

    def take(count: int, width: int) -> np.ndarray:
        out = lay.ng + np.arange(count * width).reshape(count, width)
        lay.ng += count * width
        return out

    rows["node"] = take(N + 1, m)
    if lay.midpoints:
        rows["mid"] = take(N, m)
    tables = []
    pairs = []  # each interval column's point column
    blocks = []
    col = 0
    for kind, count, k in widths:
        point, interval = kernels[kind]
        par = lay.p_obstacle[kind].T if kind != SELF else np.zeros((0, count), int)

        var, pars, r = _copies(lay.node[:, :n].T, rows["node"], 1, par, count, k, col, m)
        blocks.append(Block(f"clear_node_{kind}", point, var, pars, r))
        if lay.midpoints:
            var, pars, r = _copies(lay.mid[:, :n].T, rows["mid"], 1, par, count, k, col, m)
            blocks.append(Block(f"clear_mid_{kind}", point, var, pars, r))
        if between:
            subs = interval.size1_out(0) // k
            tables.append(take(N, subs * count * k))
            pairs.append(col + np.tile(np.arange(count * k), subs))
            var, pars, r = _copies(interval_vars, tables[-1], subs, par, count, k, 0,
                                   count * k)
            wpar = np.tile(w_index, (1, count))
            blocks.append(Block(f"clear_interval_{kind}", interval, var,
                                np.vstack([wpar, pars]), r))
        col += count * k
    if between:
        rows["interval"] = np.hstack(tables) if tables else np.zeros((N, 0), int)
        lay.clearance_pairs = np.concatenate(pairs) if pairs else np.zeros(0, int)
    lay.clearance_rows = rows
    return blocks


def _copies(places: np.ndarray, table: np.ndarray, per: int, par: np.ndarray, count: int,
            k: int, col: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Variable, parameter and row indices of the copies of one kind's kernel: one per
    (obstacle, place), obstacle-major. ``places`` (nu, P) are the places' variables,
    ``par`` (npar, count) each obstacle's parameter indices, and the rows are columns
    ``col .. col + count k`` of ``table`` (P, per m), in each of its ``per``
    sub-interval blocks of width ``m``."""
    P = places.shape[1]
    var = np.tile(places, (1, count))
    pars = np.repeat(par, P, axis=1)
    cols = [sub * m + col + np.arange(count * k) for sub in range(per)]
    # (P, per, count, k) -> (per, k, count, P): output row sub k + r of copy o P + place
    r = np.stack([table[:, c].reshape(P, count, k) for c in cols], axis=1)
    return var, pars, r.transpose(1, 3, 2, 0).reshape(per * k, count * P)


def fill_clearance_bounds(lay, margin: float, extra: np.ndarray | None,
                          lbg: np.ndarray, ubg: np.ndarray) -> None:
    """Lower bounds ``(margin + extra_j) / UNIT`` on the clearance rows (in place);
    ``extra`` (N,) [m] raises the margin per interval (its nodes, midpoint and bound; a
    node between two intervals takes the larger), or lowers it next to a given point at
    the margin (:func:`relax_at_given_points`)."""
    rows = getattr(lay, "clearance_rows", None)
    if not rows:
        return
    N = lay.N
    e = np.zeros(N) if extra is None else np.asarray(extra, float)
    node_extra = np.maximum(np.append(e, e[-1]), np.insert(e, 0, e[0]))  # (N+1,)
    for key, per in (("node", node_extra), ("mid", e), ("interval", e)):
        if key in rows:
            lbg[rows[key]] = ((margin + per) / UNIT)[:, None]
            ubg[rows[key]] = np.inf


def obstacle_row_shortfall(built, x: np.ndarray, fractions: np.ndarray, obstacle,
                           margin: float, extra: np.ndarray | None) -> float:
    """How far [m] the rows one obstacle would have in ``built``'s NLP fall short of
    their bounds at the point ``x`` (0 when every one holds): its clearance rows at the
    nodes and midpoints, and, when ``built`` has the bound between points, its
    ``clear_interval`` rows; the same kernels, margin and per-interval ``extra`` (N,)
    [m] as :func:`add_clearance_blocks` and :func:`fill_clearance_bounds` give them, so
    that an obstacle left out of the NLP whose shortfall is 0 is certified exactly as if
    its rows had been there (more strictly: IPOPT meets a row only to its tolerance)."""
    from planner.geometry import obstacle_kind, obstacle_parameters

    s, lay = built.structure, built.layout
    kind = obstacle_kind(obstacle)
    point, interval = evaluated_kernels(s.model, s.scheme, kind)
    x = np.asarray(x, float).ravel()
    n, N = lay.n, lay.N
    par = np.asarray(obstacle_parameters(obstacle), float)[:, None]
    e = np.zeros(N) if extra is None else np.asarray(extra, float)
    node_extra = np.maximum(np.append(e, e[-1]), np.insert(e, 0, e[0]))

    def worst(values, bound) -> float:  # values (rows, places) / UNIT, bound (places,)
        return float(np.max(bound[None, :] - np.asarray(values, float) * UNIT, initial=0.0))

    nodes = x[lay.node[:, :n].T]
    short = max(0.0, worst(point.map(N + 1)(nodes, np.tile(par, (1, N + 1))),
                             margin + node_extra))
    if lay.midpoints:
        mids = x[lay.mid[:, :n].T]
        short = max(short, worst(point.map(N)(mids, np.tile(par, (1, N))), margin + e))
    if s.clearance_between:
        u = np.hstack([lay.node[:-1]] + ([lay.mid] if lay.midpoints else [])
                      + [lay.t_interval[:, None], lay.node[1:]]).T
        wp = np.vstack([np.asarray(fractions, float)[None, :], np.tile(par, (1, N))])
        short = max(short, worst(interval.map(N)(x[u], wp), margin + e))
    return max(short, 0.0)


# [m] beyond its bound: a clearance row (or, screening by pairs, every row of a link
# shape-obstacle or self pair) this far from active at the start of a solve is left out
# of its NLP and evaluated on its solution (screened_rows). From the points-only
# solution the full solve moves the benchmark ball's rows by at most 0.03 m; from a path
# search's guess the points-only solve moves single rows by up to 0.34 m (the motion's
# timing shifts along the path), its pairs' smallest clearances by 0.04 m.
SCREEN = 0.10
SCREENS = ("pairs", "rows")  # how screened_rows screens


def clearance_row_values(laid, x: np.ndarray, p: np.ndarray,
                         rows: np.ndarray | None = None) -> np.ndarray:
    """(ng,) the clearance rows of ``laid``'s layout (c / UNIT, as its g holds them) at
    the point ``x`` with the parameters ``p``, NaN on every other row; only the copies
    holding one of ``rows`` (layout rows; None: every clearance row) are evaluated. The
    kernels are those the NLP evaluates its g with (:meth:`~planner.collocation.nlp.
    transcription.LaidOut.function`), so a row's value is the one it would have there."""
    lay = laid.layout
    x, p = np.asarray(x, float).ravel(), np.asarray(p, float).ravel()
    out = np.full(lay.ng, np.nan)
    wanted = None
    if rows is not None:
        wanted = np.zeros(lay.ng, bool)
        wanted[np.asarray(rows, int)] = True
    for b in laid.blocks:
        if not b.name.startswith("clear_") or b.row_index is None:
            continue
        copies = np.arange(b.count) if wanted is None \
            else np.flatnonzero(np.any(wanted[b.row_index], axis=0))
        if not len(copies):
            continue
        f = laid.function(b).map(len(copies))
        values = np.asarray(f(x[b.var_index[:, copies]], p[b.par_index[:, copies]]), float)
        out[b.row_index[:, copies]] = values.reshape(b.row_index.shape[0], len(copies))
    return out


def screened_rows(laid, x: np.ndarray, p: np.ndarray, lbg: np.ndarray,
                  by: str = "rows", slack: float | None = None) -> tuple[int, ...]:
    """The clearance rows of ``laid``'s layout to leave out of a solve starting at ``x``
    (parameters ``p``, lower bounds ``lbg`` over the layout's rows), sorted: by 'rows',
    each row whose clearance exceeds its bound by more than ``slack`` [m] there; by
    'pairs', every row of each column (a link shape against an obstacle, or a self
    pair: at the points and between them) all of whose rows do (``slack`` default:
    SCREEN). A row left out is evaluated on each solution (:func:`left_row_shortfall`)
    and taken in where it falls short (:func:`rows_still_left_out`)."""
    if by not in SCREENS:
        raise ValueError(f"screening by {by!r}: expected one of {SCREENS}")
    slack = SCREEN if slack is None else slack
    lay = laid.layout
    rows = lay.clearance_rows
    if not rows:
        return ()
    margin = (clearance_row_values(laid, x, p) - np.asarray(lbg, float)) * UNIT
    if by == "rows":
        every = np.concatenate([r.ravel() for r in rows.values()])
        return tuple(sorted(int(r) for r in every[margin[every] > slack]))
    left = []
    for j in range(rows["node"].shape[1]):
        column = [rows["node"][:, j]] + ([rows["mid"][:, j]] if "mid" in rows else [])
        if "interval" in rows:
            column.append(rows["interval"][:, lay.clearance_pairs == j].ravel())
        column = np.concatenate(column)
        if np.all(margin[column] > slack):
            left += column.tolist()
    return tuple(sorted(int(r) for r in left))


def left_row_shortfall(built, g: np.ndarray, lbg: np.ndarray) -> np.ndarray:
    """The rows ``built`` leaves out whose value in ``g`` (over the layout's rows, those
    left out evaluated by :func:`clearance_row_values`) falls short of its bound in
    ``lbg``: exactly, where IPOPT meets a row in the NLP only to its tolerance."""
    left = np.asarray(built.left, int)
    if not len(left):
        return left
    g = np.asarray(g, float).ravel()
    return left[~(g[left] >= np.asarray(lbg, float)[left])]


def rows_still_left_out(built, g: np.ndarray, lbg: np.ndarray,
                        short: np.ndarray) -> tuple[int, ...]:
    """The rows ``built`` leaves out that stay out once some, ``short``, fell short at
    a solution whose rows are ``g`` (over the layout's rows): those more than SCREEN
    [m] beyond their bound in ``lbg`` there, ``short`` never among them."""
    margin = (np.asarray(g, float).ravel() - np.asarray(lbg, float)) * UNIT
    out = set(int(r) for r in short)
    return tuple(int(r) for r in built.left if margin[r] > SCREEN and int(r) not in out)


GIVEN_TOLERANCE = 1e-4  # [m]: the check's tolerance on a clearance (0.1 mm)


def given_point_clearances(problem) -> list[tuple[str, float]]:
    """(``'start'``, ``'via[0]'``, ``'goal'``; smallest clearance [m] by the planner's
    smoothed distances) of each point whose joint positions the problem gives, in order
    (a tool target's are the solver's: left out)."""
    from planner.geometry import problem_clearances

    clear = problem_clearances(problem)
    if clear is None or clear.size == 0:
        return []
    points = [("start", problem.start)]
    points += [(f"via[{i}]", v) for i, v in enumerate(problem.via)] + [("goal", problem.goal)]
    return [(label, float(np.min(clear(t.positions)))) for label, t in points
            if getattr(t, "positions", None) is not None]


def given_point_slack(value: float, margin: float) -> float:
    """How far [m] below the margin the rows next to a given point with clearance
    ``value`` (smoothed) are bounded: 0 for a point clear of the margin by more than
    GIVEN_TOLERANCE, else what lets the motion leave it. The reader accepts a point at
    the margin by the exact distance; the smoothed one there is up to the smoothing gap
    lower, and the bound between points from it lower still by a little travel."""
    if value >= margin + GIVEN_TOLERANCE:
        return 0.0
    return margin - value + GIVEN_TOLERANCE


def relax_at_given_points(extra: np.ndarray, lay, problem) -> list[str]:
    """Lower the margin (in place, ``extra`` (N,) [m]) on the intervals next to a given
    start, via or goal that lies within GIVEN_TOLERANCE of the margin, by its
    :func:`given_point_slack`; the check between points still measures the exact
    clearance there. Returns notes saying where."""
    nodes = [0, *(int(j) for j in lay.junction[1:-1]), lay.N]
    labels = ["start", *(f"via[{i}]" for i in range(len(problem.via))), "goal"]
    at = dict(zip(labels, nodes, strict=True))
    notes = []
    for label, value in given_point_clearances(problem):
        slack = given_point_slack(value, problem.clearance)
        if slack == 0.0:
            continue
        node = at[label]
        for j in (node - 1, node):
            if 0 <= j < lay.N:
                extra[j] = min(extra[j], -slack)
        notes.append(f"clearance: the {label} lies at the margin (its smoothed clearance "
                     f"{value * 1000:.4g} mm); the intervals next to it are bounded "
                     f"{slack * 1000:.2g} mm below the margin, and checked by the exact "
                     "distance")
    return notes


def tighten_clearance(extra: np.ndarray, check, margin: float) -> int:
    """Raise the margin (in place, ``extra`` (N,) [m]) on every interval where the check
    found the sampled clearance below the margin by more than its tolerance: by the
    deficit, plus a tenth of a millimetre. Returns the number of intervals raised."""
    if "clearance" not in check.window:
        return 0
    from planner.check.kinds.clearance import usage_to_clearance

    over = check.over("clearance").any(axis=1)
    if not np.any(over):
        return 0
    smallest = usage_to_clearance(check.usage("clearance").max(axis=1), margin)
    deficit = np.maximum(margin - smallest, 0.0)
    extra[over] += deficit[over] + 1e-4
    return int(np.count_nonzero(over))


__all__ = ["KINDS", "SCREEN", "SELF", "UNIT", "add_clearance_blocks", "clearance_groups",
           "clearance_kernel_name", "clearance_kernels", "clearance_row_values",
           "evaluated_kernels", "fill_clearance_bounds", "left_row_shortfall",
           "obstacle_row_shortfall", "rows_still_left_out", "screened_rows",
           "split_bernstein",
           "tighten_clearance", "travel_bound_expr"]
