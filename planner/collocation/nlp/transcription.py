"""Transcription: the collocation NLP of a problem structure, built once per process.

:func:`build_nlp` lays the kernels of :mod:`planner.collocation.nlp.kernels` over the mesh
(:class:`~planner.collocation.nlp.structure.Layout`) as blocks, assembles the NLP with its
exact derivatives (:mod:`planner.collocation.nlp.blocks`) and keeps the result in a cache
keyed by the :class:`~planner.collocation.nlp.structure.Structure`; the IPOPT solver objects
are made from it on demand (:meth:`BuiltNLP.make_solver`). The numbers of one problem
(bounds, parameters, initial point) are set per solve.

The NLP:

- variables: phase durations T_p [s]; at every node and (Hermite–Simpson) midpoint,
  q / q_s, qd / qd_s, qdd / qdd_s (:mod:`planner.collocation.nlp.scaling`);
- constraints: tau(q, qd, qdd) / tau_s at every collocation point (bounds: the effort
  limits); the scheme's defects (zero); the sum of the phase durations when there are
  several phases; and the rows of each constraint of ``Structure.constraints`` (the
  tool targets, the clearance, the limits), each laid out by the constraint itself
  (:meth:`planner.constraints.Constraint.blocks`, compiled where it says how);
- objective: time_weight * sum_p T_p + torque_weight * sum over intervals of the
  scheme's quadrature of sum_i (tau_i / effort_i)^2, plus, for minimum time, an optional
  smoothing term (:func:`smoothing_weights`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from planner import caches
from planner.collocation.nlp.blocks import ORACLE_OPTIONS, AssembledNLP, Block, assemble
from planner.collocation.nlp.compiled import compiled_kernel, library
from planner.collocation.nlp.constraints import add_constraint_blocks
from planner.collocation.nlp.kernels import Kernels, build_kernels
from planner.collocation.nlp.structure import Layout, Structure
from planner.threads import limit_blas_threads


@dataclass(eq=False)
class LaidOut:
    """The blocks of a structure's NLP laid over its mesh, not yet assembled (cheap: no
    derivative is made, the compiled kernels are loaded from their libraries).

    Attributes:
        structure, layout, kernels: as :class:`BuiltNLP`'s; ``layout`` numbers every
            row, those a screened NLP leaves out included.
        blocks: every block, rows in the layout's numbering.
        replace: by block name, the compiled (function, derivatives) evaluated instead
            of its SX function.
        note: how the kernels are evaluated (compiled or not).
    """

    structure: Structure
    layout: Layout
    kernels: Kernels
    blocks: list[Block]
    replace: dict
    note: str

    def function(self, block: Block) -> ca.Function:
        """What the NLP evaluates ``block`` with: its compiled kernel, else its own."""
        fast = self.replace.get(block.name)
        return block.function if fast is None else fast[0]


@dataclass(eq=False)
class BuiltNLP:
    """A built NLP and what is needed to fill in and read its vectors.

    The vectors the planner fills and reads (bounds, multipliers, constraint values)
    follow the layout, every row of the structure in it. A screened NLP (``rows`` not
    None) holds only some of the clearance rows in its g: :meth:`nlp_rows` and
    :meth:`layout_rows` translate (:func:`planner.collocation.ipopt.run` does, at the
    solver).

    Attributes:
        structure, layout, kernels: what it was built from.
        nlp: the assembled callbacks.
        build_time: wall time of the build [s].
        notes: how the kernels are evaluated (compiled or not).
        laid: the blocks it was assembled from (every row of the layout).
        rows: the layout rows its g holds, in order; None: every one.
        left: the layout rows left out of it (empty: none).
    """

    structure: Structure
    layout: Layout
    kernels: Kernels
    nlp: AssembledNLP
    build_time: float
    notes: list[str] = field(default_factory=list)
    solvers: dict = field(default_factory=dict)  # filled by planner.collocation.ipopt
    laid: LaidOut | None = None
    rows: np.ndarray | None = None
    left: tuple[int, ...] = ()

    def nlp_rows(self, values: np.ndarray) -> np.ndarray:
        """A vector over the layout's rows as the NLP's g holds it."""
        values = np.asarray(values, float).ravel()
        return values if self.rows is None else values[self.rows]

    def layout_rows(self, values: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """A vector over the NLP's g as the layout numbers it, ``fill`` on the rows left
        out."""
        values = np.asarray(values, float).ravel()
        if self.rows is None:
            return values
        out = np.full(self.layout.ng, fill)
        out[self.rows] = values
        return out

    def make_solver(self, name: str, options: dict) -> ca.Function:
        """A new IPOPT solver of this NLP with ``options`` (CasADi nlpsol options); f
        and g evaluated by the compiled kernels where there are some
        (:attr:`AssembledNLP.oracle`)."""
        limit_blas_threads()
        opts = dict(options, **ORACLE_OPTIONS)
        opts.update(grad_f=self.nlp.grad_f, jac_g=self.nlp.jac_g, hess_lag=self.nlp.hess_lag)
        return ca.nlpsol(f"collocation_{name}", "ipopt", self.nlp.oracle, opts)


# the built NLPs, and the blocks they are assembled from (cleared with them)
_BUILT = caches.cache("collocation.nlp", 32)


def is_built(structure: Structure, left: tuple[int, ...] = ()) -> bool:
    """Whether the NLP of ``structure`` (without the rows ``left``) is already built in
    this process."""
    return (structure, tuple(left)) in _BUILT


def build_nlp(structure: Structure, left: tuple[int, ...] = ()) -> BuiltNLP:
    """The NLP of ``structure``, built on first use and then taken from the cache
    ``collocation.nlp`` (see :mod:`planner.caches`); without the layout rows ``left``
    (clearance rows screened out: :func:`planner.collocation.nlp.clearance.
    screened_rows`), each set its own NLP from the same laid-out blocks and compiled
    kernels."""
    key = (structure, tuple(int(r) for r in left))
    return _BUILT.get_or_make(key, lambda: _build(structure, key[1]))


def lay_out(structure: Structure) -> LaidOut:
    """The blocks of ``structure``'s NLP over its layout (made once per process and
    structure; kept in the cache ``collocation.nlp`` with the NLPs built from them)."""
    return _BUILT.get_or_make(("laid out", structure), lambda: _lay_out(structure))


def _build(s: Structure, left: tuple[int, ...] = ()) -> BuiltNLP:
    t0 = time.perf_counter()
    laid = lay_out(s)
    lay = laid.layout
    if not left:
        nlp = assemble(laid.blocks, lay.nx, lay.np, lay.ng, replace=laid.replace)
        return BuiltNLP(s, lay, laid.kernels, nlp, time.perf_counter() - t0, [laid.note],
                        laid=laid)
    rows = np.setdiff1d(np.arange(lay.ng), np.asarray(left, int))
    blocks = without_rows(laid.blocks, rows, lay.ng)
    nlp = assemble(blocks, lay.nx, lay.np, len(rows), replace=laid.replace)
    return BuiltNLP(s, lay, laid.kernels, nlp, time.perf_counter() - t0, [laid.note],
                    laid=laid, rows=rows, left=left)


def without_rows(blocks: list[Block], rows: np.ndarray, ng: int) -> list[Block]:
    """``blocks`` with only the rows ``rows`` (layout numbering, sorted) in g, renumbered
    in their order: an output of a left-out row gets the row index -1 (evaluated, not
    in g), and a copy with every output left out is dropped."""
    compact = np.full(ng, -1)
    compact[rows] = np.arange(len(rows))
    out = []
    for b in blocks:
        if b.row_index is None:
            out.append(b)
            continue
        index = compact[b.row_index]
        keep = np.any(index >= 0, axis=0)
        if np.all(keep) and np.all(index >= 0):
            out.append(dataclasses.replace(b, row_index=index))
        elif np.any(keep):
            out.append(Block(b.name, b.function, b.var_index[:, keep],
                             b.par_index[:, keep], index[:, keep]))
    return out


def _lay_out(s: Structure) -> LaidOut:
    kernels = build_kernels(s.model, s.scheme)
    scheme = kernels.scheme
    defects = kernels.interval.size1_out(0)
    lay = Layout(s, defects, scheme.midpoints, kernels.interior.size1_out(0))
    N, P = lay.N, lay.P
    none = np.zeros((0, N + 1), int)
    interval_vars = np.hstack([lay.node[:-1]] + ([lay.mid] if scheme.midpoints else [])
                              + [lay.t_interval[:, None], lay.node[1:]]).T
    w = lay.p_w[None, :]
    blocks = [
        Block("node", kernels.point, lay.node.T, none, lay.rows_node.T),
        Block("interval", kernels.interval, interval_vars, w, lay.rows_interval.T),
    ]
    if s.interior:
        blocks.append(Block("interior", kernels.interior, interval_vars, w,
                            lay.rows_interior.T))
    if scheme.midpoints:
        blocks.append(Block("mid", kernels.point, lay.mid.T, np.zeros((0, N), int),
                            lay.rows_mid.T))
    if len(lay.chain):
        blocks.append(Block("chain", _difference(), lay.chain.T,
                            np.zeros((0, len(lay.chain)), int), lay.rows_chain[None, :]))
    if s.objective != "minimum_torque":
        blocks.append(Block("time", _linear("plc_time", 1, weighted=True), lay.t[None, :],
                            np.tile(lay.p_weights[:1], (1, P)), None))
    if s.objective != "minimum_time":
        tpar = np.vstack([w, np.tile(lay.p_inv_effort2[:, None], (1, N)),
                          np.tile(lay.p_weights[1:], (1, N))])
        blocks.append(Block("torque", kernels.torque, interval_vars, tpar, None))
    if s.regularized:
        blocks.append(Block("smooth", kernels.smooth, interval_vars, lay.p_reg[None, :], None))
    kernel_of = {"node": "point", "mid": "point", "interval": "interval",
                 "interior": "interior", "torque": "torque", "smooth": "smooth"}
    owned = add_constraint_blocks(lay, s, interval_vars, w)  # each constraint's own
    for _, own in owned:
        blocks += own
    if P > 1:
        blocks.append(Block("duration", _linear("plc_duration", P), lay.t[:, None],
                            np.zeros((0, 1), int), np.array([[lay.row_duration]])))

    owner = {b.name: c for c, own in owned for b in own}
    for name, c in owner.items():
        kname = c.library_kernel(s, name)
        if kname is not None:
            kernel_of[name] = kname
    used = tuple(dict.fromkeys(kernel_of[b.name] for b in blocks if b.name in kernel_of))
    _, note = library(s.model, s.scheme, used)  # compiled at once, those used only
    replace = {}
    for b in blocks:
        kname = kernel_of.get(b.name)
        if b.name in owner:
            fast = owner[b.name].compiled(s, b.name)
        else:
            fast = compiled_kernel(s.model, s.scheme, kname) if kname else None
        if fast is not None:
            replace[b.name] = fast
    return LaidOut(s, lay, kernels, blocks, replace, note)


def _linear(name: str, size: int, weighted: bool = False) -> ca.Function:
    """sum(u) (or weight * sum(u)) as a kernel."""
    u = ca.SX.sym("u", size)
    p = ca.SX.sym("p", 1 if weighted else 0)
    out = p[0] * ca.sum1(u) if weighted else ca.sum1(u)
    return ca.Function(name, [u, p], [out])


def _difference() -> ca.Function:
    """u[1] - u[0] as a kernel."""
    u = ca.SX.sym("u", 2)
    return ca.Function("plc_difference", [u, ca.SX.sym("p", 0)], [u[1] - u[0]])


def smoothing_weights(layout: Layout, w: np.ndarray, phase_durations: np.ndarray,
                      epsilon: float) -> np.ndarray:
    r"""Per-interval weights of the smoothing term, shape (N,).

    The term is :math:`\epsilon \sum_j (h_j / T) \sum_k \|\Delta \tilde a_{jk}\|^2 \, T`
    over the differences of the scaled accelerations between consecutive collocation
    points of each interval (doubled for Hermite–Simpson's two half steps), with
    ``h_j`` and ``T`` from the guess: it adds ``epsilon`` times a mean squared
    acceleration jump [s] to the duration, vanishes as the mesh is refined (a jump of
    size ``A`` costs ``epsilon h A^2``), and damps the node-to-node chattering that
    singular arcs of minimum-time motions otherwise show.
    """
    h = w * phase_durations[layout.phase_of]
    return epsilon * h
