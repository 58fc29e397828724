"""Mesh refinement (planner.collocation.method.refined_mesh): the errors it predicts on the
refined mesh, the cap on one round's growth, and a motion through many via points close
together that it makes accurate in few rounds and fewer intervals than a uniform mesh
that is.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import planner
from planner.collocation import method
from planner.collocation.method import (
    CollocationSolve,
    accuracy_pieces,
    joint_steps,
    predicted_errors,
    refined_mesh,
)
from planner.problem import CollocationOptions, JointTarget, Problem

Q_START = np.zeros(5)
Q_GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])  # scenarios/reference.yaml's


def many_via_points(robot, count: int, intervals: int, **options) -> Problem:
    """The reference motion through ``count`` via points near its straight joint line
    (seeded perturbations of up to 0.1 rad, 0.01 m), on ``intervals`` intervals."""
    rng = np.random.default_rng(0)
    span = np.array([1.0, 1.0, 0.1, 1.0, 1.0])
    lo, hi = np.array([-9, -9, -0.25, -9, -9]), np.array([9, 9, 0.0, 9, 9])
    via = tuple(JointTarget(np.clip(Q_START + (Q_GOAL - Q_START) * (i + 1) / (count + 1)
                                    + 0.1 * span * rng.uniform(-1, 1, 5), lo, hi))
                for i in range(count))
    return Problem(robot, JointTarget(Q_START), JointTarget(Q_GOAL), via=via,
                   collocation=CollocationOptions(intervals=intervals, **options))


@pytest.fixture(scope="module")
def solved(chula2):
    """One solve on 8 intervals (2 phases), its accuracy then marked failed so that
    refined_mesh reads the errors the tests set."""
    via = JointTarget(0.5 * (Q_START + Q_GOAL))
    problem = Problem(chula2, JointTarget(Q_START), JointTarget(Q_GOAL), via=(via,),
                      collocation=CollocationOptions(intervals=8, accuracy=1.0))
    solve = CollocationSolve(problem)
    result = solve.run_mesh()
    result.verification["checks"]["accuracy"] = "fail"
    solve.problem = dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, accuracy=1e-3))
    return solve, result


def pieces_of(mesh, solve) -> np.ndarray:
    """Pieces per old interval: each old fraction is the sum of its pieces'."""
    out, k, w = [], 0, np.asarray(mesh.fractions)
    for f in solve.fractions:
        start = k
        while w[start:k].sum() < f * (1 - 1e-9):
            k += 1
        out.append(k - start)
    return np.array(out)


def test_splitting_the_largest_step_lifts_the_position_errors_left_whole():
    A = 1e-3
    steps = np.array([0.4, 1.0, 0.4, 0.3, 0.2])  # the largest joint step of each interval
    err = np.array([0.9, 20.0, 0.9, 0.3, 0.9]) * A
    pieces, e = accuracy_pieces(err, err.copy(), steps, A, 3.0)  # all in position parts
    # interval 1 is split; the largest step falls from 1.0, so the position errors
    # relative to it rise by the factor it falls by: intervals 0, 2 and 4 (0.9 A) are
    # lifted above A and split too
    factor = steps.max() / np.max(steps / pieces)
    assert pieces[1] >= 4 and factor > 1 / 0.9
    np.testing.assert_allclose(e, err * factor)
    assert (pieces[[0, 2, 4]] >= 2).all()
    assert (pieces[e > A] >= 2).all() and (pieces[e <= A] == 1).all()
    # the same errors in the velocity parts (over the largest speed, which more nodes
    # can only raise) are left as they are
    pieces, e = accuracy_pieces(err, np.where(np.arange(5) == 1, err, 0.0), steps, A, 3.0)
    np.testing.assert_array_equal(e[[0, 2, 3, 4]], err[[0, 2, 3, 4]])
    np.testing.assert_array_equal(pieces, [1, pieces[1], 1, 1, 1])
    # without the parts (an error set by hand) the errors are taken as they are
    np.testing.assert_array_equal(predicted_errors(err, None, steps, pieces), err)


