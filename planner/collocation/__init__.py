"""Direct collocation: minimum-time, minimum-torque and weighted motions of a robot arm
with the inverse dynamics as constraints, solved by IPOPT through CasADi.

- :class:`CollocationSolve` (:mod:`~planner.collocation.method`) owns one solve: the
  problem, the built NLP, the bounds at the collocation points, the attempts;
  :func:`solve` runs it and returns a :class:`~planner.result.PlanResult`.
- :func:`build_nlp` builds (once per process and :class:`Structure`) the NLP that a
  solve fills with a problem's numbers; :func:`structure_of` gives a problem's
  structure.

The concepts, one per module or subpackage: :mod:`~planner.collocation.schemes` (the
scheme interface and its two rules), :mod:`~planner.collocation.nlp` (the
transcription: structure, scaling, kernels, compiled kernels, assembly),
:mod:`~planner.collocation.bounds` (one problem's numbers in a built NLP),
:mod:`~planner.collocation.guess` and :mod:`~planner.collocation.ik` (the initial
guess), :mod:`~planner.collocation.ipopt` (running IPOPT),
:mod:`~planner.collocation.solution` (reading a solution, its trajectory),
:mod:`~planner.collocation.verify` (defects, integration error),
:mod:`~planner.collocation.diagnose` (why a solve failed),
:mod:`~planner.collocation.method` (the method object), :mod:`~planner.collocation.stage`
and :mod:`~planner.collocation.fatrop` (the stage-form NLP and its FATROP solve, for
``collocation.solver: fatrop``). The check between points is
:mod:`planner.check`, shared with the retiming; the caches are :mod:`planner.caches`.
"""

from planner import caches
from planner.collocation.method import CollocationSolve, solve
from planner.collocation.nlp import BuiltNLP, Structure, build_nlp, structure_of


def clear_cache() -> None:
    """Forget everything the planner built in this process (every cache of
    :mod:`planner.caches`; the same as ``planner.caches.clear()``)."""
    caches.clear()


__all__ = ["BuiltNLP", "CollocationSolve", "Structure", "build_nlp", "clear_cache", "solve",
           "structure_of"]
