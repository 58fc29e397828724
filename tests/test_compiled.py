"""Long kernels are compiled quickly first and optimised in the background
(:mod:`planner.collocation.nlp.compiled`): the plan uses the quick libraries at once,
with the same numbers, and the optimised ones replace them in the cache."""

from __future__ import annotations

import contextlib
import dataclasses
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from planner import caches
from planner.collocation.nlp import compiled
from planner.collocation.nlp.blocks import local_derivatives
from planner.problem import CollocationOptions, JointTarget, Problem
from planner.robot import Robot


def _kernels(model):
    from planner.collocation.nlp.kernels import build_kernels

    ker = build_kernels(model, "trapezoidal")
    return {name: compiled.compiled_kernel(model, "trapezoidal", name) for name in
            ("point", "interval")}, ker


@pytest.fixture
def fresh(tmp_path, monkeypatch):
    if not compiled.enabled() or not shutil.which(os.environ.get("CC", "gcc")):
        pytest.skip("compiling is switched off or there is no C compiler")
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(tmp_path))
    caches.clear("collocation.library", "collocation.loaded", "collocation.nlp")
    yield tmp_path
    caches.clear("collocation.library", "collocation.loaded", "collocation.nlp")


def test_quick_libraries_first_then_the_optimised_ones(fresh, chula2, monkeypatch):
    monkeypatch.setattr(compiled, "QUICK_SOURCE", 0)  # every kernel counts as long
    model = dataclasses.replace(chula2.model, name="quick-first")  # its own libraries
    path, note = compiled.library(model, "trapezoidal", ("point", "interval"))
    assert path is not None and path.name.endswith(".quick.so"), note
    loaded, ker = _kernels(model)
    rng = np.random.default_rng(4)
    for name, (fast, der) in loaded.items():
        f = getattr(ker, name)
        args = [rng.uniform(-1, 1, f.size_in(i)) for i in range(f.n_in())]
        assert np.array_equal(np.array(fast(*args)), np.array(f(*args))), name
        jac = local_derivatives(f).jac  # the same derivative, evaluated by CasADi
        assert np.allclose(np.array(der.jac(*args)), np.array(jac(*args)), rtol=1e-13,
                           atol=1e-13), name
    # the detached compiler replaces each quick library by the optimised one
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        names = sorted(p.name for p in fresh.glob("plc_*"))
        if not any(".quick" in n or n.startswith(".") for n in names) and len(names) == 2:
            break
        time.sleep(0.5)
    names = sorted(p.name for p in fresh.iterdir())
    assert [n.rsplit("_", 1)[1] for n in names] == ["interval.so", "point.so"], names
    # a new process (here: the memo emptied) loads the optimised ones
    caches.clear("collocation.library", "collocation.loaded")
    path, note = compiled.library(model, "trapezoidal", ("point", "interval"))
    assert path.name.endswith("_point.so") and "loaded from the kernel cache" in note


def test_a_plan_on_quick_libraries_equals_the_virtual_machines(fresh, chula2, monkeypatch):
    monkeypatch.setattr(compiled, "QUICK_SOURCE", 0)
    model = dataclasses.replace(chula2.model, name="quick-plan")
    robot = Robot(model)
    problem = Problem(robot, JointTarget(np.zeros(robot.n)),
                      JointTarget(np.array([0.5, -0.4, -0.1, 0.3, 0.2])),
                      collocation=CollocationOptions(scheme="trapezoidal", intervals=10))
    from planner.collocation import solve

    quick = solve(problem)
    assert quick.success and any("quick.so" in n for n in quick.notes), quick.notes
    caches.clear("collocation.library", "collocation.loaded", "collocation.nlp",
                 "collocation.solutions")
    monkeypatch.setenv("PLANNER_NO_COMPILE", "1")
    plain = solve(problem)
    assert plain.success
    assert abs(quick.duration - plain.duration) <= 1e-9 * plain.duration


