"""The collision-free path: certified edges, RRT-Connect around a pillar, determinism,
and failures that name the colliding pair."""

from __future__ import annotations

import numpy as np
import pytest

from planner.geometry import Clearances, HalfSpace, Sphere, find_path, segment_is_free

START = np.zeros(5)
GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])
MARGIN = 0.005


@pytest.fixture(scope="module")
def pillar(robots) -> Clearances:
    """A sphere that the straight joint line from START to GOAL cuts through."""
    return Clearances(robots["chula2"], (Sphere((0.35, 0.35, 0.4), 0.08, "pillar"),
                                         HalfSpace((0, 0, 0), (0, 0, 1), "table")))


def dense_minimum(clear: Clearances, waypoints: np.ndarray, per_edge: int = 1000) -> float:
    s = np.linspace(0.0, 1.0, per_edge + 1)[:, None]
    return min(float(clear.batch(a + s * (b - a)).min())
               for a, b in zip(waypoints[:-1], waypoints[1:], strict=True))


def test_the_straight_line_collides_and_the_edge_check_says_so(pillar):
    assert dense_minimum(pillar, np.vstack([START, GOAL])) < 0
    assert not segment_is_free(pillar, START, GOAL, MARGIN)


def test_a_certified_edge_is_free_on_a_dense_grid(pillar):
    rng = np.random.default_rng(31)
    model = pillar.robot.model
    accepted = 0
    for _ in range(30):
        q0, q1 = rng.uniform(model.lower(), model.upper(), (2, model.n))
        q1 = q0 + 0.3 * (q1 - q0)
        if segment_is_free(pillar, q0, q1, MARGIN):
            accepted += 1
            assert dense_minimum(pillar, np.vstack([q0, q1])) >= MARGIN
    assert accepted >= 5


def test_rrt_connect_finds_a_path_around_the_pillar(pillar):
    result = find_path(pillar, START, GOAL, margin=MARGIN, seed=3)
    assert result.success, result.message
    w = result.waypoints
    assert np.array_equal(w[0], START) and np.array_equal(w[-1], GOAL)
    assert len(w) >= 3
    assert dense_minimum(pillar, w) >= MARGIN
    model = pillar.robot.model
    assert np.all(w >= model.lower() - 1e-12) and np.all(w <= model.upper() + 1e-12)
    again = find_path(pillar, START, GOAL, margin=MARGIN, seed=3)
    assert np.array_equal(again.waypoints, w)  # deterministic for a seed


def test_a_free_straight_line_is_returned_as_it_is(robots):
    clear = Clearances(robots["chula2"], (Sphere((-0.5, -0.5, 0.4), 0.05, "far"),))
    result = find_path(clear, START, GOAL, margin=MARGIN)
    assert result.success and result.iterations == 0 and len(result.waypoints) == 2


def test_a_start_in_collision_names_the_link_and_obstacle(robots):
    clear = Clearances(robots["chula2"], (Sphere((0.55, 0.0, 0.4), 0.05, "ball"),))
    result = find_path(clear, START, GOAL, margin=MARGIN)
    assert not result.success
    assert "start is in collision" in result.message
    assert "link 2 a vs obstacle 'ball'" in result.message


def test_an_exhausted_budget_is_a_failure_with_a_reason(pillar):
    result = find_path(pillar, START, GOAL, margin=MARGIN, max_iterations=1)
    assert not result.success
    assert "no collision-free path found in 1 iterations" in result.message
    assert result.waypoints.shape == (0, 5)


def test_closest_approaches_along_the_found_path(pillar):
    from planner.geometry import closest_approaches

    result = find_path(pillar, START, GOAL, margin=MARGIN, seed=3)
    s = np.linspace(0.0, 1.0, 201)[:, None]
    w = result.waypoints
    Q = np.vstack([a + s * (b - a) for a, b in zip(w[:-1], w[1:], strict=True)])
    t = np.linspace(0.0, 2.0, len(Q))
    rows = closest_approaches(pillar, t, Q)
    assert [r.obstacle for r in rows] == ["obstacle 'pillar'", "obstacle 'table'", "self"]
    C = pillar.batch(Q)
    for r in rows:
        cols = [k for k, p in enumerate(pillar.pairs) if p.name.endswith(r.obstacle)
                or (r.obstacle == "self" and p.obstacle is None)]
        assert r.clearance == C[:, cols].min() >= MARGIN
        assert t[r.index] == r.time and r.pair in pillar.names
