"""Settings of the collocation planner that a problem may override.

Each is a field of ``problem.collocation`` (a
:class:`~planner.problem.CollocationOptions`, which holds the defaults and ranges) that a
scenario file does not set (its field declares no scenario key).

- ``regularization``: weight [-] of the smoothing term added to minimum-time objectives
  (see :func:`planner.collocation.nlp.transcription.smoothing_weights`); 0 turns it off.
- ``interior_bounds``: bound the inner Bernstein coefficients of each interval's
  velocity, acceleration and effort interpolants in the NLP (see
  :meth:`planner.collocation.schemes.Scheme.interior_bounds`).
- ``scale_objective``: scale the objective to a fixed value at the initial guess (see
  :data:`planner.collocation.bounds.OBJECTIVE_AT_GUESS`).
- ``clearance_between_points``: the guaranteed clearance bound between consecutive
  collocation points (:mod:`planner.collocation.nlp.clearance`); off, obstacles are
  constrained at the points only (links can cut through thin obstacles between them).
- ``refine_rounds``: how many times the NLP may be solved again with tightened bounds
  where a limit is exceeded between collocation points.
"""

from __future__ import annotations

from planner.options import fields_with_spec
from planner.problem import CollocationOptions, Problem

NAMES = tuple(name for name, spec in fields_with_spec(CollocationOptions).items()
              if spec.key is None)


def setting(problem: Problem, name: str):
    """The value of setting ``name`` (one of :data:`NAMES`) for ``problem``."""
    if name not in NAMES:
        raise KeyError(f"no collocation setting {name!r}")
    return getattr(problem.collocation, name)
