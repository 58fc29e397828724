"""Running a sweep on any :class:`concurrent.futures.Executor`: validate every case,
skip the rows an earlier run left, run the rest, write each row as it comes.

With no executor, the cases run on local worker processes that live for the whole sweep.
They are started as soon as the sweep file is read, so that their start-up runs while
this process validates the cases: on Linux, in a process that can fork safely (see
:func:`start_method`), they are forked from it and inherit its interpreter and the
planner it has imported (half of a spawned worker's start-up CPU); elsewhere they are
started with ``spawn`` (the interpreter and the planner, each; a case needs no scipy
unless it retimes or keeps its files, whose TOPPRA baseline imports it). Either way a
worker receives its cases only as pickled data, as it would on another machine. One
case more than there are workers is submitted at a time, so that a worker never waits
for this process between two cases. ``sweep.png`` is drawn by a child forked at the start
(:mod:`planner.sweeps.drawer`), which imports matplotlib beside the cases (at once when
the workers leave a core free, else once one is left spare) and draws the picture at the
end; where it cannot fork, this process imports what it needs for the
picture once a core is left spare by the workers, and draws it at the end. A case that
kills its worker process is that case's row (``worker_lost``): the pool is started
again, and the cases that were running beside it are run again one at a time until the
one that broke it is known.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from collections import Counter, deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.errors import InputError, PlannerError
from planner.sweeps.drawer import Drawer, start_drawer
from planner.sweeps.drawer import prepare as figure_imports
from planner.sweeps.progress import Counts
from planner.sweeps.spec import Sweep, case_error, plain, read_sweep, validate_scenario
from planner.sweeps.table import (
    TABLE,
    columns,
    format_row,
    parse_row,
    previous_rows,
    write_stamp,
    write_table,
)
from planner.sweeps.worker import (
    CaseOutcome,
    CaseTask,
    failed_row,
    ignore_interrupts,
    run_case,
    warm_up,
)

FIGURE = "sweep.png"
CASES_DIR = "cases"
# compile a model's collocation kernels (seconds of the C compiler, once per machine)
# only when at least this many cases use that model; else CasADi's virtual machine
COMPILE_MIN_CASES = 4


@dataclass
class SweepResult:
    """What a sweep run did.

    Attributes:
        sweep: the sweep.
        folder: the output folder.
        table: the path of ``results.csv``.
        rows: every row of the table, parsed (see :func:`planner.sweeps.table.parse_row`),
            in case order; by column name (a varied key's column: ``key_column(key)``).
        ran: the cases this run solved, in the order they finished.
        resumed: how many rows were kept from an earlier run.
        elapsed: wall time of this run [s] (validation included).
        figure: the path of ``sweep.png``, or None when it was not drawn.
    """

    sweep: Sweep
    folder: Path
    table: Path
    rows: list[dict[str, Any]]
    ran: list[int] = field(default_factory=list)
    resumed: int = 0
    elapsed: float = 0.0
    figure: Path | None = None

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if not r["success"])


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped the sweep; the table holds every row finished before it.

    Attributes:
        counts: where the sweep stood.
        table: the path of ``results.csv``.
    """

    def __init__(self, counts: Counts, table: Path) -> None:
        super().__init__(f"{counts.done} of {counts.total} cases done")
        self.counts = counts
        self.table = table


def sweep(spec: str | os.PathLike | Sweep, out: str | os.PathLike | None = None, *,
          executor: cf.Executor | Callable[[], cf.Executor] | None = None,
          workers: int | None = None,
          in_flight: int | None = None, keep: bool = False,
          overrides: Mapping[str, Any] | None = None, cases: Iterable[int] | None = None,
          progress: Callable[[Counts], None] | None = None, figure: bool = True,
          task: Callable[[CaseTask], CaseOutcome] = run_case) -> SweepResult:
    """Plan every case of a sweep and write its table (and picture) into ``out``.

    Args:
        spec: a sweep file, or a :class:`~planner.sweeps.spec.Sweep` already read.
        out: the output folder (default ``out/<sweep name>/``). Rows of an earlier run
            of the same sweep there are kept, and only the missing cases run.
        executor: where the cases run: any :class:`concurrent.futures.Executor` whose
            workers can import ``planner`` (a process pool, a Dask ``Client``'s
            ``get_executor()``), or a function without arguments that returns one,
            called once the cases are validated (to connect to a cluster only for a
            sweep that will run). Default: ``workers`` local processes.
        workers: local worker processes when no executor is given (default: the CPUs
            this process may use).
        in_flight: cases submitted at a time (default: ``workers``, or the executor's
            worker count where it can be told, else the CPU count).
        keep: also write each case's trajectory files under ``out/cases/<case>/``.
        overrides: dotted scenario keys set in every case, for example
            ``{"collocation.intervals": 20}`` (only with a sweep file).
        cases: run only these case numbers (default: all).
        progress: called with a :class:`~planner.sweeps.progress.Counts` when cases
            finish (for example a :class:`~planner.sweeps.progress.SweepProgress`); its
            ``validating`` method, if it has one, with the cases read so far while they
            are read (``Counts.phase`` ``"validating"``), before anything is solved.
        figure: draw ``sweep.png`` at the end.
        task: what a worker runs on each case (default
            :func:`planner.sweeps.worker.run_case`; a replacement must be picklable).

    Returns:
        The :class:`SweepResult`; cases that failed are rows too (``success`` false).

    Raises:
        InputError: the sweep file or a case's scenario is wrong (nothing has run), or
            ``out`` holds the table of another sweep.
        SweepInterrupted: Ctrl-C; the rows finished so far are in the table.
        PlannerError: a given executor stopped working (the rows so far are kept).
    """
    started = time.monotonic()
    sw = spec if isinstance(spec, Sweep) else read_sweep(spec, overrides)
    # the child that draws sweep.png is forked first, while this process runs no other
    # thread (the pool starts one)
    drawer = start_drawer(sw) if figure and sw.size else None
    try:
        # the local workers start now: their start-up (interpreter, imports) runs while
        # this process validates the cases
        pool = _started_pool(workers) if executor is None and sw.size else None
        try:
            return _sweep(sw, out, started, pool, executor=executor, workers=workers,
                          in_flight=in_flight, keep=keep, cases=cases, progress=progress,
                          figure=figure, task=task, drawer=drawer)
        finally:
            if pool is not None:
                pool.release()
    finally:
        if drawer is not None:
            drawer.close()


def _sweep(sw: Sweep, out, started: float, pool: _StartedPool | None, *, executor, workers,
           in_flight, keep, cases, progress, figure, task, drawer: Drawer | None = None
           ) -> SweepResult:
    problems, values = [], {}
    reading = getattr(progress, "validating", None)
    for case, problem in _validated(sw, sw.iter_cases()):  # one case in memory at a time
        problems.append(_Checked.of(problem))
        values[case.index] = case.value_texts()
        if reading is not None:
            reading(Counts(total=sw.size, done=case.index + 1, failed=0, resumed=0,
                           elapsed=time.monotonic() - started, phase="validating"))
    selected = _selection(cases, sw.size)

    from planner.export import check_output_folder

    folder = check_output_folder(out if out is not None else Path("out") / sw.name)
    header = columns(sw.keys)
    fingerprint = sw.fingerprint(*(p.model.file_hash for p in problems))
    rows = previous_rows(folder, header, fingerprint, values)
    resumed = len([i for i in selected if i in rows])
    todo = _ordered([i for i in selected if i not in rows], problems)
    if todo and executor is not None and not isinstance(executor, cf.Executor):
        executor = executor()  # connect only for a valid sweep with work to do
    folder.mkdir(parents=True, exist_ok=True)
    write_stamp(folder, fingerprint, str(sw.path))
    table = write_table(folder, header, rows)

    models: dict[str, bytes] = {}
    sharing = Counter(problems[i].model for i in todo)

    def make_task(i: int) -> CaseTask:
        case = sw.case(i)
        source = problems[i].model.source
        if source not in models:
            models[source] = Path(source).read_bytes()
        return CaseTask(index=i, data=plain(case.data), scenario=str(sw.scenario),
                        model_ref=str(case.data["robot"]), model_text=models[source],
                        keep=keep,
                        compile=sharing[problems[i].model] >= COMPILE_MIN_CASES)

    def finished(outcome: CaseOutcome) -> None:
        rows[outcome.index] = format_row(outcome.index, values[outcome.index], outcome.row)
        ran.append(outcome.index)
        if outcome.files:
            _keep_files(folder, outcome.index, outcome.files)

    ran: list[int] = []

    def counts() -> Counts:
        failed = sum(1 for i in selected if i in rows and rows[i][1 + len(sw.keys)] != "true")
        return Counts(total=len(selected), done=len([i for i in selected if i in rows]),
                      failed=failed, resumed=resumed, elapsed=time.monotonic() - started)

    written = {"at": 0.0, "cost": 0.0}

    def report(changed: bool = True) -> None:
        # rewrite the table as cases finish, but spend at most about 5 % of the time on
        # it (a table of many thousand rows takes a while to write); the last write
        # always happens below
        now = time.monotonic()
        if changed and now - written["at"] >= min(5.0, 20 * written["cost"]):
            write_table(folder, header, rows)
            written["at"] = time.monotonic()
            written["cost"] = written["at"] - now
        if progress is not None:
            progress(counts())

    if progress is not None:
        progress(counts())
    try:
        if todo:
            # the picture's imports: once a core is left spare by the workers, or at
            # once when they leave one free (prepare acts once)
            spare = drawer.prepare if drawer is not None else \
                figure_imports if figure else None
            if drawer is not None and executor is None \
                    and (workers or default_workers()) < default_workers():
                drawer.prepare()
            _run(todo, make_task, finished, report, executor=executor, workers=workers,
                 in_flight=in_flight, task=task, pool=pool, spare=spare)
    except KeyboardInterrupt:
        write_table(folder, header, rows)
        raise SweepInterrupted(counts(), table) from None
    write_table(folder, header, rows)

    parsed = [parse_row(header, rows[i]) for i in sorted(rows)]
    result = SweepResult(sweep=sw, folder=folder, table=table, rows=parsed, ran=ran,
                         resumed=resumed)
    if figure and parsed:
        if drawer is not None:
            drawer.draw(parsed, folder / FIGURE).wait()  # the child's failure is raised
            result.figure = folder / FIGURE
        else:
            from planner.sweeps.figure import write_figure

            result.figure = write_figure(sw, parsed, folder / FIGURE)
    result.elapsed = time.monotonic() - started
    return result


@dataclass(frozen=True)
class _Checked:
    """What the runner keeps of a validated case (a whole problem, with its robot's
    functions, takes far more memory than a large sweep can afford)."""

    model: Any
    structure: Any

    @classmethod
    def of(cls, problem) -> _Checked:
        return cls(problem.robot.model, _structure_key(problem))


def _validated(sw: Sweep, cases):
    """(case, its problem) for each case read by the scenario reader, in order; the first
    wrong one raises."""
    for case in cases:
        try:
            yield case, validate_scenario(case.data, sw.scenario)
        except InputError as exc:
            raise case_error(sw, case, exc) from None


# -- running -------------------------------------------------------------------------

def _run(todo: list[int], make_task, finished, report, *, executor, workers, in_flight,
         task, pool: _StartedPool | None = None, spare: Callable[[], None] | None = None
         ) -> None:
    """Run ``todo`` on ``executor`` (None: local processes, ``pool`` when started
    already); ``spare`` is called at most once, while cases still run but a core is
    left idle by the workers (all cases submitted and a worker without a case, or
    fewer local workers than cores)."""
    own = executor is None
    if own:
        workers = workers or default_workers()
        if workers < 1:
            raise InputError(f"must be at least 1, got {workers}", key="--workers")
        # one case more than workers: a worker that finishes finds the next case queued
        # instead of waiting for this process to see its result and submit another
        in_flight = workers + 1
        executor = pool.take() if pool is not None else _local_pool(workers)
        slots = workers
    elif in_flight is None:
        in_flight = executor_size(executor)
        slots = in_flight
    else:
        slots = in_flight
    cores = default_workers()
    queue = deque(todo)
    suspects: deque[int] = deque()  # cases running when a pool broke, to rerun alone
    running: dict[cf.Future, int] = {}
    alone: int | None = None  # the suspect now running by itself

    broken_pool = False  # a submission found the pool broken before its futures did

    def submit(i: int, again: deque) -> None:
        nonlocal executor, broken_pool
        if executor is None:  # a local pool, started again after a lost worker
            executor = _local_pool(workers)
        try:
            running[executor.submit(task, make_task(i))] = i
        except cf.BrokenExecutor as exc:
            if not own:
                raise PlannerError(f"the executor stopped working ({exc}); the rows done "
                                   "so far are kept: run again to resume") from None
            again.appendleft(i)  # it never ran: submit it again to the next pool
            broken_pool = True

    try:
        while queue or suspects or running:
            if suspects and not running and not broken_pool:
                alone = suspects[0]
                submit(suspects.popleft(), suspects)
                if broken_pool:
                    alone = None
            while (not suspects and alone is None and queue and len(running) < in_flight
                   and not broken_pool):
                submit(queue.popleft(), queue)
            if broken_pool and not running:  # nothing left to fail: start a new pool
                _shutdown(executor, kill=True)
                executor, broken_pool = None, False
                continue
            done, _ = cf.wait(running, timeout=1.0, return_when=cf.FIRST_COMPLETED)
            broken = []
            for fut in done:
                i = running.pop(fut)
                try:
                    finished(fut.result())
                except cf.BrokenExecutor as exc:
                    if not own:
                        raise PlannerError(f"the executor stopped working ({exc}); the rows "
                                           "done so far are kept: run again to resume") from None
                    broken.append(i)
                except cf.CancelledError:
                    raise PlannerError(f"case {i} was cancelled by the executor; the rows "
                                       "done so far are kept: run again to resume") from None
                except Exception as exc:  # the worker, not the case, failed
                    finished(_lost(i, exc))
            if broken:
                everyone = broken + list(running.values())
                running.clear()
                _shutdown(executor, kill=True)
                executor, broken_pool = None, False
                if len(everyone) == 1:
                    finished(_lost(everyone[0], None))  # it ran alone: it broke the pool
                else:
                    suspects.extend(sorted(everyone))
                done = True
            if alone is not None and alone not in running.values():
                alone = None
            if spare is not None and running and not queue and not suspects and (
                    len(running) < slots or (own and slots < cores)):
                spare()  # this process's own later work, on a core the workers leave
                spare = None
            report(bool(done))
    except BaseException:
        for fut in running:
            fut.cancel()
        if own and executor is not None:
            _shutdown(executor, kill=True)
        raise
    if own and executor is not None:
        executor.shutdown(wait=True)


def _lost(i: int, exc: BaseException | None) -> CaseOutcome:
    if exc is None:
        return CaseOutcome(i, failed_row("worker_lost", "the worker process running this "
                                         "case died"))
    name = type(exc).__name__
    status = "worker_lost" if name in ("KilledWorker", "BrokenProcessPool") else "error"
    return CaseOutcome(i, failed_row(status, f"{name}: {exc}"))


def _local_pool(workers: int) -> cf.ProcessPoolExecutor:
    method = start_method()
    return cf.ProcessPoolExecutor(max_workers=workers,
                                  mp_context=multiprocessing.get_context(method),
                                  initializer=ignore_interrupts)


def start_method() -> str:
    """How local worker processes start: ``fork`` on Linux when this process runs no
    other thread (see :func:`planner.export.background.can_fork`; ``PLANNER_NO_FORK=1``
    says no), else ``spawn``. (A pool started again after a lost worker asks again.)"""
    from planner.export import background

    return "fork" if sys.platform.startswith("linux") and background.can_fork() else "spawn"


class _StartedPool:
    """A local pool whose worker processes were started before the cases were
    validated; :meth:`take` hands it to the run, :meth:`release` stops it if the run
    never took it (bad input, nothing left to run)."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.pool: cf.ProcessPoolExecutor | None = _local_pool(workers)
        # the pool starts a process per submission that finds no idle worker
        for _ in range(workers):
            self.pool.submit(warm_up)

    def take(self) -> cf.ProcessPoolExecutor:
        pool, self.pool = self.pool, None
        return pool if pool is not None else _local_pool(self.workers)

    def release(self) -> None:
        if self.pool is not None:
            _shutdown(self.pool, kill=True)
            self.pool = None


def _started_pool(workers: int | None) -> _StartedPool | None:
    n = workers or default_workers()
    return _StartedPool(n) if n >= 1 else None  # (0: the run says it is wrong)


def _shutdown(pool: cf.Executor, kill: bool = False) -> None:
    """Stop a local pool; with ``kill``, end its workers now (Ctrl-C)."""
    procs = _pool_processes(pool) if kill else []
    # the pool's own thread reaps the workers too: until it is done, a worker reaped by
    # it can still look alive here (multiprocessing.active_children()); shutdown()
    # drops the pool's reference to it
    manager = getattr(pool, "_executor_manager_thread", None) if kill else None
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5)
    if kill:
        for proc in procs:  # one that ignored the request (a busy machine)
            if proc.is_alive():
                proc.kill()
                proc.join(timeout=5)
        if manager is not None:
            manager.join(timeout=10)


def _pool_processes(pool: cf.Executor) -> list:
    """The worker processes of a local pool (none for another executor)."""
    return list((getattr(pool, "_processes", None) or {}).values())


def executor_size(executor: cf.Executor) -> int:
    """How many cases ``executor`` can run at once, where it can be told: a process or
    thread pool's workers, a Dask client executor's worker threads; else the CPU count."""
    size = getattr(executor, "_max_workers", None)
    client = getattr(executor, "_client", None)
    if size is None and client is not None and hasattr(client, "nthreads"):
        try:
            size = sum(client.nthreads().values())
        except Exception:  # an unreachable cluster fails at the first submission anyway
            size = None
    return max(1, int(size)) if size else default_workers()


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _selection(cases: Iterable[int] | None, total: int) -> list[int]:
    if cases is None:
        return list(range(total))
    chosen = sorted(set(int(i) for i in cases))
    bad = [i for i in chosen if not 0 <= i < total]
    if bad:
        raise InputError(f"there is no case {bad[0]}: the sweep has cases 0 to {total - 1}",
                         key="cases")
    return chosen


def _ordered(todo: list[int], problems) -> list[int]:
    """``todo`` grouped by the NLP structure of each case, the groups in order of first
    appearance and the combinations' order inside each: consecutive cases then share a
    built NLP, and neighbouring values follow each other."""
    first: dict[Any, int] = {}
    keys = {}
    for i in todo:
        key = problems[i].structure
        first.setdefault(key, len(first))
        keys[i] = first[key]
    return sorted(todo, key=lambda i: (keys[i], i))


def _structure_key(problem) -> Any:
    if problem.method != "collocation":
        return ("retime", problem.robot.model)
    try:
        from planner.collocation import structure_of

        return structure_of(problem)
    except Exception:  # ordering is only an optimisation
        return ("unknown", problem.robot.model)


def _keep_files(folder: Path, index: int, files: dict[str, bytes]) -> None:
    """Write one case's files into ``folder/cases/<index>/``, all or nothing."""
    root = folder / CASES_DIR
    root.mkdir(exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{index}.", dir=root))
    try:
        for name, content in files.items():
            (stage / Path(name).name).write_bytes(content)
        target = root / str(index)
        if target.exists():
            shutil.rmtree(target)
        os.replace(stage, target)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


__all__ = ["CASES_DIR", "FIGURE", "TABLE", "SweepInterrupted", "SweepResult",
           "default_workers", "sweep"]

