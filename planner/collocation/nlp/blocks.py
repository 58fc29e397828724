"""A block-structured NLP: many copies of a few small functions, assembled with their
exact derivatives.

A collocation NLP repeats the same small computation at every mesh point: the inverse
dynamics at a node, the collocation equations of an interval. Each such family is a
:class:`Block`: one SX ``casadi.Function`` ``(u, p) -> out`` of a few local variables
``u`` (gathered from the decision vector ``x``) and local parameters ``p`` (gathered
from the parameter vector), applied at ``count`` places. :func:`assemble` derives each
block's Jacobian and the Hessian of its weighted outputs once, in SX on the block's
handful of variables, and builds the NLP's callbacks as ``map`` calls of these small
functions followed by constant sparse scatters into the global matrices. The cost of
building does not grow with the mesh, and evaluation touches each block once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from planner import caches


@dataclass(frozen=True, eq=False)
class Block:
    """One family of identical local functions.

    Attributes:
        name: a label (also the prefix of the derived functions' names).
        function: SX function ``(u (nu,), p (np,)) -> out (m,)``.
        var_index: indices into x of each copy's ``u``, shape (nu, count); a copy must
            not use the same variable twice.
        par_index: indices into the parameter vector of each copy's ``p``, shape
            (np, count) (np may be 0).
        row_index: rows of g of each copy's outputs, shape (m, count), -1 for an output
            left out of g (evaluated, its multiplier 0: a screened row); None for an
            objective term (m must then be 1; the copies are summed into f).
    """

    name: str
    function: ca.Function
    var_index: np.ndarray
    par_index: np.ndarray
    row_index: np.ndarray | None = None

    @property
    def count(self) -> int:
        return int(self.var_index.shape[1])

    @property
    def is_objective(self) -> bool:
        return self.row_index is None


@dataclass(frozen=True)
class LocalDerivatives:
    """A block's derivative functions and the local patterns of their nonzeros."""

    jac: ca.Function  # (u, p) -> nonzeros of d out / du (dense column)
    jac_rows: np.ndarray
    jac_cols: np.ndarray
    hess: ca.Function  # (u, p, lam (m,)) -> nonzeros of triu(d2 (lam . out) / du2)
    hess_rows: np.ndarray
    hess_cols: np.ndarray


_DERIVATIVES = caches.cache("collocation.derivatives", 256)


def local_derivatives(f: ca.Function) -> LocalDerivatives:
    """The Jacobian and Lagrangian Hessian of the SX function ``f(u, p)`` as SX
    functions of its locals, named after it (computed once per function)."""
    return _DERIVATIVES.get_or_make(f, lambda: _derive(f))


def _derive(f: ca.Function) -> LocalDerivatives:
    u = ca.SX.sym("u", f.size1_in(0))
    p = ca.SX.sym("p", f.size1_in(1))
    out = f(u, p)
    lam = ca.SX.sym("lam", out.size1())
    J = ca.jacobian(out, u)
    H = ca.triu(ca.hessian(ca.dot(lam, out), u)[0])
    jr, jc = J.sparsity().get_triplet()
    hr, hc = H.sparsity().get_triplet()
    jac = ca.Function(f"{f.name()}_jac", [u, p], [_nonzeros(J)])
    hess = ca.Function(f"{f.name()}_hess", [u, p, lam], [_nonzeros(H)])
    return LocalDerivatives(jac, np.array(jr, int), np.array(jc, int),
                            hess, np.array(hr, int), np.array(hc, int))


def _nonzeros(expr: ca.SX) -> ca.SX:
    nz = expr.nonzeros()
    return ca.vertcat(*nz) if nz else ca.SX(0, 1)


@dataclass
class AssembledNLP:
    """The NLP's callbacks as MX functions, ready for ``nlpsol``.

    Attributes:
        nlp: {'x', 'p', 'f', 'g'} MX expressions of the SX block functions (which
            CasADi can differentiate).
        oracle: the same with each block's ``replace`` function (compiled code):
            what IPOPT evaluates f and g with (:data:`ORACLE_OPTIONS`); equal to
            ``nlp`` where no block is replaced.
        grad_f: (x, p) -> (f, grad_f).
        jac_g: (x, p) -> (g, jac_g).
        hess_lag: (x, p, lam_f, lam_g) -> triu of the Lagrangian Hessian.
        nx, np, ng: sizes.
    """

    nlp: dict
    grad_f: ca.Function
    jac_g: ca.Function
    hess_lag: ca.Function
    nx: int
    np: int
    ng: int
    functions: dict[str, ca.Function] = field(default_factory=dict)
    oracle: dict = field(default_factory=dict)


# nlpsol options for a solver on AssembledNLP.oracle, whose compiled functions have no
# derivatives: IPOPT's derivatives are the callbacks (grad_f, jac_g, hess_lag), and the
# parameters' multipliers, the one thing nlpsol would differentiate the oracle for, are
# not used.
ORACLE_OPTIONS = {"calc_lam_p": False, "no_nlp_grad": True}


def _gather(vec: ca.MX, index: np.ndarray) -> ca.MX:
    """``vec`` at ``index`` (nu, count), as an (nu, count) MX."""
    nu, count = index.shape
    if nu == 0:
        return ca.MX(0, count)
    flat = index.ravel(order="F").tolist()
    return ca.reshape(vec[flat], nu, count)


def _scatter_matrix(targets: np.ndarray, size: int) -> ca.DM:
    """Sparse 0/1 matrix (size, len(targets)) that sums entry i into row targets[i]."""
    cols = list(range(len(targets)))
    sp = ca.Sparsity.triplet(size, len(targets), targets.tolist(), cols)
    return ca.DM(sp, 1.0)


def assemble(blocks: list[Block], nx: int, np_: int, ng: int,
             replace: dict[str, tuple[ca.Function, LocalDerivatives]] | None = None
             ) -> AssembledNLP:
    """Assemble the NLP and its exact first and second derivatives.

    Args:
        blocks: the constraint and objective blocks; together the constraint blocks must
            cover every row of g exactly once.
        nx, np_, ng: sizes of x, p and g.
        replace: by block name, (function, derivatives) to evaluate instead of the SX
            ones in the derivative callbacks (e.g. compiled equivalents with the same
            signatures); f and g keep the SX functions so that CasADi can still
            differentiate them.

    Returns:
        The callbacks.
    """
    replace = replace or {}
    x = ca.MX.sym("x", nx)
    p = ca.MX.sym("p", np_)
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", ng)

    g_parts, g_fast, g_rows = [], [], []
    f_terms, f_fast = [], []
    j_parts, j_r, j_c = [], [], []
    gf_parts, gf_idx = [], []
    h_parts_g, h_parts_f, h_r, h_c, hf_r, hf_c = [], [], [], [], [], []
    functions = {}
    covered = np.zeros(ng, int)
    for b in blocks:
        if b.count == 0:
            continue
        _check_block(b, nx, np_, ng)
        fun, der = replace.get(b.name) or (b.function, local_derivatives(b.function))
        functions[b.name] = fun
        U = _gather(x, b.var_index)
        P = _gather(p, b.par_index)
        # ``nlp`` keeps the SX function, which CasADi can differentiate; IPOPT's f and g
        # (``oracle``) are the fast one's.
        out = b.function.map(b.count)(U, P)
        out_fast = fun.map(b.count)(U, P) if fun is not b.function else out
        jnz = der.jac.map(b.count)(U, P)
        if b.is_objective:
            f_terms.append(ca.sum2(out))
            f_fast.append(ca.sum2(out_fast))
            gf_parts.append(ca.vec(jnz))
            gf_idx.append(b.var_index[der.jac_cols, :].ravel(order="F"))
            hnz = der.hess.map(b.count)(U, P, ca.MX.ones(1, b.count))
            h_parts_f.append(ca.vec(hnz))
            hr, hc = b.var_index[der.hess_rows, :], b.var_index[der.hess_cols, :]
            hf_r.append(np.minimum(hr, hc).ravel(order="F"))
            hf_c.append(np.maximum(hr, hc).ravel(order="F"))
        else:
            rows_b = b.row_index.ravel(order="F")
            held = rows_b >= 0  # -1: an output evaluated but left out of g
            covered[rows_b[held]] += 1
            g_parts.append(_held(ca.vec(out), held))
            g_fast.append(_held(ca.vec(out_fast), held))
            g_rows.append(rows_b[held])
            jr = b.row_index[der.jac_rows, :].ravel(order="F")
            j_parts.append(_held(ca.vec(jnz), jr >= 0))
            j_r.append(jr[jr >= 0])
            j_c.append(b.var_index[der.jac_cols, :].ravel(order="F")[jr >= 0])
            if np.all(held):
                L = _gather(lam_g, b.row_index)
            else:  # a left-out output's multiplier is 0
                L = _gather(ca.vertcat(lam_g, ca.MX.zeros(1)),
                            np.where(b.row_index >= 0, b.row_index, ng))
            hnz = der.hess.map(b.count)(U, P, L)
            h_parts_g.append(ca.vec(hnz))
            hr, hc = b.var_index[der.hess_rows, :], b.var_index[der.hess_cols, :]
            h_r.append(np.minimum(hr, hc).ravel(order="F"))
            h_c.append(np.maximum(hr, hc).ravel(order="F"))
    if np.any(covered != 1):
        bad = np.flatnonzero(covered != 1)
        raise ValueError(f"constraint rows not covered exactly once: {bad[:10].tolist()}")

    # g: a permutation of the stacked block outputs.
    rows = np.concatenate(g_rows)
    order = np.argsort(rows, kind="stable")
    g = ca.vertcat(*g_parts)[order.tolist()] if ng else ca.MX(0, 1)
    f = ca.sum1(ca.vertcat(*f_terms)) if f_terms else ca.MX(0.0)
    g2 = ca.vertcat(*g_fast)[order.tolist()] if ng else ca.MX(0, 1)
    f2 = ca.sum1(ca.vertcat(*f_fast)) if f_fast else ca.MX(0.0)

    # Jacobian of g: each row belongs to one block, so its nonzeros are a permutation.
    jr, jc = np.concatenate(j_r), np.concatenate(j_c)
    sp_j, to_nz = ca.Sparsity.triplet(ng, nx, jr.tolist(), jc.tolist(), True)
    to_nz = np.array(to_nz, int)
    if len(np.unique(to_nz)) == len(to_nz):
        inv = np.empty(len(to_nz), int)
        inv[to_nz] = np.arange(len(to_nz))
        j_nz = ca.vertcat(*j_parts)[inv.tolist()]
    else:
        j_nz = ca.mtimes(_scatter_matrix(to_nz, sp_j.nnz()), ca.vertcat(*j_parts))
    J = ca.MX(sp_j, j_nz)

    # Gradient of f (dense column) and the Hessian (upper triangle), summed.
    if gf_parts:
        gidx = np.concatenate(gf_idx)
        # IPOPT reads the gradient as a dense column.
        grad = ca.densify(ca.mtimes(_scatter_matrix(gidx, nx), ca.vertcat(*gf_parts)))
    else:
        grad = ca.MX.zeros(nx, 1)
    all_r = np.concatenate(h_r + hf_r) if (h_r or hf_r) else np.zeros(0, int)
    all_c = np.concatenate(h_c + hf_c) if (h_c or hf_c) else np.zeros(0, int)
    sp_h, h_map = ca.Sparsity.triplet(nx, nx, all_r.tolist(), all_c.tolist(), True)
    h_map = np.array(h_map, int)
    n_g_entries = sum(len(r) for r in h_r)
    terms = []
    if h_parts_g:
        terms.append(ca.mtimes(_scatter_matrix(h_map[:n_g_entries], sp_h.nnz()),
                               ca.vertcat(*h_parts_g)))
    if h_parts_f:
        terms.append(lam_f * ca.mtimes(_scatter_matrix(h_map[n_g_entries:], sp_h.nnz()),
                                       ca.vertcat(*h_parts_f)))
    h_nz = sum(terms[1:], terms[0]) if terms else ca.MX.zeros(sp_h.nnz(), 1)
    H = ca.MX(sp_h, h_nz)

    return AssembledNLP(
        nlp={"x": x, "p": p, "f": f, "g": g},
        grad_f=ca.Function("nlp_grad_f", [x, p], [f2, grad], ["x", "p"], ["f", "grad_f_x"]),
        jac_g=ca.Function("nlp_jac_g", [x, p], [g2, J], ["x", "p"], ["g", "jac_g_x"]),
        hess_lag=ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [H],
                             ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]),
        nx=nx, np=np_, ng=ng, functions=functions,
        oracle={"x": x, "p": p, "f": f2, "g": g2},
    )