def test_refined_mesh_splits_by_the_predicted_errors(solved):
    solve, result = solved
    steps = joint_steps(solve.attempts[-1].solution)
    err = np.full(8, 0.9e-3)
    err[int(np.argmax(steps))] = 0.02
    solve.interval_error, solve.interval_error_position = err, err.copy()
    expected, _ = accuracy_pieces(err, err, steps, 1e-3, method.ERROR_ORDER["hermite_simpson"])
    mesh = refined_mesh(solve, result)
    np.testing.assert_array_equal(pieces_of(mesh, solve), expected)
    assert mesh.intervals == expected.sum() and mesh.capped == ""


def test_the_predicted_errors_never_fall_and_the_pieces_reach_a_fixed_point():
    rng = np.random.default_rng(1)
    err = rng.uniform(0, 3e-3, 50)
    position = err * rng.uniform(0, 1, 50)
    steps = rng.uniform(0.01, 0.1, 50)
    pieces, e = accuracy_pieces(err, position, steps, 1e-3, 3.0)
    assert (e >= err - 1e-15).all()
    np.testing.assert_array_equal(e, predicted_errors(err, position, steps, pieces))
    again, _ = accuracy_pieces(err, position, steps, 1e-3, 3.0)
    np.testing.assert_array_equal(pieces, again)
    # every interval predicted above the accuracy is split, to at most MAX_SPLIT pieces
    assert (pieces[e > 1e-3] >= 2).all() and pieces.max() <= method.MAX_SPLIT
    assert (pieces[e <= 1e-3] == 1).all()


def test_one_round_at_most_doubles_the_intervals_or_adds_the_minimum(solved, monkeypatch):
    solve, result = solved
    solve.interval_error = np.full(8, 0.5)  # every interval wants MAX_SPLIT pieces
    solve.interval_error_position = np.full(8, 0.5)
    mesh = refined_mesh(solve, result)
    assert mesh.intervals == 8 + method.ROUND_MIN_ADDED and "one round's growth" in mesh.capped
    monkeypatch.setattr(method, "ROUND_MIN_ADDED", 4)
    mesh = refined_mesh(solve, result)
    assert mesh.intervals == 16 and "2 times the intervals" in mesh.capped
    solve.interval_error = np.full(8, 1.1e-3)  # two pieces each: within the cap
    solve.interval_error_position = np.full(8, 1.1e-3)
    assert refined_mesh(solve, result).capped == ""


def test_a_capped_round_says_so_and_the_next_round_goes_on(chula2, monkeypatch):
    monkeypatch.setattr(method, "ROUND_MIN_ADDED", 1)
    monkeypatch.setattr(method, "ROUND_GROWTH", 1.25)
    r = planner.plan(Problem(chula2, JointTarget(Q_START), JointTarget(Q_GOAL),
                             collocation=CollocationOptions(intervals=4)))
    assert r.success, r.message
    capped = [n for n in r.notes if "stopped at one round's growth" in n]
    assert capped and r.verification["mesh"]["refinements"] >= 2
    assert r.verification["integration_error_relative"] <= 1e-3


def test_many_via_points_are_made_accurate_in_few_rounds_on_a_bounded_mesh(chula2):
    # 19 via points near the line, 2 intervals per phase (the fewest): too coarse
    coarse = many_via_points(chula2, 19, 40)
    r = planner.plan(coarse)
    v = r.verification
    assert r.success and r.status == "solved", r.message
    assert v["passed"] and all(c == "pass" for c in v["checks"].values())
    assert v["integration_error_relative"] <= v["accuracy_tolerance"] == 1e-3
    rounds = v["mesh"]["refinements"]
    assert 1 <= rounds <= 2
    # the bound: a uniform mesh of 3 times the first one's intervals (6 per phase)
    # passes the certificate; the refinement ends below it
    uniform = planner.plan(many_via_points(chula2, 19, 120, mesh_rounds=0))
    assert uniform.success, uniform.message
    assert r.intervals < 120
    # and no worse than the uniform plan by more than the accuracy's share
    assert r.duration <= uniform.duration * (1 + 1e-2)
