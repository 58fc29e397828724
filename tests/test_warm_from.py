"""``planner.plan(problem, warm_from=previous)``: a nearby problem (a replanning loop's
moved goal) starts from the previous plan's solution and multipliers.

The reference is always the cold solve of the same moved problem, with no memory: the
warm plan must reach its optimum (within 0.01 %), pass the same certificate, end at the
moved goal, and take fewer IPOPT iterations; an end it cannot use is said in its notes
and changes nothing.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import planner
from planner import caches

ROOT = Path(__file__).resolve().parents[1]
MEMORY = "collocation.solutions"
NEARBY = "start: the solution of the nearby problem"


@pytest.fixture(scope="module")
def problem():
    p = planner.load_scenario(ROOT / "scenarios" / "reference.yaml")
    return dataclasses.replace(p, collocation=dataclasses.replace(p.collocation, intervals=30))


def moved(problem, dq0: float):
    goal = np.array(problem.goal.positions, float)
    goal[0] += dq0
    return dataclasses.replace(problem, goal=dataclasses.replace(problem.goal,
                                                                 positions=tuple(goal)))


def test_a_moved_goal_starts_from_the_previous_plan_and_reaches_the_cold_optimum(problem):
    caches.clear(MEMORY)
    first = planner.plan(problem)
    assert first.success, first.message
    assert first.solver_end is not None
    target = moved(problem, 0.01)
    caches.clear(MEMORY)
    cold = planner.plan(target)
    assert cold.success, cold.message
    caches.clear(MEMORY)  # no memory of the moved problem: the start is warm_from's
    warm = planner.plan(target, warm_from=first)
    assert warm.success, warm.message
    assert any(n.startswith(NEARBY) for n in warm.notes), warm.notes
    assert warm.verification["passed"]
    assert warm.duration == pytest.approx(cold.duration, rel=1e-4)
    assert warm.duration != pytest.approx(first.duration, rel=1e-3)  # another problem
    assert np.allclose(warm.trajectory.evaluate(warm.duration).q, target.goal.positions,
                       atol=1e-9)
    assert warm.iterations < cold.iterations
    # its own end, for the next step of the loop
    assert warm.solver_end is not None and warm.solver_end is not first.solver_end


def test_the_same_problem_given_as_warm_from_is_the_remembered_start(problem):
    caches.clear(MEMORY)
    first = planner.plan(problem)
    again = planner.plan(problem, warm_from=first)  # the memory serves it first
    assert again.success
    assert any("same problem" in n for n in again.notes)
    assert not any(n.startswith(NEARBY) for n in again.notes)


def test_an_end_of_another_structure_is_not_used(problem):
    caches.clear(MEMORY)
    other = planner.plan(dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, intervals=20)))
    assert other.success
    target = moved(problem, 0.01)
    caches.clear(MEMORY)
    cold = planner.plan(target)
    caches.clear(MEMORY)
    result = planner.plan(target, warm_from=other)
    assert any("another NLP structure" in n for n in result.notes), result.notes
    assert not any(n.startswith(NEARBY) for n in result.notes)
    assert result.iterations == cold.iterations
    assert result.duration == pytest.approx(cold.duration, rel=1e-12)


def test_a_result_without_a_solver_end_is_said_and_ignored(problem):
    caches.clear(MEMORY)
    retimed = planner.plan(ROOT / "scenarios" / "retime.yaml")
    assert retimed.success and retimed.solver_end is None
    result = planner.plan(problem, warm_from=retimed)
    assert result.success
    assert any("holds no solver end" in n for n in result.notes), result.notes
    # and a retiming given a collocation result says it does not use it
    again = planner.plan(ROOT / "scenarios" / "retime.yaml", warm_from=result)
    assert any("not used by method retime" in n for n in again.notes), again.notes
    assert again.duration == pytest.approx(retimed.duration, rel=1e-12)


def test_warm_from_must_be_a_result(problem):
    with pytest.raises(TypeError, match="warm_from: expected a PlanResult"):
        planner.plan(problem, warm_from={"x": [0.0]})


def test_fatrop_says_it_does_not_use_warm_from(problem):
    caches.clear(MEMORY)
    first = planner.plan(problem)
    stage = dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, solver="fatrop", scheme="trapezoidal"))
    result = planner.plan(stage, warm_from=first)
    assert result.success, result.message
    assert any("not used by FATROP" in n for n in result.notes), result.notes
    assert result.solver_end is None
