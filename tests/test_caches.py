"""The process-wide caches: bounded, least recently used first out, cleared in one call."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

from planner import caches


def test_a_cache_keeps_its_bound_and_drops_the_least_recently_used():
    store = caches.BoundedCache("test.lru", 2)
    store.put("a", 1)
    store.put("b", 2)
    assert store.get("a") == 1  # a is now the most recent
    store.put("c", 3)
    assert "b" not in store and "a" in store and "c" in store and len(store) == 2
    made = []
    assert store.get_or_make("d", lambda: made.append(1) or 4) == 4
    assert store.get_or_make("d", lambda: made.append(1) or 5) == 4 and made == [1]
    with pytest.raises(ValueError, match="at least 1"):
        caches.BoundedCache("test.empty", 0)


def test_memoize_registers_its_cache_and_clear_empties_every_cache():
    calls = []

    @caches.memoize("test.memo", 4)
    def square(x):
        calls.append(x)
        return x * x

    assert [square(3), square(3), square(4)] == [9, 9, 16] and calls == [3, 4]
    assert caches.info()["test.memo"] == (2, 4)
    other = caches.cache("test.other", 3)
    other.put(1, 1)
    caches.clear("test.other")
    assert len(other) == 0 and caches.info()["test.memo"] == (2, 4)
    caches.clear()
    assert all(entries == 0 for entries, _ in caches.info().values())
    square(3)
    assert calls == [3, 4, 3]


def test_memoize_takes_keyword_arguments_as_functools_does():
    calls = []

    @caches.memoize("test.keywords", 4)
    def scaled(x, factor=2.0):
        calls.append((x, factor))
        return x * factor

    assert [scaled(1), scaled(1), scaled(1, factor=3.0), scaled(1, factor=3.0)] == [
        2.0, 2.0, 3.0, 3.0]
    assert calls == [(1, 2.0), (1, 3.0)] and len(scaled.cache) == 2
    caches.clear("test.keywords")


def test_the_planner_caches_are_all_registered(chula2):
    import numpy as np

    from planner.collocation import build_nlp, clear_cache, structure_of
    from planner.problem import JointTarget, Problem

    problem = Problem(chula2, JointTarget(np.zeros(5)), JointTarget(np.full(5, 0.1)))
    build_nlp(structure_of(problem))
    held = caches.info()
    for name in ("collocation.nlp", "collocation.kernels", "collocation.derivatives"):
        assert held[name][0] >= 1 and held[name][1] >= 1, name
    assert all(bound < 1000 for _, bound in held.values())
    clear_cache()
    assert caches.info()["collocation.nlp"][0] == 0


# -- every cache goes through planner/caches.py ---------------------------------------

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "planner"

# Module-level containers that functions fill on purpose and that are not caches
# ((module path under planner/, name): why each may stay as it is).
NOT_CACHES = {
    ("caches.py", "_CACHES"): "the registry of the caches themselves",
    ("check/kinds/base.py", "_REGISTRY"): "the check kinds, one per kind, made on import",
    ("constraints/base.py", "_CONSTRAINTS"): "the constraints, one per kind, made on import",
    ("interrupts.py", "received"): "the signals a solve held, cleared when they are raised",
    ("collocation/nlp/compiled.py", "COMPILE_LISTENERS"): "displays told of compilations",
    ("collocation/nlp/compiled.py", "_RUNNING"): "the optimising compilers running now",
    ("collocation/nlp/compiled.py", "_WAITING"): "the optimising compilers waiting to run",
    ("collocation/ipopt.py", "_LOG_DIR"): "the IPOPT log folder: made once, removed at exit",
    ("sweeps/worker.py", "_PRIVATE"): "the worker's folder: made once, removed at exit",
    ("quick_exit.py", "_REGISTERED"): "whether the exit's freeze is registered: once",
}
CONTAINERS = {"dict", "list", "set", "OrderedDict", "defaultdict", "deque"}
MUTATORS = {"append", "appendleft", "extend", "insert", "add", "update", "setdefault",
            "__setitem__"}
NOT_A_KEY = "not a cache key"  # the comment that lets a line call id()


def _modules() -> dict[str, ast.Module]:
    """Every module of planner/ by its path under planner/ (posix), parsed."""
    return {p.relative_to(PACKAGE).as_posix(): ast.parse(p.read_text(encoding="utf-8"))
            for p in sorted(PACKAGE.rglob("*.py"))}


def _module_level(body: list[ast.stmt]):
    """The statements run on import (not inside a function or class), with those
    under a module-level if/try/with."""
    for stmt in body:
        yield stmt
        if isinstance(stmt, (ast.If, ast.Try, ast.With)):
            for block in ("body", "orelse", "finalbody"):
                yield from _module_level(getattr(stmt, block, []))
            for handler in getattr(stmt, "handlers", []):
                yield from _module_level(handler.body)


def _is_container(value: ast.expr | None) -> bool:
    if isinstance(value, (ast.Dict, ast.List, ast.Set, ast.DictComp, ast.ListComp,
                          ast.SetComp)):
        return True
    if isinstance(value, ast.Call):
        func = value.func
        name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
        return name in CONTAINERS
    return False


def _containers(tree: ast.Module) -> set[str]:
    """Names bound on import to a dict, list, set (or OrderedDict, defaultdict, deque)."""
    out = set()
    for stmt in _module_level(tree.body):
        if isinstance(stmt, ast.Assign) and _is_container(stmt.value):
            out |= {t.id for t in stmt.targets if isinstance(t, ast.Name)}
        elif (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name)
              and _is_container(stmt.value)):
            out.add(stmt.target.id)
    return out


def _name_of(node: ast.expr) -> str | None:
    """``NAME`` of ``NAME`` or of ``module.NAME``."""
    if isinstance(node, ast.Name):
        return node.id
    return node.attr if isinstance(node, ast.Attribute) else None


def _filled_in_functions(tree: ast.Module) -> set[str]:
    """Names that some function of ``tree`` fills: ``NAME[k] = ...`` (or ``+=``), or a
    call of one of :data:`MUTATORS` on ``NAME``; ``module.NAME`` counts as ``NAME``."""
    out = set()
    for func in ast.walk(tree):
        if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        for node in ast.walk(func):
            targets = []
            if isinstance(node, ast.Assign):
                targets = node.targets
            elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
                targets = [node.target]
            out |= {_name_of(t.value) for t in targets if isinstance(t, ast.Subscript)}
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in MUTATORS):
                out.add(_name_of(node.func.value))
    return out - {None}


def test_no_module_keeps_a_cache_of_its_own():
    """A cache outside planner/caches.py is unbounded and survives caches.clear(): a
    functools cache, a module-level dict/list/set that functions fill (unless it is one of
    the explicit non-caches above), a name rebound by ``global``, a BoundedCache made
    directly (not registered) or a name imported from planner.caches (which hides a
    cache from the scan of the names in the next test)."""
    found, seen = [], set()
    modules = _modules()
    filled = set().union(*map(_filled_in_functions, modules.values()))  # from any module
    for path, tree in modules.items():
        for name in _containers(tree) & filled:
            seen.add((path, name))
            if (path, name) not in NOT_CACHES:
                found.append(f"{path}: module-level {name} is filled by a function")
        for node in ast.walk(tree):
            where = f"{path}:{getattr(node, 'lineno', '?')}"
            if isinstance(node, ast.ImportFrom) and node.module == "functools":
                found += [f"{where}: functools.{a.name}" for a in node.names
                          if a.name in ("cache", "lru_cache")]
            elif (isinstance(node, ast.Attribute) and node.attr in ("cache", "lru_cache")
                  and isinstance(node.value, ast.Name) and node.value.id == "functools"):
                found.append(f"{where}: functools.{node.attr}")
            elif isinstance(node, ast.Global):
                found.append(f"{where}: global {', '.join(node.names)}")
            elif isinstance(node, ast.ImportFrom) and node.module == "planner.caches":
                found.append(f"{where}: from planner.caches import (use caches.cache)")
            elif (path != "caches.py" and isinstance(node, ast.Attribute)
                  and node.attr == "BoundedCache"):
                found.append(f"{where}: a BoundedCache outside caches.cache()")
    assert not found, "caches outside planner/caches.py:\n" + "\n".join(found)
    assert seen == set(NOT_CACHES), "allowed non-caches that no longer exist"


def test_no_module_calls_id_for_a_key():
    """``id()`` numbers are reused by later objects: a key holds the object itself. A line
    that calls id() for anything else says so in a comment (:data:`NOT_A_KEY`)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id == "id" and NOT_A_KEY not in lines[node.lineno - 1]):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not found, "id() calls (a cache key?):\n" + "\n".join(found)


