r"""The start of the first solve on a refined mesh: the previous mesh's multipliers and
tightened limits, carried over to the new points and intervals by time.

A refined mesh (:func:`planner.collocation.method.refined_mesh`) splits intervals of
the previous mesh into equal pieces and keeps the phases and their durations, so every
new interval lies inside one old interval and every new point has a time on the old
mesh. :func:`carried_start` maps onto the new mesh what IPOPT needs for a warm start
(its primal start is the previous solution's interpolant, sampled as before):

- **point multipliers** (the effort rows of the nodes and midpoints, the bounds of
  their variables, the point rows of the constraints and the clearance): a pointwise
  constraint's multiplier is its continuous multiplier times the quadrature weight of
  its point (Hermite–Simpson: ``h/6`` from each interval a node ends, ``2h/3`` at a
  midpoint; trapezoidal: ``h/2`` from each side). Each old multiplier is divided by its
  weight, the resulting density is interpolated linearly in time between the old
  points, and multiplied by the new point's weight. Fixed variables (the start, the
  targets) carry no information for IPOPT (they are parameters to it) and are skipped.
- **interval multipliers** (the defects, the interior bounds, the interval rows of the
  constraints and the clearance's bound between points): each row is a residual
  divided by the interval's fraction or a bound on a quantity of the interval, so its
  multiplier scales with the interval's length; a new interval takes its old interval's
  multipliers times ``h_new / h_old``.
- **the target rows and the duration sum**: a condition at one instant or on the
  whole motion, taken as they are.
- **the chain rows** ``T_{j+1} - T_j`` (the copies of a phase's duration): computed,
  not mapped. The Lagrangian's derivative in ``T_j`` without them, ``G_j`` (from the
  objective's gradient and the other rows' multipliers at the new start), must be
  balanced by the two chain rows that hold ``T_j``: ``c_j = c_{j-1} + G_j`` along the
  phase. At an exact KKT point the ``G_j`` of a phase sum to zero; the mapped ones do
  not quite, and what is left is spread over the phase's intervals in proportion to
  their lengths so that no single copy carries it.
- **the fractions of the limits** (:class:`~planner.collocation.bounds.PointFactors`):
  an old node keeps its own, a new node inside an old interval takes that interval's
  (its midpoint's, or the smaller of its two nodes' without midpoints), a new midpoint
  and a new interval (constraint rows, clearance margin) its old interval's.

The multipliers keep their meaning only with the same objective scale as the previous
solve's: the caller solves with it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import casadi as ca
import numpy as np

from planner.collocation.bounds import PointFactors
from planner.collocation.guess import mesh_times
from planner.collocation.nlp.structure import Layout


@dataclass(frozen=True, eq=False)
class MeshEnd:
    """The end of a solve on one mesh, to carry over to a refined one.

    Attributes:
        layout: the old mesh's layout; fractions: (N,) its intervals' shares of their
            phases; durations: (P,) the solution's phase durations [s].
        lam_x, lam_g: IPOPT's multipliers at the solution.
        lbx, ubx: the variable bounds of that solve (fixed variables are skipped).
        factors: the fractions of the limits enforced at the end.
        objective_scale: the objective's scale of that solve.
    """

    layout: Layout
    fractions: np.ndarray
    durations: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    factors: PointFactors
    objective_scale: float


@dataclass(frozen=True)
class Placement:
    """Where the points and intervals of a new mesh lie on an old one.

    Attributes:
        old_interval: (N_new,) the old interval that holds each new interval.
        node_old: (N_new+1,) the old node at each new node, or -1 for a new node inside
            an old interval (then ``node_inside`` is that interval).
        t_old, tm_old, t_new, tm_new: node and midpoint times of both meshes [s].
        h_old, h_new: interval lengths [s].
    """

    old_interval: np.ndarray
    node_old: np.ndarray
    node_inside: np.ndarray
    t_old: np.ndarray
    tm_old: np.ndarray
    t_new: np.ndarray
    tm_new: np.ndarray
    h_old: np.ndarray
    h_new: np.ndarray


def placement(old: Layout, old_fractions: np.ndarray, new: Layout,
              new_fractions: np.ndarray, durations: np.ndarray) -> Placement:
    """The new mesh's points and intervals on the old mesh (both with ``durations``)."""
    t_old, tm_old = mesh_times(old, old_fractions, durations)
    t_new, tm_new = mesh_times(new, new_fractions, durations)
    h_old, h_new = np.diff(t_old), np.diff(t_new)
    inside = np.clip(np.searchsorted(t_old, tm_new) - 1, 0, old.N - 1)
    near = np.clip(np.searchsorted(t_old, t_new), 0, old.N)
    tol = 1e-9 * max(float(t_old[-1]), 1e-9)
    node_old = np.full(new.N + 1, -1)
    for i, t in enumerate(t_new):
        for k in (near[i] - 1, near[i]):
            if 0 <= k <= old.N and abs(t_old[k] - t) <= tol:
                node_old[i] = k
    node_inside = np.clip(np.searchsorted(t_old, t_new) - 1, 0, old.N - 1)
    return Placement(inside, node_old, node_inside, t_old, tm_old, t_new, tm_new, h_old,
                     h_new)


