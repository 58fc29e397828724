"""The check between points: one guarantee for every planning method.

A method enforces the limits at its own points only (collocation points, TOPPRA
gridpoints); between them its interpolant can go past a limit. After every solve the
trajectory is sampled on a dense grid (:mod:`.grid`: :data:`PER_INTERVAL` + 1 samples on
each interval between the trajectory's breakpoints, both ends included, each interval
by its own polynomial) and every registered *kind* of limit measures its usage there
(1 at the limit). Where a usage exceeds ``1 + TOLERANCE``, the method tightens its own
bounds by the kind's rule and solves again (:func:`check_and_resolve`), until the check
passes or the method's re-solves run out (then the result fails with status
``limits_between_points``). The guarantee of a successful plan, for both methods: every
limit of every registered kind is kept within ``1 + TOLERANCE`` (0.1 %) at every sample
of the dense grid (``PER_INTERVAL + 1`` = 41 samples on every interval, both ends
included).

Public surface:

- :func:`check_trajectory` -> :class:`Check` (usage per kind, interval, item;
  ``passed``, ``worst_usage``, ``describe()``, ``limit_usage()``).
- :func:`check_and_resolve` (the loop) over a :class:`Resolvable` method object,
  returning a :class:`Refinement`.
- :class:`LimitUsage`, :func:`compute_limit_usage`: per-joint usage of the joint limits
  (the report's and the files' figure).
- :data:`PER_INTERVAL`, :data:`TOLERANCE`, :data:`MARGIN`: the numbers.

Adding a kind that only the check measures: write ONE new file in
``planner/check/kinds/`` (it is imported automatically) that subclasses
:class:`~planner.check.kinds.base.LimitKind` and registers an instance::

    from planner.check.kinds.base import LimitKind, register

    class JerkLimit(LimitKind):
        name = "jerk"                 # the key in every record (verification, notes)
        unit_word = "jerk limit"
        per_joint = True              # items are the joints (else override items())

        def applies(self, ctx):       # ctx: CheckContext(robot, limits, problem)
            return ctx.problem is not None and ctx.problem.limits.jerk is not None

        def usage(self, samples, ctx, grid=None):   # -> (samples, items) fractions
            jerk = grid.evaluate(grid.trajectory.qdd_poly.derivative())
            return abs(jerk) / ctx.problem.limits.jerk

    register(JerkLimit())

``tightened(reference, usage, margin)`` says how a method lowers its bound where the
kind is exceeded (default: scale by ``reference (1 - margin) / usage``); a kind whose
items are not joints (``per_joint = False``) names them in ``items(ctx)`` (e.g.
``('link3/obstacle0', ...)``). Every record then carries the kind: the verification's
``worst_usage[name]``, the failure message, the notes. A method tightens the kinds it
has bounds for (``Resolvable.tighten``), and must say what it does with the others.
A limit that the methods enforce as well (the joint limits, the clearance, the jerk, the
tool's speed, ...) is a constraint of :mod:`planner.constraints` instead, which is a kind
too.
"""

from planner.check.grid import DenseGrid, dense_grid
from planner.check.kinds import (
    JOINT_KINDS,
    CheckContext,
    LimitKind,
    kind,
    register,
    registered,
)
from planner.check.loop import Refinement, Resolvable, check_and_resolve
from planner.check.usage import (
    MARGIN,
    PER_INTERVAL,
    TOLERANCE,
    Check,
    LimitUsage,
    check_trajectory,
    compute_limit_usage,
    format_usage,
)

__all__ = ["JOINT_KINDS", "MARGIN", "PER_INTERVAL", "TOLERANCE", "Check", "CheckContext",
           "DenseGrid", "LimitKind", "LimitUsage", "Refinement", "Resolvable",
           "check_and_resolve", "check_trajectory", "compute_limit_usage", "dense_grid",
           "format_usage",
           "kind", "register", "registered"]
