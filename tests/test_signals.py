"""SIGINT and SIGTERM at every phase of ``planner plan``: exit 130 / 143, one line that
says "interrupted", nothing half-written; and what a SIGKILL leaves is cleaned next time.

Each case runs the command in a child process in which one function of a phase is
wrapped to send the signal to its own process at that point (a real signal, delivered
as it would be from a terminal or ``kill``), so no timing is involved. The last test
sends the signal from outside, as a user does, while the live line shows IPOPT
iterating (a solve of several seconds), and sends it again if one was missed.
"""

from __future__ import annotations

import os
import pty
import re
import select
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "scenarios" / "reference.yaml"

# module, attribute, and when (a call count) the wrapped function sends the signal
PHASES = {
    "loading": ("planner.io.scenario", "load_model", 1),
    "compiling": ("planner.collocation.nlp.compiled", "_compile", 1),
    "solving": ("planner.collocation.ipopt.IterationCallback", "eval", 3),
    "writing": ("planner.export.outputs", "write_csv", 1),
}

# where a signal's KeyboardInterrupt may be lost inside CasADi (an operator's bindings
# drop it): building the NLP, and after the solve, before the files are written
LOST_PHASES = {
    "building": ("planner.collocation.nlp.transcription", "_build", 1),
    "solved": ("planner.export.outputs", "write_csv", 1),
}

CHILD = """
import importlib, os, signal, sys
from planner.cli import main

module, attr, when, signum = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lost = sys.argv[5] == "lost"
try:
    owner = importlib.import_module(module)
except ImportError:  # a class inside a module
    mod, cls = module.rsplit(".", 1)
    owner = getattr(importlib.import_module(mod), cls)
original = getattr(owner, attr)
calls = [0]

def wrapped(*args, **kwargs):
    calls[0] += 1
    if calls[0] == when and lost:
        try:  # the KeyboardInterrupt is caught, as CasADi's bindings lose it
            os.kill(os.getpid(), signum)
            for _ in range(10000):
                pass
        except KeyboardInterrupt:
            pass
        return original(*args, **kwargs)
    if calls[0] == when and signum == signal.SIGKILL:
        out = original(*args, **kwargs)  # the file is written, then the process dies
        os.kill(os.getpid(), signum)
    if calls[0] == when:
        os.kill(os.getpid(), signum)
    return original(*args, **kwargs)

setattr(owner, attr, wrapped)
sys.exit(main(sys.argv[6:]))
"""


def run_child(phase: str, signum: int, out: Path, cache: Path | None = None,
              lost: bool = False) -> subprocess.CompletedProcess:
    """Run the plan in a child that sends itself ``signum`` in ``phase``; ``cache``: a
    kernel cache folder (default: the usual one); ``lost``: the KeyboardInterrupt of the
    signal is caught and dropped where it is raised (as CasADi's bindings can)."""
    module, attr, when = (LOST_PHASES if lost else PHASES)[phase]
    argv = [sys.executable, "-c", textwrap.dedent(CHILD), module, attr, str(when),
            str(int(signum)), "lost" if lost else "-", "plan", str(REFERENCE), "--out",
            str(out), "--intervals", "10", "--no-animation", "--quiet"]
    env = dict(os.environ)
    if cache is not None:
        env["PLANNER_CACHE_DIR"] = str(cache)
    env.pop("PLANNER_NO_COMPILE", None)
    return subprocess.run(argv, capture_output=True, text=True, timeout=300, env=env,
                          cwd=out.parent)


def earlier_result(tmp_path):
    """A good plan written to ``runs/out`` first: (runs, out, each file's bytes)."""
    from planner.cli import main

    runs = tmp_path / "runs"
    runs.mkdir()
    out = runs / "out"
    assert main(["plan", str(REFERENCE), "--out", str(out), "--intervals", "10",
                 "--no-animation", "--quiet"]) == 0
    return runs, out, {p.name: p.read_bytes() for p in out.iterdir()}


