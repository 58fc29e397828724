"""Sweeps: one task planned over a grid of goals, payloads or limit scales.

- :func:`read_sweep` reads a sweep file into a :class:`Sweep` (``docs/sweep-format.md``).
- :func:`sweep` (``planner.sweep``) validates every case, runs the missing ones on any
  :class:`concurrent.futures.Executor` (local processes by default, a Dask cluster's
  executor for many machines) and writes ``results.csv`` and ``sweep.png``.

The pieces: :mod:`~planner.sweeps.spec` (the file, dotted keys, cases),
:mod:`~planner.sweeps.worker` (one case in a worker process),
:mod:`~planner.sweeps.runner` (scheduling, resuming, lost workers),
:mod:`~planner.sweeps.table`, :mod:`~planner.sweeps.progress`,
:mod:`~planner.sweeps.figure`.
"""

from planner.sweeps.progress import Counts, SweepProgress
from planner.sweeps.runner import SweepInterrupted, SweepResult, sweep
from planner.sweeps.spec import Case, Sweep, read_sweep, validate_cases
from planner.sweeps.worker import CaseOutcome, CaseTask, run_case

__all__ = ["Case", "CaseOutcome", "CaseTask", "Counts", "Sweep", "SweepInterrupted",
           "SweepProgress", "SweepResult", "read_sweep", "run_case", "sweep",
           "validate_cases"]
