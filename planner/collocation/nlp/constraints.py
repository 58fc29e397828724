"""The rows of the constraints of :mod:`planner.constraints` in the collocation NLP.

Each constraint a problem sets (in ``Structure.constraints``) becomes one block:
its point rows at every node and (Hermite–Simpson) midpoint, or its interval rows on
every mesh interval, with its parameters in the NLP's parameter vector. The kernels are
SX functions of the scaled variables of one place (:class:`ConstraintKernel`), made once
per (model, scheme, constraint) and evaluated by CasADi's virtual machine. The numbers of
one solve (the parameters, and bounds from the fractions of the limit enforced at each
place) are filled in per solve (:func:`fill_constraint_numbers`); the check between
points lowers those fractions where it finds an excess (:func:`tighten_constraints`).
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
                          w_index: np.ndarray) -> list[Block]:
    """The blocks of ``structure.constraints``; appends their rows and parameters to
    the layout (``lay.ng`` and ``lay.np`` grow; ``lay.constraint_rows[name][place]``
    are (places, rows) row indices, ``lay.p_constraint[name]`` the parameter indices)."""
    lay.constraint_rows, lay.p_constraint = {}, {}
    blocks = []
    for c in structure.constraints:
        name = c.name
        kernel = constraint_kernel(structure.model, structure.scheme, c)
        par = lay.np + np.arange(kernel.parameters)
        lay.np += kernel.parameters
        lay.p_constraint[name] = par
        m = len(kernel.items)
        rows = {}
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
    """The enforced fractions of every constraint at every place: all 1, each array
    (places, items)."""
    out = {}
    for c in structure.constraints:
        items = int(constraint_kernel(structure.model, structure.scheme, c).items.max()) + 1
        out[c.name] = {place: np.ones((lay.N + 1 if place == "node" else lay.N, items))
                     for place in places_of(lay, c.place)}
    return out


def fill_constraint_numbers(problem, built, factors: dict, lbg: np.ndarray,
                            ubg: np.ndarray, p: np.ndarray) -> None:
    """The bounds (from ``factors``, the enforced fractions) and the parameters of every
    constraint row of ``built`` (in place)."""
    lay, s = built.layout, built.structure
    for c in s.constraints:
        name = c.name
        kernel = constraint_kernel(s.model, s.scheme, c)
        p[lay.p_constraint[name]] = c.parameters(problem)
        for place, rows in lay.constraint_rows[name].items():
            low, high = c.row_bounds(problem, factors[name][place][:, kernel.items])
            lbg[rows], ubg[rows] = low, high


def tighten_constraints(factors: dict, check, margin: float, midpoints: bool) -> list[str]:
    """Lower the enforced fractions of each constraint on every interval where
    ``check`` found it exceeded (its kind's rule, the usage at the interval's
    collocation points as the reference), in place; the names of those tightened."""
    per = check.per_interval
    points = [0, per // 2, per] if midpoints else [0, per]
    tightened = []
    for name, by_place in factors.items():
        if name not in check.window:
            continue
        over = check.over(name)
        if not np.any(over):
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            new = check.kinds[name].tightened(check.at_samples(name, points),
                                               check.usage(name), margin)
        for j, i in zip(*np.nonzero(over), strict=True):
            for place, f in by_place.items():
                for k in ((j, j + 1) if place == "node" else (j,)):
                    f[k, i] = min(f[k, i], new[j, i])
        tightened.append(name)
    return tightened