def test_the_constraints_row_kernels_are_compiled_with_the_same_numbers(fresh, chula2):
    """The planner's own constraints (here the jerk and effort-rate rows) are evaluated
    by compiled code equal to their SX kernels; a script's own constraint is not
    compiled (its rows may hold numbers its source does not show)."""
    from planner.collocation.nlp.constraints import constraint_kernel
    from planner.constraints import constraints
    from planner.constraints.base import Constraint

    model = dataclasses.replace(chula2.model, name="constraint-kernels")
    rng = np.random.default_rng(7)
    for name in ("jerk", "effort_rate"):
        c = constraints()[name]
        fast = compiled.compiled_constraint(model, "hermite_simpson", c)
        assert fast is not None, name
        ext, der = fast
        f = constraint_kernel(model, "hermite_simpson", c).function
        args = [rng.uniform(-1, 1, f.size_in(i)) for i in range(f.n_in())]
        assert np.allclose(np.array(ext(*args)), np.array(f(*args)), rtol=1e-13,
                           atol=1e-13), name
        jac = local_derivatives(f).jac
        assert np.allclose(np.array(der.jac(*args)), np.array(jac(*args)), rtol=1e-12,
                           atol=1e-12), name

    class ScriptBound(Constraint):
        name = "script_bound"

        def usage(self, samples, ctx, grid=None):
            return np.zeros((len(samples.t), 1))

    assert compiled.constraint_library(model, "hermite_simpson", ScriptBound()) is None


def test_a_library_holds_its_kernels_derivative_patterns(fresh, chula2, monkeypatch):
    """A kernel's library holds the nonzero patterns of its derivatives: a process that
    loads it takes them from there (no SX derivation), equal to the SX derivatives'
    patterns, with the same numbers; a library without them (an older one) falls back
    to deriving the SX kernel."""
    model = dataclasses.replace(chula2.model, name="stored-patterns")
    compiled.library(model, "trapezoidal", ("point", "interval"))
    from planner.collocation.nlp.kernels import build_kernels

    ker = build_kernels(model, "trapezoidal")
    want = {name: local_derivatives(getattr(ker, name)) for name in ("point", "interval")}
    caches.clear("collocation.loaded", "collocation.derivatives")

    def no_derivation(f):
        raise AssertionError(f"{f.name()} derived although its library holds its patterns")

    monkeypatch.setattr(compiled, "local_derivatives", no_derivation)
    loaded, _ = _kernels(model)
    rng = np.random.default_rng(5)
    for name, (_, der) in loaded.items():
        ref = want[name]
        for attr in ("jac_rows", "jac_cols", "hess_rows", "hess_cols"):
            assert np.array_equal(getattr(der, attr), getattr(ref, attr)), (name, attr)
        f = getattr(ker, name)
        args = [rng.uniform(-1, 1, f.size_in(i)) for i in range(f.n_in())]
        lam = rng.uniform(-1, 1, f.size1_out(0))
        assert np.allclose(np.array(der.hess(*args, lam)), np.array(ref.hess(*args, lam)),
                           rtol=1e-12, atol=1e-12), name
    monkeypatch.undo()
    # an older library, without the patterns: derived from the SX kernel
    caches.clear("collocation.loaded")
    monkeypatch.setattr(compiled, "_stored_pattern", lambda name, path: None)
    loaded, _ = _kernels(model)
    for name, (_, der) in loaded.items():
        assert np.array_equal(der.hess_rows, want[name].hess_rows), name
        assert np.array_equal(der.jac_cols, want[name].jac_cols), name
# -- the detached optimising compilers: reaped, capped, never waited for ---------------

HELD_COMPILER = """#!/bin/sh
# The C compiler, except that an optimising run (-O1) logs its start and end and waits
# for the file {release} first (the test decides when it may finish; 10 minutes at most).
case " $* " in
  *" -O1 "*)
    echo "start $$" >> {log}
    n=0; while [ ! -e {release} ] && [ $n -lt 12000 ]; do sleep 0.05; n=$((n + 1)); done
    {cc} "$@"; status=$?
    echo "end $$" >> {log}
    exit $status;;
esac
exec {cc} "$@"
"""


@pytest.fixture
def held(tmp_path_factory, monkeypatch):
    """A compiler whose optimising runs wait for a release file: (log, release)."""
    folder = tmp_path_factory.mktemp("held_compiler")
    log, release = folder / "optimising.log", folder / "release"
    script = folder / "cc"
    script.write_text(HELD_COMPILER.format(log=log, release=release,
                                           cc=shutil.which(os.environ.get("CC", "gcc"))))
    script.chmod(0o755)
    monkeypatch.setenv("CC", str(script))
    yield log, release
    release.touch()  # a failed test leaves no compiler held


def most_at_once(log) -> tuple[int, int]:
    """(most optimising runs at once, runs ended) from the held compiler's log."""
    running = most = ended = 0
    for line in log.read_text().splitlines():
        running += 1 if line.startswith("start") else -1
        ended += line.startswith("end")
        most = max(most, running)
    return most, ended


