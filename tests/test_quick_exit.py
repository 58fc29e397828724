"""A command's process leaves its objects to the operating system when it exits: the
garbage collector's objects are frozen by an ``atexit`` handler, so the shutdown's
collections pass over them; the other handlers still run and the output is flushed.

Each check runs in a fresh interpreter (this test session's exit is not the point)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(code: str) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc


# prints, as the very last atexit handler to run, how many objects are frozen
PROBE = ("import atexit, gc, sys\n"
         "atexit.register(lambda: sys.stdout.write(f'frozen {gc.get_freeze_count()}\\n'))\n")


def frozen_at_exit(stdout: str) -> int:
    return int(stdout.strip().splitlines()[-1].removeprefix("frozen "))


def test_a_command_freezes_the_collector_at_exit_and_the_other_handlers_run(tmp_path):
    mark = tmp_path / "handler_ran"
    code = (PROBE
            + "from planner.cli import main\n"
            + "assert gc.get_freeze_count() == 0\n"
            + "assert main(['check', 'scenarios/reference.yaml', '-q']) == 0\n"
            + "assert gc.get_freeze_count() == 0  # only the exit freezes\n"
            + f"atexit.register(open({str(mark)!r}, 'w').close)  # runs before the probe\n"
            + "print('before the exit')  # a pipe's buffer: flushed at the exit\n")
    out = run(code).stdout
    assert frozen_at_exit(out) > 1000  # the modules' objects, at least
    assert out.startswith("before the exit")
    assert mark.exists()


def test_without_a_command_nothing_is_frozen():  # the check above can fail
    out = run(PROBE + "import planner\n").stdout
    assert frozen_at_exit(out) == 0


def test_registering_twice_freezes_once():
    code = (PROBE + "from planner.quick_exit import skip_collection_at_exit\n"
            "import atexit\n"
            "before = atexit._ncallbacks()\n"
            "skip_collection_at_exit(); skip_collection_at_exit()\n"
            "assert atexit._ncallbacks() == before + 1\n")
    assert frozen_at_exit(run(code).stdout) > 0


def test_a_local_sweep_worker_freezes_the_collector_at_exit():
    code = (PROBE + "from planner.sweeps.worker import ignore_interrupts\n"
            "ignore_interrupts()\n")
    assert frozen_at_exit(run(code).stdout) > 1000
