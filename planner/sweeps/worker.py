"""What a worker process does with one case: rebuild the scenario from data, plan it,
and return its row of the table (and, on request, its trajectory files as bytes).

A :class:`CaseTask` holds only plain data: the case's scenario mapping, the name of the
file it stands for and the text of its robot model. A worker on another machine, with
no access to the sweep's files, writes the model text into a private temporary folder
once per process; where the model file is readable at the same path with the same
content (the same machine, a shared file system), it is used as it is. The collocation
keeps each built NLP for the life of the process, so a worker that lives for the whole
sweep builds each NLP structure once and reuses it for every later case of that
structure.

IPOPT and the built NLPs are not meant to be used from several threads at once: a
process-wide lock lets one case at a time run in a worker process (a Dask worker with
several threads still solves one case at a time; give it one thread per process).
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import math
import multiprocessing.util
import os
import shutil
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner import caches

ROW_FIELDS = ("success", "status", "duration", "effort_integral", "worst_usage",
              "solve_time", "message")

_LOCK = threading.Lock()
# (sha256 of the model text, scenario, model_ref) -> the ``robot`` entry to use: a cache
# (a lost entry is found again by reading the original, or by writing the same copy at
# the same path), kept for the few models of a sweep.
_MODEL_FILES = caches.cache("sweeps.model_files", 64)
_PRIVATE: list[Path] = []  # this process's private folder, made once (not a cache)


@dataclass(frozen=True)
class CaseTask:
    """One case, as data a worker can receive anywhere.

    Attributes:
        index: the case number.
        data: the case's scenario mapping (plain dicts, lists and scalars).
        scenario: the base scenario file's path (it names the problem; never read).
        model_ref: the ``robot`` entry of the case (as written, relative to the scenario).
        model_text: the model file's bytes.
        keep: also return the trajectory files.
        compile: compile the collocation's kernels for this case's model (worth it when
            many cases share the model); False evaluates them in CasADi's virtual machine
            (the same numbers, without the compiler's wait). The environment's
            ``PLANNER_NO_COMPILE=1`` is obeyed either way.
    """

    index: int
    data: dict
    scenario: str
    model_ref: str
    model_text: bytes
    keep: bool = False
    compile: bool = True


@dataclass
class CaseOutcome:
    """What a worker sends back: the row's fields and, with ``keep``, the files."""

    index: int
    row: dict[str, Any]
    files: dict[str, bytes] | None = None
    wall: float = 0.0


def run_case(task: CaseTask) -> CaseOutcome:
    """Plan one case; any failure of the case becomes its row (never an exception)."""
    started = time.perf_counter()
    with _LOCK, _compiling(task.compile):
        try:
            row, files = _plan(task)
        except Exception as exc:  # the case's failure is its row, whatever it is
            from planner.errors import InputError, NoSolutionError

            if isinstance(exc, InputError):
                status, message = "input_error", exc.message
            elif isinstance(exc, NoSolutionError):
                status, message = "failed", exc.reason
            else:
                status, message = "error", f"{type(exc).__name__}: {exc}"
            row, files = failed_row(status, message), None
    return CaseOutcome(task.index, row, files, time.perf_counter() - started)


@contextlib.contextmanager
def _compiling(on: bool):
    """Turn the kernel compiler off for one case (it is read when a model's kernels are
    first needed in this process)."""
    name = "PLANNER_NO_COMPILE"
    before = os.environ.get(name)
    if not on:
        os.environ[name] = "1"
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = before


def failed_row(status: str, message: str) -> dict[str, Any]:
    """The row of a case that produced no plan."""
    return {"success": False, "status": status, "duration": None, "effort_integral": None,
            "worst_usage": None, "solve_time": None, "message": one_line(message)}


def result_row(result) -> dict[str, Any]:
    """The row of a :class:`~planner.result.PlanResult`: duration, effort integral and
    worst limit usage only when it succeeded."""
    row = failed_row(str(result.status), result.message or str(result.status))
    row["success"] = bool(result.success)
    row["solve_time"] = float(result.solve_time)
    if result.success and result.trajectory is not None:
        traj = result.trajectory
        row["duration"] = float(traj.duration)
        # normalised by the model's effort limits, not the scaled ones: the values of
        # cases with different limits.effort_scale compare
        model = result.problem.robot.model
        row["effort_integral"] = traj.effort_integral([j.limits.effort for j in model.joints])
        usage = result.limit_usage or traj.limit_usage(result.problem.limits)
        row["worst_usage"] = float(usage.worst)
    for key in ("duration", "effort_integral", "worst_usage", "solve_time"):
        if row[key] is not None and not math.isfinite(row[key]):
            row[key] = None
    return row


def one_line(text: str) -> str:
    return " ".join(str(text).split())


def _plan(task: CaseTask) -> tuple[dict[str, Any], dict[str, bytes] | None]:
    from planner.planning import plan
    from planner.sweeps.spec import validate_scenario

    data = dict(task.data)
    data["robot"] = model_file(task.scenario, task.model_ref, task.model_text)
    problem = validate_scenario(data, Path(task.scenario))
    # the table has no column of the TOPPRA baseline: it is computed only for the
    # trajectory files, whose meta holds it
    result = plan(problem, baseline=task.keep)
    files = None
    if task.keep and result.success:
        files = _trajectory_files(result)
    return result_row(result), files


def model_file(scenario: str, ref: str, text: bytes) -> str:
    """The ``robot`` entry that makes the scenario reader find a model file with content
    ``text``: ``ref`` itself when the original is there with that content, else the
    absolute path of a copy in this process's private folder (made once; the answer is
    kept in the cache ``sweeps.model_files``)."""
    digest = hashlib.sha256(text).hexdigest()
    known = _MODEL_FILES.get((digest, scenario, ref))
    if known is not None:
        return known
    original = Path(ref) if Path(ref).is_absolute() else Path(scenario).parent / ref
    try:
        same = hashlib.sha256(original.read_bytes()).hexdigest() == digest
    except OSError:
        same = False
    if same:
        entry = ref
    else:
        folder = _private_folder() / digest[:16]
        folder.mkdir(exist_ok=True)
        copy = folder / (Path(ref).name or "model.yaml")
        copy.write_bytes(text)
        entry = str(copy)
    _MODEL_FILES.put((digest, scenario, ref), entry)
    return entry


def _private_folder() -> Path:
    if not _PRIVATE:
        _PRIVATE.append(Path(tempfile.mkdtemp(prefix="planner-sweep-")))
        atexit.register(shutil.rmtree, _PRIVATE[0], True)
        # a forked local worker ends without the atexit handlers, after multiprocessing's
        # own finalizers
        multiprocessing.util.Finalize(None, shutil.rmtree, args=(_PRIVATE[0], True),
                                      exitpriority=0)
    return _PRIVATE[0]


def _trajectory_files(result) -> dict[str, bytes]:
    """The plan's files (no animation), written in a private folder and read back."""
    from planner.export import write_outputs

    with tempfile.TemporaryDirectory(prefix="planner-case-") as tmp:
        folder = Path(tmp) / "case"
        paths = write_outputs(result, folder, animation=False)
        return {p.name: p.read_bytes() for p in paths}


def ignore_interrupts() -> None:
    """Initializer of local worker processes: Ctrl-C is the parent's to handle (it stops
    the workers itself), so a worker does not print a traceback of its own, and SIGTERM
    (the parent's way to stop a worker at once) ends it as in a fresh process, even when
    it was forked from a parent that turns SIGTERM into KeyboardInterrupt; what every
    case needs is imported now, and the process's exit skips the garbage collector's
    pass (:mod:`planner.quick_exit`)."""
    import signal

    from planner import interrupts
    from planner.quick_exit import skip_collection_at_exit

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    interrupts.received.clear()  # (a forked worker's copy of its parent's)
    # the pool's shutdown waits for its workers to exit: an exit without the
    # collector's pass over everything the cases built
    skip_collection_at_exit()
    # import once, before the first case, what every case needs: the planner (a plan
    # needs no scipy; toppra and scipy come with the first case that retimes or keeps
    # its files, for the baseline)
    import planner.planning  # noqa: F401


def warm_up() -> int:
    """A task that does nothing: submitted to start a local worker process early (its
    start-up is :func:`ignore_interrupts`); returns the process id."""
    return os.getpid()


__all__ = ["ROW_FIELDS", "CaseOutcome", "CaseTask", "failed_row", "ignore_interrupts",
           "model_file", "result_row", "run_case", "warm_up"]
