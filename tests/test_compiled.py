"""Long kernels are compiled quickly first and optimised in the background
(:mod:`planner.collocation.nlp.compiled`): the plan uses the quick libraries at once,
with the same numbers, and the optimised ones replace them in the cache."""

from __future__ import annotations

import dataclasses
import os
import shutil
import time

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
