r"""The surface every constraint fills in: one object that every method consumes.

A :class:`Constraint` is a limit on the motion. It is a kind of the check between
points (it subclasses :class:`~planner.check.kinds.base.LimitKind`: its usage on the
dense grid, its items, its tolerance and its tightening rule) and it says, for the
methods, how to enforce itself:

- **collocation** (:mod:`planner.collocation.nlp.constraints`): symbolic rows of the
  motion at each collocation point (``place = 'point'``: a function of one point's
  ``q, qd, qdd``) or over each mesh interval (``place = 'interval'``: a function of the
  interval's end points, its midpoint for Hermite–Simpson and its length, so of the
  jerk too), normalised so that the rows must lie in ``[low(f), high(f)]`` where ``f``
  is the fraction of the limit enforced at that place (1 until the check between
  points tightens it). Its numbers (the limit, a direction) are NLP parameters, so one
  built NLP serves every value.
- **retiming** (:mod:`planner.retime`): where the constraint is linear in TOPPRA's
  ``(sdd, sd^2)`` along a fixed path, an upper bound of ``sd^2`` per gridpoint
  (:meth:`Constraint.path_speed_bound`); where it depends on the path's geometry only,
  a sentence when the path breaks it (:meth:`Constraint.path_failure`).

Where the rows and their numbers go is the constraint's too, through a few hooks with
a default for rows of the kinds above (:mod:`planner.collocation.nlp.constraints`):
:meth:`Constraint.blocks` (its blocks in the NLP), :meth:`Constraint.fill_numbers` (their
bounds and parameters per solve), :meth:`Constraint.tighten` (after the check between
points), :meth:`Constraint.stage_rows` (its rows in the stage form of
:mod:`planner.collocation.stage`). A constraint whose rows are not one kernel per place
overrides them: the clearance (:mod:`planner.constraints.clearance`: a compiled kernel
per obstacle kind, one copy per obstacle) and the tool targets
(:mod:`planner.constraints.targets`: equalities at one node each). Those two are not
limits (``limit = False``): :func:`active` and :func:`constraints` list them only with
``every=True``.

Its guarantee between points is the check between points: the dense grid measures the
usage everywhere, and a method tightens ``f`` where it is exceeded and solves again
(``between = 'checked'``); or the rows bound the quantity over the whole interval
(``between = 'bounded'``, e.g. a jerk that is linear on an interval, bounded at both
ends), and the check then only confirms it.

Adding a constraint is one file in this folder (imported automatically) that
subclasses :class:`Constraint` and registers an instance with
:func:`register_constraint` (then every problem it ``applies`` to has it); or, from a
script, an instance in ``Problem.constraints`` (that problem only). See
``docs/architecture.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from planner.check.kinds.base import CheckContext, LimitKind, register

if TYPE_CHECKING:  # annotations only
    from planner.model import RobotModel
    from planner.problem import Problem


class Constraint(LimitKind):
    """A limit on the motion, enforced by every method and checked between points.

    Attributes (besides :class:`LimitKind`'s):
        key: the scenario key that sets it (for messages and the method registry).
        place: 'point' (rows at every collocation point), 'interval' (rows over every
            mesh interval) or 'state' (a bound of a point's own quantity: the joint
            limits, :mod:`planner.constraints.joint_limits`).
        between: 'bounded' when the rows hold over the whole interval, 'checked' when
            the check between points guards what lies between them.
        bounds_path_speed: whether :meth:`path_speed_bound` bounds TOPPRA's ``sd^2``.
        limit: whether it is one of the limits of the motion (named among them where
            a problem's limits are listed: ``planner check``'s line, the report's list,
            the refusals of the jerk-limited timing); the clearance and the tool targets
            are not (where the motion goes, not how), and are transcribed only.
        report_section: whether its report is a section of its own
            (:meth:`report_lines`) rather than a line of the constraints' list.
    """

    key: ClassVar[str] = ""
    place: ClassVar[str] = "point"
    between: ClassVar[str] = "checked"
    bounds_path_speed: ClassVar[bool] = False  # whether path_speed_bound gives a bound
    limit: ClassVar[bool] = True  # one of the motion's limits (see the docstring)
    report_section: ClassVar[bool] = False  # its report is report_lines(), not a line

    # -- when it applies --------------------------------------------------------------
    def applies_to(self, problem: Problem) -> bool:
        """Whether ``problem`` sets this constraint (default: the check kind's rule)."""
        return self.applies(CheckContext(problem.robot, problem.limits, problem))

    # -- the collocation's rows -------------------------------------------------------
    def parameter_size(self, model: RobotModel) -> int:
        """How many numbers the rows take as parameters (constant per model)."""
        return 0

    def parameters(self, problem: Problem) -> np.ndarray:
        """The parameter values of ``problem``, shape (:meth:`parameter_size`,)."""
        return np.zeros(0)

    def point_rows(self, model: RobotModel, q, qd, qdd, p) -> Any:
        """The rows at one collocation point (``place = 'point'``): a CasADi column of
        the point's positions, velocities and accelerations (each (n, 1)) and the
        parameters ``p``."""
        raise NotImplementedError

    def interval_rows(self, model: RobotModel, scheme, start, mid, end, h, p) -> Any:
        """The rows over one mesh interval (``place = 'interval'``): ``start``, ``end``
        (and ``mid`` for schemes with midpoints, else None) are ``(q, qd, qdd)``
        triples, ``h`` the interval's length [s] and ``scheme`` the collocation scheme
        (:class:`~planner.collocation.schemes.Scheme`)."""
        raise NotImplementedError

    def row_items(self, model: RobotModel, scheme) -> np.ndarray:
        """The check item of each row (an index into :meth:`items`), shape (rows,): the
        tightening of an item lowers the fraction of its rows."""
        raise NotImplementedError

    def row_bounds(self, problem: Problem, factor: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The bounds ``(low, high)`` of rows whose enforced fraction of the limit is
        ``factor`` (any shape; default: ``-factor <= row <= factor``)."""
        f = np.asarray(factor, float)
        return -f, f

    # -- where its rows go (defaults: point or interval rows, nlp/constraints.py) -------
    def blocks(self, lay, structure, interval_vars: np.ndarray, w_index: np.ndarray
               ) -> list:
        """The blocks (:class:`~planner.collocation.nlp.blocks.Block`) of its rows in the
        collocation NLP of ``structure``, appending their rows and parameters to the
        layout ``lay`` (``lay.ng``, ``lay.np`` grow; its rows by place in
        ``lay.constraint_rows[name]``, its parameters in ``lay.p_constraint[name]``).
        ``interval_vars`` (nu, N) are each interval's variables, ``w_index`` (1, N) the
        parameter index of its fraction of the phase. Default: :meth:`point_rows` at
        every node and midpoint, or :meth:`interval_rows` on every interval."""
        from planner.collocation.nlp.constraints import row_blocks

        return row_blocks(self, lay, structure, interval_vars, w_index)

    def library_kernel(self, structure, block: str) -> str | None:
        """The kernel of :mod:`planner.collocation.nlp.kernels` that its block named
        ``block`` evaluates, compiled with the NLP's other kernels (default None)."""
        return None

    def compiled(self, structure, block: str):
        """A compiled form of its block ``block``'s kernel (function and derivatives,
        :mod:`planner.collocation.nlp.compiled`), or None to evaluate the SX kernel.
        Default: for the rows of :meth:`blocks`' default (one kernel per place), the
        planner's own constraints' kernel compiled into the kernel cache
        (:func:`~planner.collocation.nlp.compiled.compiled_constraint`; a script's own
        constraint keeps the SX kernel)."""
        if type(self).blocks is not Constraint.blocks:
            return None
        from planner.collocation.nlp.compiled import compiled_constraint

        return compiled_constraint(structure.model, structure.scheme, self)

    def initial_factors(self, lay, structure) -> dict | None:
        """The fractions of the limit it enforces at each place of a new solve: place ->
        (places, items) ones (default), or None when it keeps no fractions."""
        from planner.collocation.nlp.constraints import row_ones

        return row_ones(self, lay, structure)

    def start_notes(self, problem: Problem, layout, factors) -> list[str]:
        """Adjust ``factors`` (in place) to ``problem`` before the first solve on a new
        layout; notes saying what was done (default: nothing)."""
        return []

    def fill_numbers(self, problem: Problem, built, factors, lbg: np.ndarray,
                     ubg: np.ndarray, p: np.ndarray) -> None:
        """Its rows' bounds and its parameters for ``problem`` in ``built`` (an NLP or
        the stage form's view of one), in place; ``factors`` the
        :class:`~planner.collocation.bounds.PointFactors` in force. Default: the
        parameters, and :meth:`row_bounds` of each row's fraction."""
        from planner.collocation.nlp.constraints import fill_rows

        fill_rows(self, problem, built, factors, lbg, ubg, p)

    def tighten(self, problem: Problem, factors, check, margin: float,
                midpoints: bool) -> str:
        """Lower what it enforces where ``check`` found it exceeded (in place in
        ``factors``); what was tightened, in words, or ''. Default: the fractions of its
        rows on each such interval, by the kind's :meth:`tightened` rule."""
        from planner.collocation.nlp.constraints import tighten_rows

        return tighten_rows(self, factors, check, margin, midpoints)

    def stage_parameters(self, structure, take) -> Any:
        """Its parameters in the stage form (:mod:`planner.collocation.stage`):
        ``take(size)`` gives the next ``size`` indices of the parameter vector; returns
        what :meth:`stage_rows` and :meth:`fill_numbers` find in
        ``p_constraint[name]``."""
        from planner.collocation.nlp.constraints import constraint_kernel

        return take(constraint_kernel(structure.model, structure.scheme, self).parameters)

    def stage_rows(self, structure, P, par):
        """Its rows in the stage form: ``(node, interval, end)``, functions of a node's
        scaled ``z`` = (q, qd, qdd) (every node), of an interval's scaled ``u`` =
        (z_0, T, z_1) (the stage that starts it) and of the last node's ``z`` (after
        every other row there), each giving ``[(place, expression, equality)]``; the
        rows of each place are ``constraint_rows[name][place]``. ``P`` is the parameter
        symbol, ``par`` what :meth:`stage_parameters` returned."""
        from planner.collocation.nlp.constraints import stage_rows

        return stage_rows(self, structure, P, par)

    def guess_slowdown(self, problem: Problem, q: np.ndarray, qd: np.ndarray) -> float:
        """How many times slower a guessed motion through the states ``q``, ``qd``
        ((m, n) each) must go to keep this constraint, for a quantity that scales with
        the speed (default 1: the guess is left as it is)."""
        return 1.0

    def sure_failure(self, problem: Problem) -> str:
        """A sentence when a point the problem fixes (the start, a joint-space target)
        breaks this constraint, so that no motion can keep it, else ''."""
        return ""

    # -- the retiming -----------------------------------------------------------------
    def path_speed_bound(self, problem: Problem, q: np.ndarray, qs: np.ndarray,
                         factor: float) -> np.ndarray | None:
        """An upper bound of ``sd^2`` at each gridpoint of a fixed path where this
        constraint is one (``q``, ``qs``: the path and its derivative, (K, n)), with
        ``factor`` the fraction of the limit enforced; None when it is not one."""
        return None

    def path_failure(self, problem: Problem, path) -> str:
        """A sentence when the fixed ``path`` breaks this constraint whatever its
        timing, else ''."""
        return ""

    # -- the report -------------------------------------------------------------------
    def report_line(self, problem: Problem, worst: float) -> str:
        """One line for the report: what was limited and the worst usage on the grid."""
        return f"{self.name}: worst usage {worst:.4g} of the {self.unit_word}"

    def report_lines(self, result) -> list[str]:
        """Its own section of the report (``report_section``), its first line blank, or
        [] (default: none; its line is in the constraints' list)."""
        return []


class JointBound(Constraint):
    """A bound ``|x_i| <= B_i`` per joint held in the limits in force
    (``Limits.<name>``, None when no joint has one, +inf for a joint without): rows
    ``x_i / B_i`` with ``1 / B_i`` (0 for none) as parameters, the items the joints."""

    def bound(self, limits) -> np.ndarray | None:
        return getattr(limits, self.name, None)

    def applies(self, ctx):
        return self.bound(ctx.limits) is not None

    def parameter_size(self, model):
        return model.n

    def parameters(self, problem):
        return inverse_bounds(self.bound(problem.limits), problem.robot.n)


_CONSTRAINTS: dict[str, Constraint] = {}


def register_constraint(constraint: Constraint, *, check: bool = True) -> Constraint:
    """Register ``constraint`` as a constraint of the methods and, unless ``check`` is
    False (nothing to measure between points: the tool targets, held at their nodes), as
    a check kind."""
    if check:
        register(constraint)
    _CONSTRAINTS[constraint.name] = constraint
    return constraint


def constraints(*, every: bool = False) -> dict[str, Constraint]:
    """Every registered limit by name, in registration order; with ``every``, the
    constraints that are not limits too (the tool targets, the clearance: first)."""
    return {name: c for name, c in _CONSTRAINTS.items() if every or c.limit}


def active(problem: Problem, *, joints: bool = False, every: bool = False
           ) -> tuple[Constraint, ...]:
    """The limits ``problem`` sets beyond the joint limits: the registered ones that
    apply to it, in registration order, then its own (``Problem.constraints``). With
    ``joints``, the joint limits that every problem has come first
    (:mod:`planner.constraints.joint_limits`: ``place = 'state'``). With ``every``, the
    constraints that are not limits and apply (the tool targets, the clearance) follow
    the limits."""
    own = tuple(getattr(problem, "constraints", ()))
    chosen = [c for c in _CONSTRAINTS.values()
              if (joints or c.place != "state") and c.applies_to(problem)]
    limits = tuple(c for c in chosen if c.limit) + own
    return limits + tuple(c for c in chosen if not c.limit) if every else limits


def joint_limit_constraints() -> tuple[Constraint, ...]:
    """The joint limits (position, velocity, acceleration, effort), in that order."""
    return tuple(c for c in _CONSTRAINTS.values() if c.place == "state")


def bound_fraction(value: np.ndarray, bound: np.ndarray | None) -> np.ndarray:
    """``|value| / bound`` per joint, 0 where a joint has no bound (``inf``)."""
    value = np.asarray(value, float)
    if bound is None:
        return np.zeros_like(value)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(bound), np.abs(value) / bound, 0.0)


def inverse_bounds(bound: np.ndarray | None, n: int) -> np.ndarray:
    """``1 / bound`` per joint, 0 where there is none: the parameters of rows
    ``value / bound``."""
    if bound is None:
        return np.zeros(n)
    b = np.asarray(bound, float)
    with np.errstate(divide="ignore"):
        return np.where(np.isfinite(b), 1.0 / b, 0.0)
