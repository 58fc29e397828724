"""The rows of the constraints of :mod:`planner.constraints` in the collocation NLP.

Each constraint of ``Structure.constraints`` (the tool targets and the clearance, then
the limits the problem sets) gives its own blocks, numbers and tightening
(:meth:`~planner.constraints.Constraint.blocks`, ``fill_numbers``, ``tighten``); the
loops over them are :func:`add_constraint_blocks`, :func:`fill_constraint_numbers` and
:func:`tighten_constraints`. This module also holds the default those hooks fall back
to, for point and interval rows: one block of its point rows at every node and
(Hermite–Simpson) midpoint, or of its interval rows on every mesh interval, with its
parameters in the NLP's parameter vector (:func:`row_blocks`). The kernels are SX
functions of the scaled variables of one place (:class:`ConstraintKernel`), made once
per (model, scheme, constraint) and evaluated by CasADi's virtual machine. The numbers
of one solve (the parameters, and bounds from the fractions of the limit enforced at
each place) are filled in per solve (:func:`fill_rows`); the check between points
lowers those fractions where it finds an excess (:func:`tighten_rows`). The stage form
puts the same kernels on its stages (:func:`stage_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from planner import caches
from planner.collocation.nlp.blocks import Block


@dataclass(frozen=True, eq=False)
class ConstraintKernel:
    """The SX kernel of one constraint for one model and scheme.

    Attributes:
        function: ``(z, p)`` (a point's scaled variables) or ``(u, [w, p])`` (an
            interval's, with its fraction ``w`` of the phase) -> the rows.
        items: (rows,) the check item of each row.
        parameters: how many parameters the rows take.
    """

    function: ca.Function
    items: np.ndarray
    parameters: int


@caches.memoize("collocation.constraint_kernels", 64)
def constraint_kernel(model, scheme_name: str, c) -> ConstraintKernel:
    """The kernel of the constraint ``c`` on ``model`` with the scheme ``scheme_name``."""
    from planner.collocation.nlp.kernels import build_kernels

    k = build_kernels(model, scheme_name)
    name = c.name
    size = c.parameter_size(model)
    p = ca.SX.sym("p", size)
    if c.place == "point":
        z = ca.SX.sym("z", 3 * model.n)
        rows = c.point_rows(model, *k.split(z), p)
        fun = ca.Function(f"plc_con_{name}", [z, p], [rows])
    else:
        w = ca.SX.sym("w")
        rows = c.interval_rows(model, k.scheme, k.start, k.mid, k.end, k.T * w, p)
        fun = ca.Function(f"plc_con_{name}", [k.u, ca.vertcat(w, p)], [rows])
    items = np.asarray(c.row_items(model, k.scheme), int)
    if items.shape != (fun.size1_out(0),):
        raise ValueError(f"constraint {name!r}: {fun.size1_out(0)} rows but "
                         f"{items.shape} row items")
    return ConstraintKernel(fun, items, size)


def places_of(lay, place: str) -> tuple[str, ...]:
    """Where a constraint of ``place`` has rows: nodes and midpoints, or intervals."""
    if place == "interval":
        return ("interval",)
    return ("node", "mid") if lay.midpoints else ("node",)


def add_constraint_blocks(lay, structure, interval_vars: np.ndarray,
                          w_index: np.ndarray) -> list[tuple[object, list[Block]]]:
    """The blocks of every constraint of ``structure.constraints``, each asked for its
    own (:meth:`~planner.constraints.Constraint.blocks`), as (constraint, its blocks) in
    that order; their rows and parameters are appended to the layout."""
    return [(c, c.blocks(lay, structure, interval_vars, w_index))
            for c in structure.constraints]


def row_blocks(c, lay, structure, interval_vars: np.ndarray,
               w_index: np.ndarray) -> list[Block]:
    """The blocks of the point or interval rows of the constraint ``c``; appends their
    rows and parameters to the layout (``lay.ng`` and ``lay.np`` grow;
    ``lay.constraint_rows[name][place]`` are (places, rows) row indices,
    ``lay.p_constraint[name]`` the parameter indices)."""
    name = c.name
    kernel = constraint_kernel(structure.model, structure.scheme, c)
    par = lay.np + np.arange(kernel.parameters)
    lay.np += kernel.parameters
    lay.p_constraint[name] = par
    m = len(kernel.items)
    rows = {}
    blocks = []
    for place in places_of(lay, c.place):
        count = lay.N + 1 if place == "node" else lay.N
        rows[place] = lay.ng + np.arange(count * m).reshape(count, m)
        lay.ng += count * m
        if place == "interval":
            var = interval_vars
            pars = np.vstack([w_index, np.tile(par[:, None], (1, count))])
        else:
            index = lay.node if place == "node" else lay.mid
            var = index.T
            pars = np.tile(par[:, None], (1, count))
        blocks.append(Block(f"con_{place}_{name}", kernel.function, var, pars,
                            rows[place].T))
    lay.constraint_rows[name] = rows
    return blocks


def ones(lay, structure) -> dict[str, dict[str, np.ndarray]]:
    """The enforced fractions of every constraint that keeps them, at every place: all
    1, each array (places, items) (:meth:`~planner.constraints.Constraint.
    initial_factors`)."""
    out = {}
    for c in structure.constraints:
        fractions = c.initial_factors(lay, structure)
        if fractions is not None:
            out[c.name] = fractions
    return out


def row_ones(c, lay, structure) -> dict[str, np.ndarray]:
    """The fractions of the point or interval rows of ``c`` at every place: all 1."""
    items = int(constraint_kernel(structure.model, structure.scheme, c).items.max()) + 1
    return {place: np.ones((lay.N + 1 if place == "node" else lay.N, items))
            for place in places_of(lay, c.place)}


def fill_constraint_numbers(problem, built, factors, lbg: np.ndarray, ubg: np.ndarray,
                            p: np.ndarray) -> None:
    """The bounds and parameters of every constraint's rows of ``built`` (in place),
    each filling its own (:meth:`~planner.constraints.Constraint.fill_numbers`);
    ``factors`` the :class:`~planner.collocation.bounds.PointFactors` in force."""
    for c in built.structure.constraints:
        c.fill_numbers(problem, built, factors, lbg, ubg, p)


def fill_rows(c, problem, built, factors, lbg: np.ndarray, ubg: np.ndarray,
              p: np.ndarray) -> None:
    """The bounds (from its fractions in ``factors.constraints``) and the parameters of
    the point or interval rows of ``c`` (in place)."""
    lay, s = built.layout, built.structure
    name = c.name
    kernel = constraint_kernel(s.model, s.scheme, c)
    p[lay.p_constraint[name]] = c.parameters(problem)
    for place, rows in lay.constraint_rows[name].items():
        low, high = c.row_bounds(problem, factors.constraints[name][place][:, kernel.items])
        lbg[rows], ubg[rows] = low, high


def tighten_constraints(problem, structure, factors, check, margin: float,
                        midpoints: bool) -> list[str]:
    """Ask every constraint of ``structure`` to tighten itself where ``check`` found it
    exceeded (:meth:`~planner.constraints.Constraint.tighten`); what each tightened, in
    words, in order."""
    words = (c.tighten(problem, factors, check, margin, midpoints)
             for c in structure.constraints)
    return [w for w in words if w]


def tighten_rows(c, factors, check, margin: float, midpoints: bool) -> str:
    """Lower the enforced fractions of ``c`` (``factors.constraints[name]``) on every
    interval where ``check`` found it exceeded (its kind's rule, the usage at the
    interval's collocation points as the reference), in place; 'the <name> rows' when
    any was lowered, else ''."""
    name = c.name
    by_place = factors.constraints.get(name)
    if by_place is None or name not in check.window:
        return ""
    over = check.over(name)
    if not np.any(over):
        return ""
    per = check.per_interval
    points = [0, per // 2, per] if midpoints else [0, per]
    with np.errstate(divide="ignore", invalid="ignore"):
        new = check.kinds[name].tightened(check.at_samples(name, points),
                                           check.usage(name), margin)
    for j, i in zip(*np.nonzero(over), strict=True):
        for place, f in by_place.items():
            for k in ((j, j + 1) if place == "node" else (j,)):
                f[k, i] = min(f[k, i], new[j, i])
    return f"the {name.replace('_', ' ')} rows"


def stage_rows(c, structure, P, par):
    """The point or interval rows of ``c`` in the stage form (see
    :meth:`~planner.constraints.Constraint.stage_rows`): its kernel at every node, or on
    every stage with the interval's fraction 1 / N of the duration."""
    f = constraint_kernel(structure.model, structure.scheme, c).function
    w = ca.DM(1.0 / structure.N)

    def node(z) -> list:
        return [("node", f(z, P[par]), False)] if c.place == "point" else []

    def interval(u) -> list:
        return [("interval", f(u, ca.vertcat(w, P[par])), False)] \
            if c.place == "interval" else []

    return node, interval, lambda z: []
