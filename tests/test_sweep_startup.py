"""How local sweep workers start and are kept busy: started before the cases are
validated (and stopped when the input is wrong), one case queued beyond the workers,
the parent's own later imports done while a core is spare. The results are those of
the cases planned alone."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import subprocess
import sys
import threading
import time

import pytest
from sweep_cases import ROOT, alone_if_threads, reference, write_base, write_sweep

import planner
from planner import interrupts
from planner.errors import InputError
from planner.sweeps import runner
from planner.sweeps.worker import CaseOutcome, failed_row, warm_up


def test_wrong_input_stops_the_workers_started_early(tmp_path):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0, -2.0]})
    with pytest.raises(InputError):
        planner.sweep(path, tmp_path / "out", workers=2)
    assert multiprocessing.active_children() == []
    assert not (tmp_path / "out").exists()


def test_two_local_workers_give_the_rows_of_the_cases_planned_alone(tmp_path):
    base = write_base(tmp_path)
    scales = [1.0, 0.8, 0.6]
    path = write_sweep(tmp_path, {"limits.velocity_scale": scales})
    result = planner.sweep(path, tmp_path / "out", workers=2)
    assert multiprocessing.active_children() == []
    assert [r["case"] for r in result.rows] == [0, 1, 2]
    for row, scale in zip(result.rows, scales, strict=True):
        ref = reference(base, {"limits.velocity_scale": scale}, tmp_path)
        assert row["success"] and row["duration"] == pytest.approx(ref.duration, rel=1e-9)
    assert result.figure is not None and result.figure.stat().st_size > 0


def test_a_resumed_sweep_with_nothing_left_stops_its_early_workers(tmp_path):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0]})
    planner.sweep(path, tmp_path / "out", workers=1, figure=False)
    again = planner.sweep(path, tmp_path / "out", workers=1, figure=False)
    assert again.ran == [] and again.resumed == 1
    assert multiprocessing.active_children() == []


def _slow(i: int) -> CaseOutcome:
    time.sleep(0.6 if i == 7 else 0.05)  # the last case runs alone at the end
    return CaseOutcome(i, failed_row("error", "test"))


def test_one_case_waits_queued_beyond_the_workers_and_spare_runs_once(monkeypatch):
    monkeypatch.setattr(runner, "_local_pool", lambda workers: cf.ThreadPoolExecutor(workers))
    lock = threading.Lock()
    state = {"out": 0, "most": 0, "spare": 0}

    def make_task(i):
        with lock:
            state["out"] += 1
            state["most"] = max(state["most"], state["out"])
        return i

    def finished(outcome):
        with lock:
            state["out"] -= 1

    def spare():
        state["spare"] += 1

    runner._run(list(range(8)), make_task, finished, lambda changed=True: None,
                executor=None, workers=2, in_flight=None, task=_slow, spare=spare)
    assert state["most"] == 3 and state["out"] == 0 and state["spare"] == 1


def run_python(code: str) -> None:
    """Run ``code`` in a fresh interpreter from the project's root; it must succeed."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr


def test_a_worker_imports_what_every_case_needs_at_its_start():
    code = ("import sys\n"
            "from planner.sweeps.worker import ignore_interrupts, warm_up\n"
            "ignore_interrupts()\n"
            "assert 'planner.planning' in sys.modules\n"
            "assert 'scipy' not in sys.modules  # a plan needs none\n"
            "import os; assert warm_up() == os.getpid()\n")
    run_python(code)
    assert warm_up() > 0


def test_a_case_whose_files_are_not_kept_computes_no_baseline(tmp_path):
    """The table has no baseline column: a worker plans the case without the TOPPRA
    baseline (toppra is never imported); a kept case's trajectory.json has it."""
    write_base(tmp_path)
    code = ("import json, sys\n"
            "from pathlib import Path\n"
            "from planner.sweeps import read_sweep\n"
            "from planner.sweeps.spec import plain\n"
            "from planner.sweeps.worker import CaseTask, ignore_interrupts, run_case\n"
            "ignore_interrupts()\n"
            f"sw = read_sweep({str(write_sweep(tmp_path, {'limits.velocity_scale': [1.0]}))!r})\n"
            "case = sw.case(0)\n"
            "def task(keep):\n"
            "    return CaseTask(index=0, data=plain(case.data), scenario=str(sw.scenario),\n"
            "                    model_ref=str(case.data['robot']),\n"
            "                    model_text=Path(case.data['robot']).read_bytes(), keep=keep)\n"
            "row = run_case(task(False)).row\n"
            "assert row['success'], row\n"
            "assert 'toppra' not in sys.modules and 'scipy' not in sys.modules\n"
            "from planner import caches\n"
            "caches.clear('collocation.solutions')  # solved from its guess again\n"
            "kept = run_case(task(True))\n"
            "meta = json.loads(kept.files['trajectory.json'])['meta']\n"
            "assert meta['baseline']['duration'] > 0 and 'toppra' in sys.modules\n"
            "assert kept.row['duration'] == row['duration']\n")
    run_python(code)


def _handlers(_: int) -> tuple:
    import signal

    from planner import interrupts

    return (signal.getsignal(signal.SIGINT) is signal.SIG_IGN,
            signal.getsignal(signal.SIGTERM) is signal.SIG_DFL, list(interrupts.received))


@pytest.fixture
def forking(request, monkeypatch):
    """The test needs a process that can fork (see :func:`sweep_cases.alone_if_threads`)."""
    monkeypatch.delenv("PLANNER_NO_FORK", raising=False)
    if not sys.platform.startswith("linux"):
        pytest.skip("workers are forked on Linux only")
    alone_if_threads(request)


def test_local_workers_are_forked_where_this_process_can_fork(monkeypatch, forking):
    assert runner.start_method() == "fork"
    monkeypatch.setenv("PLANNER_NO_FORK", "1")
    assert runner.start_method() == "spawn"


def test_a_forked_worker_leaves_ctrl_c_to_its_parent_and_ends_on_sigterm(monkeypatch,
                                                                          forking):
    """Forked inside the CLI's signal handling (SIGTERM raising KeyboardInterrupt, a
    signal noted), a worker still ignores SIGINT, ends on SIGTERM as a fresh process
    would, and has no signal noted."""
    assert runner.start_method() == "fork"
    with interrupts.catching() as received:
        received.append(15)  # as if noted before (a worker must not act on it)
        pool = runner._local_pool(1)
        try:
            assert pool.submit(_handlers, 0).result(timeout=120) == (True, True, [])
        finally:
            runner._shutdown(pool, kill=True)
    assert multiprocessing.active_children() == []


def test_forked_and_spawned_workers_give_the_same_rows(tmp_path, monkeypatch, forking):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0, 0.7]})
    assert runner.start_method() == "fork"
    forked = planner.sweep(path, tmp_path / "forked", workers=2, figure=False)
    monkeypatch.setenv("PLANNER_NO_FORK", "1")
    spawned = planner.sweep(path, tmp_path / "spawned", workers=2, figure=False)
    assert [r["success"] for r in forked.rows] == [True, True]
    assert ([(r["duration"], r["effort_integral"], r["worst_usage"]) for r in forked.rows]
            == [(r["duration"], r["effort_integral"], r["worst_usage"]) for r in spawned.rows])
    assert multiprocessing.active_children() == []