def point_weights(scheme, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The quadrature weights of the nodes (N+1,) and midpoints (N,) of a mesh with
    interval lengths ``h`` under ``scheme``'s quadrature [s]."""
    side = float(scheme.quadrature(1.0, 0.0, 0.0, 1.0))  # a node's weight per interval
    middle = float(scheme.quadrature(0.0, 1.0, 0.0, 1.0)) if scheme.midpoints else 0.0
    node = side * (np.append(h, 0.0) + np.insert(h, 0, 0.0))
    return node, middle * h


def _point_map(where: Placement, scheme, old_node: np.ndarray, old_mid: np.ndarray | None,
               skip_node: np.ndarray | None = None,
               skip_mid: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """Multipliers of one family of point rows, (N_old+1, m) and (N_old, m) (None
    without midpoints), on the new points: densities interpolated in time, times the
    new weights. Entries marked in ``skip_*`` are left out of the interpolation."""
    w_node, w_mid = point_weights(scheme, where.h_old)
    times = [where.t_old]
    dens = [old_node / w_node[:, None]]
    skips = [np.zeros(old_node.shape, bool) if skip_node is None else skip_node]
    if old_mid is not None:
        times.append(where.tm_old)
        dens.append(old_mid / w_mid[:, None])
        skips.append(np.zeros(old_mid.shape, bool) if skip_mid is None else skip_mid)
    t = np.concatenate(times)
    d = np.vstack(dens)
    skip = np.vstack(skips)
    order = np.argsort(t, kind="stable")
    t, d, skip = t[order], d[order], skip[order]
    new_w_node, new_w_mid = point_weights(scheme, where.h_new)
    out_node = np.zeros((len(where.t_new), d.shape[1]))
    out_mid = np.zeros((len(where.tm_new), d.shape[1])) if old_mid is not None else None
    for col in range(d.shape[1]):
        keep = ~skip[:, col]
        if not keep.any():
            continue
        out_node[:, col] = np.interp(where.t_new, t[keep], d[keep, col]) * new_w_node
        if out_mid is not None:
            out_mid[:, col] = np.interp(where.tm_new, t[keep], d[keep, col]) * new_w_mid
    return out_node, out_mid


def _interval_map(where: Placement, old: np.ndarray) -> np.ndarray:
    """Multipliers of one family of interval rows (N_old, m) on the new intervals: the
    old interval's, times the ratio of the lengths."""
    ratio = where.h_new / where.h_old[where.old_interval]
    return old[where.old_interval] * ratio[:, None]


def point_families(lay: Layout) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """The row index arrays of the point families of ``lay``'s rows: (node rows
    (N+1, m), midpoint rows (N, m) or None)."""
    out = [(lay.rows_node, lay.rows_mid if lay.midpoints else None)]
    for by_place in getattr(lay, "constraint_rows", {}).values():  # the clearance's too
        if "node" in by_place:
            out.append((by_place["node"], by_place.get("mid")))
    return out


def interval_families(lay: Layout) -> list[np.ndarray]:
    """The row index arrays (N, m) of the interval families of ``lay``'s rows."""
    out = [lay.rows_interval, lay.rows_interior]
    for by_place in getattr(lay, "constraint_rows", {}).values():  # the clearance's too
        if "interval" in by_place:
            out.append(by_place["interval"])
    return out


def mapped_multipliers(end: MeshEnd, new: Layout, new_fractions: np.ndarray,
                       scheme) -> tuple[np.ndarray, np.ndarray]:
    """``end``'s multipliers on the new mesh ``new`` (the chain rows zero: see
    :func:`chain_multipliers`): (lam_x (nx,), lam_g (ng,))."""
    old = end.layout
    where = placement(old, end.fractions, new, new_fractions, end.durations)
    lam_x, lam_g = np.zeros(new.nx), np.zeros(new.ng)
    fixed = np.asarray(end.lbx == end.ubx)
    node, mid = _point_map(where, scheme, end.lam_x[old.node],
                           end.lam_x[old.mid] if old.midpoints else None,
                           fixed[old.node], fixed[old.mid] if old.midpoints else None)
    lam_x[new.node] = node
    if new.midpoints:
        lam_x[new.mid] = mid
    for (old_rows, old_mid), (new_rows, new_mid) in zip(point_families(old),
                                                       point_families(new), strict=True):
        node, mid = _point_map(where, scheme, end.lam_g[old_rows],
                               end.lam_g[old_mid] if old_mid is not None else None)
        lam_g[new_rows] = node
        if new_mid is not None:
            lam_g[new_mid] = mid
    for old_rows, new_rows in zip(interval_families(old), interval_families(new),
                                  strict=True):
        if old_rows.size:
            lam_g[new_rows] = _interval_map(where, end.lam_g[old_rows])
    for old_rows, new_rows in zip(old.rows_target, new.rows_target, strict=True):
        lam_g[new_rows] = end.lam_g[old_rows]
    if old.row_duration is not None:
        lam_g[new.row_duration] = end.lam_g[old.row_duration]
    return lam_x, lam_g


def chain_multipliers(nlp, lay: Layout, x: np.ndarray, p: np.ndarray, lam_x: np.ndarray,
                      lam_g: np.ndarray, fixed_t: bool = False) -> np.ndarray:
    """``lam_g`` with the chain rows' multipliers set from the stationarity of the
    Lagrangian in the duration copies ``T_j`` at ``x`` (see the module docstring; zero
    when the durations are fixed, since IPOPT then takes them as parameters)."""
    out = np.array(lam_g, float)
    if not len(lay.rows_chain):
        return out
    out[lay.rows_chain] = 0.0
    if fixed_t:
        return out
    _, grad = nlp.grad_f(x, p)
    _, jac = nlp.jac_g(x, p)
    cols = lay.t_interval
    J = ca.DM(jac)[:, cols.tolist()]
    G = (np.asarray(grad).ravel()[cols] + np.asarray(ca.mtimes(J.T, ca.DM(out))).ravel()
         + np.asarray(lam_x)[cols])
    chain_of = {int(a): r for (a, _), r in zip(lay.chain, lay.rows_chain, strict=True)}
    for phase in range(lay.P):
        js = np.arange(lay.junction[phase], lay.junction[phase + 1])
        if len(js) < 2:
            continue
        weights = np.asarray(p)[lay.p_w][js]  # the intervals' shares of the phase
        weights = weights / weights.sum()
        residual = G[js].sum()
        c = 0.0
        for j, wt in zip(js[:-1], weights[:-1], strict=True):
            c += G[j] - residual * wt
            out[chain_of[int(lay.t_interval[j])]] = c
    return out


def carried_factors(end: MeshEnd, new: Layout, new_fractions: np.ndarray) -> PointFactors:
    """``end``'s fractions of the limits on the new mesh (see the module docstring)."""
    old, f = end.layout, end.factors
    where = placement(old, end.fractions, new, new_fractions, end.durations)
    at_old = where.node_old >= 0
    j = where.node_inside

    def nodes(node: np.ndarray, mid: np.ndarray | None) -> np.ndarray:
        inner = mid[j] if mid is not None and len(mid) else np.minimum(node[j], node[j + 1])
        return np.where(at_old[:, None], node[np.maximum(where.node_old, 0)], inner)

    out = copy.deepcopy(f)
    out.node = {k: nodes(v, f.mid.get(k) if old.midpoints else None)
                for k, v in f.node.items()}
    out.mid = {k: v[where.old_interval] if old.midpoints else v for k, v in f.mid.items()}
    if f.clearance is not None:
        out.clearance = np.asarray(f.clearance)[where.old_interval]
    out.constraints = {}
    for name, by_place in f.constraints.items():
        places = {}
        for place, v in by_place.items():
            if place == "node":
                places[place] = nodes(v, by_place.get("mid"))
            else:
                places[place] = v[where.old_interval]
        out.constraints[name] = places
    return out
