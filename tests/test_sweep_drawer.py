"""``sweep.png`` drawn by the child forked at a sweep's start: the same bytes as the
picture drawn by a fresh process, for every kind of picture; the child's failure
reaches the caller with the table written; a child given nothing to draw is stopped."""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from sweep_cases import GOALS, ROOT, alone_if_threads, write_base, write_sweep

import planner
from planner.sweeps import drawer, figure, read_sweep
from planner.sweeps.table import columns, format_row, parse_row
from planner.sweeps.worker import CaseOutcome, failed_row

KINDS = [
    ("line", {"payload.mass": [0.0, 0.5, 1.0, 1.5, 2.0]}, None),
    ("map", {"goal.tool_position": [[0.3, 0.1, 0.12], [0.3, 0.2, 0.12], [0.4, 0.1, 0.12]]},
     None),
    ("heat", {"goal.positions": list(GOALS), "payload.mass": [0.0, 1.0, 2.0]}, None),
    ("cases", {"goal.positions": list(GOALS), "payload.mass": [0.0, 1.0]}, "zip"),
]


@pytest.fixture(autouse=True)
def forking(request, monkeypatch):
    """Each test needs a process that can fork (see :func:`sweep_cases.alone_if_threads`)."""
    monkeypatch.delenv("PLANNER_NO_FORK", raising=False)
    alone_if_threads(request)


def _rows(sw) -> list[dict]:
    """Made-up results of every case, the second one failed."""
    header = columns(sw.keys)
    rows = []
    for i in range(sw.size):
        row = failed_row("failed", "no")
        if i != 1:
            row.update(success=True, status="solved", duration=0.6 + 0.07 * i * i,
                       effort_integral=0.9 - 0.05 * i, worst_usage=1.0, solve_time=0.2)
        rows.append(parse_row(header, format_row(i, sw.case(i).value_texts(), row)))
    return rows


def test_the_childs_picture_is_that_of_a_fresh_process(tmp_path):
    write_base(tmp_path)
    sweeps = {}
    for name, vary, mode in KINDS:
        sweeps[name] = write_sweep(tmp_path, vary, name=name, mode=mode)
    for name, path in sweeps.items():
        sw = read_sweep(path)
        assert figure.picture_kind(sw) == name
        child = drawer.start_drawer(sw)
        assert child is not None
        child.prepare()  # matplotlib imported before the rows come
        child.draw(_rows(sw), tmp_path / f"{name}_child.png").wait()
    # the same rows drawn by write_figure in a fresh interpreter, once each
    code = ("import json, sys\n"
            "from pathlib import Path\n"
            "sys.path.insert(0, 'tests')\n"
            "from test_sweep_drawer import _rows\n"
            "from planner.sweeps import read_sweep\n"
            "from planner.sweeps.figure import write_figure\n"
            "for name, path in json.loads(sys.argv[1]).items():\n"
            "    sw = read_sweep(path)\n"
            "    write_figure(sw, _rows(sw), Path(sys.argv[2]) / f'{name}_fresh.png')\n")
    proc = subprocess.run([sys.executable, "-c", code,
                           json.dumps({k: str(v) for k, v in sweeps.items()}), str(tmp_path)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    for name in sweeps:
        child = (tmp_path / f"{name}_child.png").read_bytes()
        assert child[:8] == b"\x89PNG\r\n\x1a\n"
        assert child == (tmp_path / f"{name}_fresh.png").read_bytes(), name


def _fast(i: int) -> CaseOutcome:
    return CaseOutcome(i, failed_row("error", "made up"))


def _task_index(task) -> CaseOutcome:
    return _fast(task.index)


def test_a_failure_of_the_drawing_child_reaches_the_caller_with_the_table_written(
        tmp_path, monkeypatch):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"payload.mass": [0.0, 1.0]})

    def broken(*args, **kwargs):
        raise RuntimeError("no picture today")

    monkeypatch.setattr(figure, "write_figure", broken)  # the child inherits it
    started = []
    real = drawer.start_drawer
    monkeypatch.setattr("planner.sweeps.runner.start_drawer",
                        lambda sw: started.append(real(sw)) or started[-1])
    with cf.ThreadPoolExecutor(1) as pool, pytest.raises(RuntimeError,
                                                         match="no picture today"):
        planner.sweep(path, tmp_path / "out", executor=pool, task=_task_index)
    assert started and started[0] is not None  # the child drew (and failed), not this process
    table = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(table) == 3
    assert not (tmp_path / "out" / "sweep.png").exists()


def test_a_child_given_nothing_to_draw_is_stopped(tmp_path):
    write_base(tmp_path)
    sw = read_sweep(write_sweep(tmp_path, {"payload.mass": [0.0, 1.0]}))
    child = drawer.start_drawer(sw)
    pid = child._pid
    child.prepare()  # in the middle of its import, perhaps
    child.close()
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)  # ended and reaped
    child.close()  # twice is harmless


def test_a_sweep_draws_its_picture_in_the_child(tmp_path, monkeypatch):
    """The sweep's own process never imports matplotlib for sweep.png when it can fork
    (checked in a fresh interpreter: this one may have imported it for other tests)."""
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"payload.mass": [0.0, 1.0]})
    code = ("import sys\n"
            "sys.path.insert(0, 'tests')\n"
            "import concurrent.futures as cf\n"
            "import planner\n"
            "from test_sweep_drawer import _task_index\n"
            f"result = planner.sweep({str(path)!r}, {str(tmp_path / 'out')!r},\n"
            "                       executor=cf.ThreadPoolExecutor(1), task=_task_index)\n"
            "assert result.figure is not None and result.figure.stat().st_size > 0\n"
            "assert 'matplotlib' not in sys.modules, 'drawn in the parent'\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, env={**os.environ, "PLANNER_NO_FORK": ""})
    assert proc.returncode == 0, proc.stderr


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="needs /proc")
def test_a_waiting_child_ends_when_the_sweeps_process_is_killed(tmp_path):
    write_base(tmp_path)
    sw = read_sweep(write_sweep(tmp_path, {"payload.mass": [0.0, 1.0]}))
    read_fd, write_fd = os.pipe()
    middle = os.fork()
    if middle == 0:  # the sweep's process, killed while its child waits
        code = 1
        try:
            os.close(read_fd)
            child = drawer.start_drawer(sw)
            holder = os.fork()  # a worker forked after it holds its pipe too
            if holder == 0:
                os.close(write_fd)
                time.sleep(60)
                os._exit(0)
            os.write(write_fd, f"{child._pid} {holder}".encode())
            code = 0
        finally:
            os._exit(code)
    os.close(write_fd)
    with os.fdopen(read_fd) as f:
        pid, holder = (int(x) for x in f.read().split())
    os.waitpid(middle, 0)
    try:
        deadline = time.monotonic() + 10 * drawer.PARENT_CHECK + 5
        while _running(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _running(holder)  # the pipe was held open
        assert not _running(pid)
    finally:
        os.kill(holder, signal.SIGKILL)