def zombie_children() -> list[int]:
    """Process ids of this process's children that ended and were not waited for."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if fields[0] == "Z" and int(fields[1]) == os.getpid():
                out.append(int(stat.parent.name))
    return out


def wait_for(condition, what: str, limit: float = 300.0) -> None:
    deadline = time.monotonic() + limit
    while not condition():
        assert time.monotonic() < deadline, f"still waiting for {what}"
        time.sleep(0.1)


def optimised(folder) -> list[str]:
    return sorted(p.name for p in folder.glob("plc_*.so") if ".quick" not in p.name)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_optimising_compilers_run_one_at_a_time_and_leave_no_zombie(fresh, held, chula2,
                                                                      monkeypatch):
    """Two long kernels: the plan's libraries are the quick ones, one optimising
    compiler runs and the other waits for it; once both end, both optimised libraries
    are in the cache and no child of this process is left unreaped."""
    log, release = held
    monkeypatch.setattr(compiled, "QUICK_SOURCE", 0)
    monkeypatch.setattr(compiled, "OPTIMISE_SLOTS", 1)
    model = dataclasses.replace(chula2.model, name="one-at-a-time")
    path, note = compiled.library(model, "trapezoidal", ("point", "interval"))
    assert path is not None and path.name.endswith(".quick.so"), note
    wait_for(lambda: log.exists(), "the first optimising compiler")
    assert compiled.optimising() == 1 and len(compiled._WAITING) == 1
    release.touch()
    wait_for(lambda: len(optimised(fresh)) == 2 and compiled.optimising() == 0,
             "both optimised libraries")
    assert most_at_once(log) == (1, 2), log.read_text()
    assert not zombie_children()
    assert not list(fresh.glob("*.quick.so")) and not list(fresh.glob(".*"))


EXITING = """
import dataclasses, sys
import planner
from planner.collocation.nlp import compiled
compiled.QUICK_SOURCE = 0
compiled.OPTIMISE_SLOTS = 1
model = dataclasses.replace(planner.load_robot(sys.argv[1]).model, name="handed-over")
path, note = compiled.library(model, "trapezoidal", ("point", "interval"))
print(path.name)
"""


def test_a_process_exits_without_waiting_and_its_queued_compiler_still_runs(
        fresh, held, tmp_path):
    """A process that started an optimising compiler (held) and queued a second exits at
    once, with Python's development mode showing no ResourceWarning; the queued one is
    handed over and runs after the first, never beside it."""
    import subprocess
    import sys

    log, release = held
    proc = subprocess.run([sys.executable, "-X", "dev", "-c", EXITING,
                           str(Path(__file__).parents[1] / "models" / "chula2.yaml")],
                          capture_output=True, text=True, timeout=600,
                          env=dict(os.environ, PLANNER_CACHE_DIR=str(fresh)))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith(".quick.so")
    assert "ResourceWarning" not in proc.stderr, proc.stderr
    release.touch()  # the process ended while its compiler was held
    wait_for(lambda: len(optimised(fresh)) == 2 and not list(fresh.glob(".*")),
             "both optimised libraries")
    assert most_at_once(log) == (1, 2), log.read_text()


def test_a_forked_child_leaves_its_parents_compilers_to_the_parent(fresh, held, chula2,
                                                                   monkeypatch):
    """A child forked while one optimising compiler runs (held) and one waits, exiting
    through its exit handlers (as a worker process may), hands nothing over: the two
    libraries are optimised once each, one at a time."""
    log, release = held
    monkeypatch.setattr(compiled, "QUICK_SOURCE", 0)
    monkeypatch.setattr(compiled, "OPTIMISE_SLOTS", 1)
    model = dataclasses.replace(chula2.model, name="forked")
    compiled.library(model, "trapezoidal", ("point", "interval"))
    wait_for(lambda: log.exists(), "the first optimising compiler")
    pid = os.fork()
    if pid == 0:  # the child: its exit handlers run (a plain exit, not os._exit)
        code = 0 if compiled.optimising() == 0 and not compiled._WAITING else 1
        try:
            compiled._hand_over_waiting()
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0  # the child saw no compiler of its own
    release.touch()
    wait_for(lambda: len(optimised(fresh)) == 2 and compiled.optimising() == 0,
             "both optimised libraries")
    time.sleep(1.0)  # a duplicate handed over by the child would have started by now
    assert most_at_once(log) == (1, 2), log.read_text()
