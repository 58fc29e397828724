"""The process-wide caches: bounded, least recently used first out, cleared in one call."""

from __future__ import annotations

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