def _held(values: ca.MX, held: np.ndarray) -> ca.MX:
    """The entries of ``values`` where ``held`` (all of them, unindexed, when all are)."""
    return values if np.all(held) else values[np.flatnonzero(held).tolist()]


def _check_block(b: Block, nx: int, np_: int, ng: int) -> None:
    nu, count = b.var_index.shape
    if b.function.size1_in(0) != nu or b.function.size1_in(1) != b.par_index.shape[0]:
        raise ValueError(f"block {b.name}: index shapes do not match its function")
    if b.par_index.shape[1] != count:
        raise ValueError(f"block {b.name}: par_index has the wrong number of copies")
    for c in range(count):
        if len(set(b.var_index[:, c].tolist())) != nu:
            raise ValueError(f"block {b.name}: copy {c} uses a variable twice")
    if b.var_index.size and (b.var_index.min() < 0 or b.var_index.max() >= nx):
        raise ValueError(f"block {b.name}: variable index out of range")
    if b.par_index.size and (b.par_index.min() < 0 or b.par_index.max() >= np_):
        raise ValueError(f"block {b.name}: parameter index out of range")
    if b.row_index is not None:
        if b.row_index.shape != (b.function.size1_out(0), count):
            raise ValueError(f"block {b.name}: row_index has the wrong shape")
        if b.row_index.size and (b.row_index.min() < -1 or b.row_index.max() >= ng):
            raise ValueError(f"block {b.name}: row index out of range")
    elif b.function.size1_out(0) != 1:
        raise ValueError(f"block {b.name}: an objective block must have one output")