@pytest.mark.parametrize("phase", list(PHASES))
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_at_any_phase(phase, signum, tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    out = runs / "out"
    # an empty cache makes the plan compile its kernels
    cache = tmp_path / "cache" if phase == "compiling" else None
    run = run_child(phase, signum, out, cache)
    assert run.returncode == 128 + int(signum), run.stderr
    lines = run.stderr.strip().splitlines()
    assert lines == [f"planner: interrupted by {signal.Signals(signum).name}"], run.stderr
    assert list(runs.iterdir()) == []  # no output folder, no staging folder


@pytest.mark.parametrize("phase", list(LOST_PHASES))
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_whose_interrupt_was_lost_still_ends_the_plan(phase, signum, tmp_path):
    """CasADi's Python bindings can drop the KeyboardInterrupt of a signal (an operator
    asks its operands for their shape and clears what that raised): the signal still ends
    the plan with 130 / 143, before the next solve or before anything is moved into place."""
    runs, out, before = earlier_result(tmp_path)
    run = run_child(phase, signum, out, lost=True)
    assert run.returncode == 128 + int(signum), run.stderr
    lines = run.stderr.strip().splitlines()
    assert lines == [f"planner: interrupted by {signal.Signals(signum).name}"], run.stderr
    assert [p.name for p in runs.iterdir()] == ["out"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_an_interrupted_write_keeps_the_earlier_result(tmp_path):
    runs, out, before = earlier_result(tmp_path)
    run = run_child("writing", signal.SIGTERM, out)
    assert run.returncode == 143, run.stderr
    assert [p.name for p in runs.iterdir()] == ["out"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_what_a_killed_run_leaves_is_cleaned_by_the_next(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    out = runs / "out"
    run = run_child("writing", signal.SIGKILL, out)
    assert run.returncode == -signal.SIGKILL
    left = [p.name for p in runs.iterdir()]
    assert len(left) == 1 and left[0].startswith(".out.tmp-")  # the staging folder
    assert (runs / left[0] / "trajectory.csv").is_file()
    from planner.cli import main

    assert main(["plan", str(REFERENCE), "--out", str(out), "--intervals", "10",
                 "--no-animation", "--quiet"]) == 0
    assert [p.name for p in runs.iterdir()] == ["out"]


def test_an_error_in_a_progress_callable_is_not_an_interruption(chula2):
    """IPOPT stops in the same way when the iteration callback raises: an ordinary
    exception from the caller's progress callable comes back as itself."""
    import numpy as np

    from planner.planning import plan
    from planner.problem import CollocationOptions, JointTarget, Problem

    def broken(info):
        raise ValueError("a broken progress display")

    problem = Problem(chula2, JointTarget(np.zeros(5)),
                      JointTarget(np.array([1.5, -1.0, -0.15, 1.0, 0.5])),
                      collocation=CollocationOptions(intervals=10))
    with pytest.raises(ValueError, match="a broken progress display"):
        plan(problem, progress=broken)


# --- a real signal while IPOPT iterates, as a user sends it from a terminal or kill ---

ITERATING = re.compile(r"iter +0*[1-9]")  # the live line shows IPOPT past its first iterate


def _plan_on_a_terminal(out: Path, intervals: int) -> tuple[subprocess.Popen, int]:
    """``planner plan`` of this tree with its output on a pseudo-terminal (so that the live
    progress line is drawn), in a session of its own; returns the child and the pty's
    master end."""
    master, slave = pty.openpty()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    child = subprocess.Popen(
        [sys.executable, "-m", "planner.cli", "plan", str(REFERENCE), "--out", str(out),
         "--intervals", str(intervals), "--no-animation", "--no-report"],
        stdin=subprocess.DEVNULL, stdout=slave, stderr=slave, cwd=out.parent, env=env,
        start_new_session=True)
    os.close(slave)
    return child, master


def _read(master: int, wait: float) -> str:
    """What the child wrote on the terminal within ``wait`` seconds ('' if nothing)."""
    ready, _, _ = select.select([master], [], [], wait)
    if not ready:
        return ""
    try:
        return os.read(master, 65536).decode("utf-8", "replace")
    except OSError:  # EIO: the child has closed the terminal
        return ""


@pytest.mark.parametrize("how", ["SIGINT to the group", "SIGINT", "SIGTERM"])
def test_a_signal_while_ipopt_iterates(how, tmp_path):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it), SIGINT to the process
    or SIGTERM while IPOPT iterates: exit 130 / 143 and "interrupted", not a solver
    failure; no staging folder, and the earlier result in the folder is untouched."""
    signum = signal.SIGTERM if how == "SIGTERM" else signal.SIGINT
    runs = tmp_path / "runs"
    runs.mkdir()
    out = runs / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    first = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(REFERENCE),
                            "--out", str(out), "--intervals", "10", "--no-animation",
                            "--quiet"], capture_output=True, text=True, timeout=300,
                           cwd=runs, env=env)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    # 400 intervals: about 30 IPOPT iterations of 0.1 s or more each
    child, master = _plan_on_a_terminal(out, 400)
    try:
        shown, deadline = "", time.monotonic() + 300  # (a first run compiles its kernels)
        while not ITERATING.search(shown) and child.poll() is None:
            assert time.monotonic() < deadline, f"IPOPT never iterated: {shown!r}"
            shown += _read(master, 0.5)
        assert child.poll() is None, f"the plan ended before it was interrupted: {shown!r}"
        sent, deadline = [], time.monotonic() + 120
        while child.poll() is None:
            assert time.monotonic() < deadline, f"not ended by {len(sent)} signals: {shown!r}"
            if not sent or time.monotonic() - sent[-1] > 20:  # again if one was missed
                if how == "SIGINT to the group":
                    os.killpg(child.pid, signum)
                else:
                    os.kill(child.pid, signum)
                sent.append(time.monotonic())
            shown += _read(master, 0.2)
        shown += _read(master, 0.5)
    finally:
        if child.poll() is None:
            child.kill()
        child.wait(timeout=60)
        os.close(master)
    assert child.returncode == 128 + int(signum), shown
    assert f"planner: interrupted by {signal.Signals(signum).name}" in shown, shown
    assert "no solution" not in shown and "error" not in shown, shown
    assert [p.name for p in runs.iterdir()] == ["out"]  # no staging folder left
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
