"""The choice between ways around an obstacle, and obstacles left out of the NLP
(planner/collocation/avoidance.py, the ``left_out`` of CollocationSolve).

- the ways come quickest guess first, and a way whose guess needs clearly longer is not
  solved once one has;
- an obstacle far from every guess is left out of the NLP: the plan is the one without
  it, and its rows (recomputed here from the NLP that holds it) hold on the solution;
- an obstacle left out wrongly (in the way) is taken in, and the plan keeps the margin.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.geometry import Sphere
from planner.io import load_scenario

ROOT = Path(__file__).resolve().parents[1]
INTERVALS = 30  # as the benchmark: no mesh refinement, so the rows can be rebuilt here
BALL = Sphere((0.45, 0.25, 0.4), 0.06, name="ball")  # across the obstacle-free optimum
# behind the base and high above it: far from the motion (benchmarks/bench_obstacles.py)
FAR = (Sphere((-0.5, -0.5, 0.2), 0.05, name="far0"), Sphere((-0.4, -0.5, 0.25), 0.05,
                                                             name="far1"))
_PLANS: dict = {}


def ball_problem(*obstacles):
    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    options = dataclasses.replace(p.collocation, intervals=INTERVALS)
    return dataclasses.replace(p, collocation=options, obstacles=tuple(obstacles))


def planned(*obstacles):
    key = tuple(o.name for o in obstacles)
    if key not in _PLANS:
        p = ball_problem(*obstacles)
        _PLANS[key] = (p, planner.plan(p))
    return _PLANS[key]


def test_the_ways_come_quickest_guess_first_and_a_much_slower_one_is_not_solved():
    from planner.collocation.avoidance import GUESS_GAP, path_durations, ranked_guesses

    p = ball_problem(BALL)
    ways, blocked = ranked_guesses(p)
    assert blocked == "" and len(ways) >= 2
    estimates = [e for e, _ in ways]
    assert estimates == sorted(estimates)
    for estimate, motion in ways:  # no duration given: the guess is timed by its travels
        assert estimate == pytest.approx(float(np.sum(motion.phase_durations)), rel=1e-12)
    corners = np.array([[0, 0, 0, 0, 0], [0.5, -0.5, -0.1, 0.5, 0.2], [1.5, -1.0, -0.15, 1, 0.5]])
    slow = path_durations(p, [corners])
    assert slow.shape == (1,) and slow[0] > path_durations(p, [corners[[0, 2]]])[0] * 0.99
    assert estimates[1] > estimates[0] * (1.0 + GUESS_GAP)  # the ball's far side
    _, result = planned(BALL)
    assert result.success, result.message
    assert any("the others' travels needing more than" in n for n in result.notes)


def test_a_far_obstacle_is_left_out_and_its_rows_hold_on_the_plan():
    """The far spheres change nothing: the same plan as with the ball alone, and every
    row the far spheres would have in the NLP (computed from an NLP that holds them)
    meets its bound on the solution."""
    from planner.collocation.avoidance import far_obstacles, ranked_guesses
    from planner.collocation.bounds import PointFactors, numeric_nlp, uniform_fractions
    from planner.collocation.method import CollocationSolve
    from planner.collocation.nlp import build_nlp, structure_of
    from planner.collocation.nlp.clearance import UNIT
    from planner.geometry import model_geometry

    p, result = planned(BALL, *FAR)
    _, alone = planned(BALL)
    assert result.success and alone.success
    assert far_obstacles(p, [m for _, m in ranked_guesses(p)[0]]) == (1, 2)
    assert any("2 of 3 obstacles farther than" in n for n in result.notes)
    assert result.duration == pytest.approx(alone.duration, rel=1e-9)
    assert result.iterations == alone.iterations
    # the rows of an NLP with every obstacle, at the plan's own points (on its mesh)
    assert result.verification["mesh"]["refinements"] == 0
    built = build_nlp(structure_of(p))
    lay = built.layout
    solve = CollocationSolve(p, guess=result.trajectory)
    solve.build()
    x0 = solve_point(solve, result)
    num = numeric_nlp(p, built, factors=PointFactors.ones(lay, built.structure),
                      fractions=uniform_fractions(lay), phase_guess=np.ones(lay.P),
                      regularization=0.0)
    g = np.array(built.nlp.jac_g(x0, num.p)[0]).ravel()
    rows = lay.clearance_rows
    k = len(model_geometry(p.robot.model).moving)
    # the far spheres' columns; the interval rows are piece-major (4 pieces of 3 k)
    pieces = np.concatenate([np.arange(s * 3 * k + k, (s + 1) * 3 * k) for s in range(4)])
    far = {"node": np.s_[:, k:3 * k], "mid": np.s_[:, k:3 * k], "interval": np.s_[:, pieces]}
    for key in ("node", "mid", "interval"):
        r = rows[key]
        assert np.all(g[r] >= num.lbg[r] - 1e-6 / UNIT), key  # every row, to 1 um
        assert np.all(g[r][far[key]] >= num.lbg[r][far[key]]), key  # the far ones exactly


def solve_point(solve, result) -> np.ndarray:
    """The decision vector of ``result``'s collocation points on ``solve``'s NLP (the
    same mesh): its nodes and midpoints as the trajectory holds them."""
    from planner.collocation.guess import initial_point
    from planner.collocation.method import resampled_guess

    traj = result.trajectory
    motion = resampled_guess(traj, np.array([traj.duration]))
    lay = solve.built.layout
    return initial_point(lay, solve.built.kernels.scales, motion, solve.fractions)


def test_the_shortfall_of_an_obstacles_rows_is_that_of_its_rows_in_the_nlp():
    """obstacle_row_shortfall (an obstacle's rows evaluated outside the NLP) equals the
    largest deficit of that obstacle's rows in an NLP that holds it, at seeded random
    points, for a sphere and a capsule; 0 where they all hold."""
    from planner.collocation.bounds import PointFactors, numeric_nlp, uniform_fractions
    from planner.collocation.nlp import build_nlp, structure_of
    from planner.collocation.nlp.clearance import UNIT, obstacle_row_shortfall
    from planner.geometry import Capsule, model_geometry

    pillar = Capsule((0.5, 0.3, 0.0), (0.5, 0.3, 0.7), 0.03, name="pillar")
    p = dataclasses.replace(ball_problem(BALL, pillar), collocation=dataclasses.replace(
        ball_problem().collocation, intervals=5))
    built = build_nlp(structure_of(p))
    lay, scales = built.layout, built.kernels.scales
    model = p.robot.model
    k = len(model_geometry(model).moving)
    fractions = uniform_fractions(lay)
    rng = np.random.default_rng(5)
    extra = rng.uniform(0.0, 0.02, lay.N)
    factors = PointFactors.ones(lay, built.structure)
    factors.clearance[:] = extra
    num = numeric_nlp(p, built, factors=factors, fractions=fractions,
                      phase_guess=np.ones(lay.P), regularization=0.0)
    for trial in range(4):
        x = np.zeros(lay.nx)
        mid = 0.5 * (model.lower() + model.upper())
        spread = 0.3 * (model.upper() - model.lower()) * (trial + 1) / 4
        q = mid + rng.uniform(-1, 1, (2 * lay.N + 1, model.n)) * spread
        x[lay.node[:, :model.n]] = q[::2] / scales.q
        x[lay.mid[:, :model.n]] = q[1::2] / scales.q
        x[lay.node[:, model.n:2 * model.n]] = rng.normal(size=(lay.N + 1, model.n))
        x[lay.t_interval] = 0.5
        g = np.array(built.nlp.jac_g(x, num.p)[0]).ravel()
        deficit = (num.lbg - g) * UNIT
        for index, (obstacle, col) in enumerate(((BALL, 0), (pillar, 1))):
            # columns: spheres then capsules (KINDS order), each obstacle's k shapes
            node = lay.clearance_rows["node"][:, col * k:(col + 1) * k]
            mids = lay.clearance_rows["mid"][:, col * k:(col + 1) * k]
            table = lay.clearance_rows["interval"]
            # the sphere's interval kernel has 4 pieces, the capsule's 2, then the self pairs
            inter = table[:, :4 * k] if index == 0 else table[:, 4 * k:6 * k]
            want = max(0.0, *(float(deficit[r].max()) for r in (node, mids, inter)))
            got = obstacle_row_shortfall(built, x, fractions, obstacle, p.clearance, extra)
            assert got == pytest.approx(want, abs=1e-9), (trial, obstacle.name)


def test_an_obstacle_left_out_wrongly_is_taken_in(monkeypatch):
    """With the ball itself left out (as if far from the guess), its rows fail on the
    first solution: it is taken into the NLP, and the plan is the one with it there,
    keeping the margin at 1 kHz."""
    from planner.collocation import avoidance
    from planner.geometry import Clearances, model_link_shapes

    monkeypatch.setattr(avoidance, "far_obstacles", lambda problem, motions: (0,))
    p = ball_problem(BALL, FAR[0])
    result = planner.plan(p)
    assert result.success, result.message
    assert any("taken into the NLP" in n for n in result.notes)
    _, alone = planned(BALL)
    assert result.duration == pytest.approx(alone.duration, rel=5e-4)
    exact = Clearances(p.robot, p.obstacles, model_link_shapes(p.robot.model),
                       self_collision=False, smoothing=0.0)
    t = np.append(np.arange(0.0, result.duration, 1e-3), result.duration)
    assert exact.batch(result.trajectory.q_poly(t)).min() >= p.clearance - 1e-4