def _cache_names_in_source() -> set[str]:
    """The names of every ``caches.cache(...)`` and ``caches.memoize(...)`` in planner/
    (each must be a string literal, so that this finds them all)."""
    names = set()
    for path, tree in _modules().items():
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("cache", "memoize")
                    and isinstance(node.func.value, ast.Name)
                    and node.func.value.id == "caches"):
                first = node.args[0] if node.args else None
                assert isinstance(first, ast.Constant) and isinstance(first.value, str), (
                    f"{path}:{node.lineno}: a cache named by a literal string")
                names.add(first.value)
    return names


def _documented() -> dict[str, int]:
    """{name: bound} of the list in planner/caches.py's docstring (``- ``name``: key ->
    value, bound.``; one bullet may name several caches of one bound, ``N each.``)."""
    text = caches.__doc__
    section = text[text.index("The caches (name: key -> value, bound)"):text.index("Keys are")]
    out = {}
    for bullet in section.split("\n- ")[1:]:
        bound = re.search(r",\s+(\d+)(?: each)?\.\s*$", bullet)
        assert bound and "``:" in bullet, f"not 'names: key -> value, bound.': {bullet}"
        for name in re.findall(r"``([a-z_]+\.[a-z_]+)``", bullet[:bullet.index("``:") + 2]):
            assert name not in out, f"{name} listed twice"
            out[name] = int(bound.group(1))
    return out


