r"""Clearance constraints of the collocation NLP: at every collocation point, and a
guaranteed bound between consecutive points.

With the problem's :class:`~planner.geometry.Clearances` (m entries: every link shape
against every obstacle, then the self-collision pairs), three blocks are added, their
rows after every other row of the NLP:

- ``clear_node`` / ``clear_mid``: ``c(q) / UNIT`` at every node and (Hermite–Simpson)
  midpoint, bounded below by the margin;
- ``clear_interval``: on every interval, for each of its sub-intervals between
  consecutive collocation points (two for Hermite–Simpson: node–midpoint and
  midpoint–node, each of length h/2; one for trapezoidal), the lower bound of the
  clearance over the sub-interval

  .. math:: \underline c = \tfrac12 \left(c_0 + c_1 - W \, D\right), \qquad
            D_i \ge \int_{sub} |\dot q_i| \, dt,

  bounded below by the margin. ``W`` is :attr:`Clearances.speed_weights` (no point of
  an entry's shapes approaches the other faster than ``W |qd|``, so the clearance
  changes by at most ``W D`` over the sub-interval: from either end it can fall by no
  more than the travel to that end, and the two cones meet no lower than the bound).
  ``D_i`` bounds the travel of joint i along the scheme's own interpolant: its velocity
  is a polynomial with Bernstein coefficients ``b_k`` (``Scheme.velocity_bernstein``,
  split at the midpoint by de Casteljau's rule for Hermite–Simpson), and since
  ``|sum_k b_k B_k| <= sum_k |b_k| B_k`` and each of the K basis polynomials integrates
  to ``s / K``, ``D_i = s / K sum_k sqrt(b_k^2 + e^2)`` (``e`` = VELOCITY_FLOOR: a
  smooth upper bound of ``|b_k|`` with exact derivatives). Requiring it on every
  sub-interval certifies the interpolant's clearance everywhere (up to IPOPT's
  constraint tolerance), not only at the points. A sum of smooth absolute values is
  both tighter than the interval's largest speed times its length and much easier on
  IPOPT than a smoothed maximum (which, as an 8-norm, took the thin-pin test case from
  65 to about 1500 iterations).

The obstacles are constants of the built NLP: the structure key holds them
(:attr:`Structure.obstacles`); the margins are bounds, set per solve (and raised per
interval by the check between points, :func:`tighten_clearance`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner.collocation.nlp.blocks import Block

UNIT = 0.1  # [m]: clearance rows are c / UNIT
VELOCITY_FLOOR = 1e-3  # [rad/s or m/s]: e in the smooth |b|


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


def velocity_bound_expr(scheme, v0, a0, v1, a1, am, h):
    """A smooth upper bound of ``|qd_i|`` over the whole interval, per joint (the
    largest absolute Bernstein coefficient, smoothed as an 8-norm); kept for the
    callers that bound a speed rather than a travel."""
    coeffs = scheme.velocity_bernstein(v0, a0, v1, a1, h)
    total = sum((b * b + VELOCITY_FLOOR**2) ** 4 for b in coeffs)
    return total ** (1.0 / 8)


def clearance_kernels(clearances, scheme, scales, n: int) -> tuple[ca.Function, ca.Function]:
    """The point kernel ``(q_s (n,), ()) -> c / UNIT`` and the interval kernel
    ``(interval vars, w) -> lower bounds / UNIT`` (m or 2 m rows)."""
    qs = ca.DM(scales.q)
    zq = ca.SX.sym("zq", n)
    empty = ca.SX.sym("none", 0)
    point = ca.Function("plc_clear_point", [zq, empty],
                        [clearances.function(zq * qs) / UNIT])

    def split(z):
        return z[:n] * qs, z[n:2 * n] * ca.DM(scales.qd), z[2 * n:] * ca.DM(scales.qdd)

    z0, z1 = ca.SX.sym("z0", 3 * n), ca.SX.sym("z1", 3 * n)
    zm = ca.SX.sym("zm", 3 * n) if scheme.midpoints else None
    T, w = ca.SX.sym("T"), ca.SX.sym("w")
    h = T * w
    u = ca.vertcat(z0, *([zm] if zm is not None else []), T, z1)
    (q0, v0, a0), (q1, v1, a1) = split(z0), split(z1)
    am = split(zm)[2] if zm is not None else None
    W = ca.DM(clearances.speed_weights)
    coeffs = scheme.velocity_bernstein(v0, a0, v1, a1, h)
    c0, c1 = clearances.function(q0), clearances.function(q1)
    if zm is not None:
        cm = clearances.function(split(zm)[0])
        left, right = split_bernstein(coeffs)
        rows = [0.5 * (c0 + cm - ca.mtimes(W, travel_bound_expr(left, h / 2))),
                0.5 * (cm + c1 - ca.mtimes(W, travel_bound_expr(right, h / 2)))]
    else:
        rows = [0.5 * (c0 + c1 - ca.mtimes(W, travel_bound_expr(coeffs, h)))]
    interval = ca.Function("plc_clear_interval", [u, w], [ca.vertcat(*rows) / UNIT])
    return point, interval


def add_clearance_blocks(lay, kernels, clearances, interval_vars: np.ndarray,
                         w_index: np.ndarray, between: bool = True) -> list[Block]:
    """The clearance blocks of ``lay``'s NLP; appends their rows to the layout
    (``lay.ng`` grows; ``lay.clearance_rows`` maps 'node', 'mid', 'interval' to row
    arrays of shapes (N+1, m), (N, m), (N, s m) with s sub-intervals per interval)."""
    m, n, N = clearances.size, lay.n, lay.N
    point, interval = clearance_kernels(clearances, kernels.scheme, kernels.scales, n)
    rows: dict[str, np.ndarray] = {}
    blocks = []

    def take(count: int, width: int) -> np.ndarray:
        out = lay.ng + np.arange(count * width).reshape(count, width)
        lay.ng += count * width
        return out

    rows["node"] = take(N + 1, m)
    blocks.append(Block("clear_node", point, lay.node[:, :n].T, np.zeros((0, N + 1), int),
                        rows["node"].T))
    if lay.midpoints:
        rows["mid"] = take(N, m)
        blocks.append(Block("clear_mid", point, lay.mid[:, :n].T, np.zeros((0, N), int),
                            rows["mid"].T))
    if between:
        rows["interval"] = take(N, interval.size1_out(0))
        blocks.append(Block("clear_interval", interval, interval_vars, w_index,
                            rows["interval"].T))
    lay.clearance_rows = rows
    return blocks


def fill_clearance_bounds(lay, margin: float, extra: np.ndarray | None,
                          lbg: np.ndarray, ubg: np.ndarray) -> None:
    """Lower bounds ``(margin + extra_j) / UNIT`` on the clearance rows (in place);
    ``extra`` (N,) [m] raises the margin per interval (its nodes, midpoint and bound)."""
    rows = getattr(lay, "clearance_rows", None)
    if not rows:
        return
    N = lay.N
    e = np.zeros(N) if extra is None else np.asarray(extra, float)
    node_extra = np.maximum(np.append(e, 0.0), np.insert(e, 0, 0.0))  # (N+1,)
    for key, per in (("node", node_extra), ("mid", e), ("interval", e)):
        if key in rows:
            lbg[rows[key]] = ((margin + per) / UNIT)[:, None]
            ubg[rows[key]] = np.inf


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


__all__ = ["UNIT", "add_clearance_blocks", "clearance_kernels", "fill_clearance_bounds",
           "tighten_clearance", "velocity_bound_expr"]