def _planner_caches() -> dict[str, tuple[int, int]]:
    return {name: held for name, held in caches.info().items() if not name.startswith("test.")}


@pytest.fixture(scope="module")
def planned():
    """Every module of planner imported and a small plan of scenarios/reference.yaml
    (10 intervals, no refinement) made, so that every cache exists and some are full."""
    import planner

    for module in pkgutil.walk_packages(planner.__path__, "planner."):
        if not module.name.endswith("__main__"):
            importlib.import_module(module.name)
    problem = planner.load_scenario(ROOT / "scenarios" / "reference.yaml")
    problem = dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, intervals=10, accuracy=1.0))
    result = planner.plan(problem)
    assert result.success, result.message
    return result


def test_the_docstring_lists_every_cache_with_its_bound(planned):
    documented = _documented()
    registered = {name: bound for name, (_, bound) in _planner_caches().items()}
    assert set(documented) == set(registered), (
        f"registered, not in the docstring: {sorted(set(registered) - set(documented))}; "
        f"in the docstring, not registered: {sorted(set(documented) - set(registered))}")
    assert documented == registered, "bounds differ from the docstring's"
    assert _cache_names_in_source() == set(registered), "a cache made only on some paths"


def test_no_cache_key_holds_an_id(planned):
    """No key (nor a tuple or dataclass in it) holds an int as large as an address: an
    ``id()`` of an object the cache does not keep alive, whose number a later one may get."""

    def ints(x, depth=0):
        if isinstance(x, bool) or depth > 6:
            return
        if isinstance(x, int):
            yield x
        elif isinstance(x, (tuple, frozenset)):
            for item in x:
                yield from ints(item, depth + 1)
        elif dataclasses.is_dataclass(x) and not isinstance(x, type):
            for f in dataclasses.fields(x):
                yield from ints(getattr(x, f.name), depth + 1)

    held = {name: caches.cache(name, 1).keys() for name in _planner_caches()}
    assert sum(map(len, held.values())) > 0
    large = {name: [i for key in keys for i in ints(key) if abs(i) >= 2**32]
             for name, keys in held.items()}
    assert not any(large.values()), large


def test_clear_empties_every_planner_cache(planned):
    held = _planner_caches()
    assert held["collocation.nlp"][0] >= 1 and held["collocation.kernels"][0] >= 1
    assert held["retime.path_torque"][0] >= 1  # the plan's TOPPRA baseline
    caches.clear()
    assert all(entries == 0 for entries, _ in _planner_caches().values())
