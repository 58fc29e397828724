"""Clearance rows screened out of the NLP (planner/collocation/nlp/clearance.py:
``screened_rows``; the ``screen`` of CollocationSolve).

- a row's value outside the NLP (``clearance_row_values``) is its value in the NLP's g;
- a screened NLP is the full one without the rows left out: the same g, Jacobian and
  Hessian on the rows it holds;
- by rows, exactly the rows far from active are left out; by pairs, whole columns;
- the shortfall of the rows left out finds every one that a penetrating point violates;
- a plan with screening is the plan without it (duration to 1e-6, the margin at 1 kHz);
- a row left out wrongly (active at the optimum) is taken in, and the plan is the same.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.geometry import Capsule, Clearances, Sphere, model_link_shapes
from planner.io import load_scenario

ROOT = Path(__file__).resolve().parents[1]
BALL = Sphere((0.45, 0.25, 0.4), 0.06, name="ball")  # across the obstacle-free optimum
PILLAR = Capsule((0.5, 0.3, 0.0), (0.5, 0.3, 0.7), 0.03, name="pillar")
_PLANS: dict = {}


def ball_problem(intervals: int = 30, *obstacles):
    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    options = dataclasses.replace(p.collocation, intervals=intervals)
    return dataclasses.replace(p, collocation=options, obstacles=obstacles or (BALL,))


def small_nlp():
    """A 5-interval NLP with a sphere and a capsule (and the self pairs), its numbers and
    seeded random points of it (joint positions spread over part of their ranges, some
    through the obstacles)."""
    from planner.collocation.bounds import PointFactors, numeric_nlp, uniform_fractions
    from planner.collocation.nlp import build_nlp, structure_of

    p = ball_problem(5, BALL, PILLAR)
    built = build_nlp(structure_of(p))
    lay, scales = built.layout, built.kernels.scales
    model = p.robot.model
    num = numeric_nlp(p, built, factors=PointFactors.ones(lay, built.structure),
                      fractions=uniform_fractions(lay), phase_guess=np.ones(lay.P),
                      regularization=0.0)
    rng = np.random.default_rng(11)
    points = []
    for trial in range(3):
        x = np.zeros(lay.nx)
        mid = 0.5 * (model.lower() + model.upper())
        spread = 0.3 * (model.upper() - model.lower()) * (trial + 1) / 3
        q = mid + rng.uniform(-1, 1, (2 * lay.N + 1, model.n)) * spread
        x[lay.node[:, :model.n]] = q[::2] / scales.q
        x[lay.mid[:, :model.n]] = q[1::2] / scales.q
        x[lay.node[:, model.n:2 * model.n]] = rng.normal(size=(lay.N + 1, model.n))
        x[lay.t_interval] = 0.5
        points.append(x)
    return p, built, num, points


def clearance_rows(lay) -> np.ndarray:
    return np.sort(np.concatenate([r.ravel() for r in lay.clearance_rows.values()]))


def test_a_rows_value_outside_the_nlp_is_its_value_in_g():
    from planner.collocation.nlp.clearance import clearance_row_values

    _, built, num, points = small_nlp()
    rows = clearance_rows(built.layout)
    others = np.setdiff1d(np.arange(built.layout.ng), rows)
    for x in points:
        g = np.array(built.nlp.jac_g(x, num.p)[0]).ravel()
        values = clearance_row_values(built.laid, x, num.p)
        assert np.allclose(values[rows], g[rows], rtol=0, atol=1e-12)
        assert np.all(np.isnan(values[others]))
        some = rows[::7]  # only the copies holding these are evaluated
        part = clearance_row_values(built.laid, x, num.p, some)
        assert np.allclose(part[some], g[some], rtol=0, atol=1e-12)
        assert np.isnan(part).sum() > len(others)


def test_a_screened_nlp_is_the_full_one_without_the_rows_left_out():
    """g, the Jacobian and the Lagrangian's Hessian of a screened NLP are the full
    NLP's on the rows it holds (the Hessian with the left-out rows' multipliers 0); a
    copy whose every row is left out is not evaluated."""
    from planner.collocation.nlp import build_nlp
    from planner.collocation.nlp.clearance import screened_rows

    _, built, num, points = small_nlp()
    x = points[0]
    left = screened_rows(built.laid, x, num.p, num.lbg, "rows", slack=0.05)
    assert 0 < len(left) < len(clearance_rows(built.layout))
    screened = build_nlp(built.structure, left)
    assert screened is build_nlp(built.structure, left)  # built once
    assert screened.laid is built.laid  # from the same blocks and kernels
    kept = np.setdiff1d(np.arange(built.layout.ng), left)
    assert np.array_equal(screened.rows, kept) and screened.nlp.ng == len(kept)
    rng = np.random.default_rng(3)
    for point in points:
        g, J = built.nlp.jac_g(point, num.p)
        gs, Js = screened.nlp.jac_g(point, num.p)
        assert np.allclose(np.array(gs).ravel(), np.array(g).ravel()[kept], atol=1e-12)
        assert np.allclose(np.array(Js), np.array(J)[kept], atol=1e-12)
        lam = rng.normal(size=built.layout.ng)
        lam[list(left)] = 0.0
        H = np.array(built.nlp.hess_lag(point, num.p, 1.0, lam))
        Hs = np.array(screened.nlp.hess_lag(point, num.p, 1.0, screened.nlp_rows(lam)))
        assert np.allclose(Hs, H, atol=1e-10)
    fewer = {b.name: b.count for b in without(built, left)}
    every = {b.name: b.count for b in built.laid.blocks}
    assert any(fewer.get(name, 0) < count for name, count in every.items())


def without(built, left):
    from planner.collocation.nlp.transcription import without_rows

    kept = np.setdiff1d(np.arange(built.layout.ng), left)
    return without_rows(built.laid.blocks, kept, built.layout.ng)


def test_by_rows_the_far_rows_are_left_out_and_by_pairs_whole_columns():
    from planner.collocation.nlp.clearance import UNIT, clearance_row_values, screened_rows

    _, built, num, points = small_nlp()
    lay = built.layout
    rows = clearance_rows(lay)
    x = points[1]
    margin = (clearance_row_values(built.laid, x, num.p) - num.lbg) * UNIT
    for slack in (0.0, 0.1):
        left = np.array(screened_rows(built.laid, x, num.p, num.lbg, "rows", slack=slack))
        assert np.array_equal(left, rows[margin[rows] > slack])
        by_pairs = set(screened_rows(built.laid, x, num.p, num.lbg, "pairs", slack=slack))
        assert by_pairs <= set(left.tolist())
        table = lay.clearance_rows
        for j in range(table["node"].shape[1]):
            column = np.concatenate([table["node"][:, j], table["mid"][:, j],
                                     table["interval"][:, lay.clearance_pairs == j].ravel()])
            out = {int(r) in by_pairs for r in column}
            assert len(out) == 1  # a column is left out whole or not at all
            assert out.pop() == bool(np.all(margin[column] > slack))
    with pytest.raises(ValueError, match="screening by"):
        screened_rows(built.laid, x, num.p, num.lbg, "columns")


def test_the_rows_left_out_that_a_penetrating_point_violates_are_found():
    """With every clearance row left out, the shortfall of a point through the obstacles
    is exactly the set of rows the full NLP violates there."""
    from planner.collocation.nlp import build_nlp
    from planner.collocation.nlp.clearance import clearance_row_values, left_row_shortfall

    _, built, num, points = small_nlp()
    left = tuple(int(r) for r in clearance_rows(built.layout))
    screened = build_nlp(built.structure, left)
    found = 0
    for x in points:
        g = np.array(built.nlp.jac_g(x, num.p)[0]).ravel()
        violated = np.flatnonzero(g < num.lbg)
        violated = violated[np.isin(violated, left)]
        values = clearance_row_values(built.laid, x, num.p, np.array(left))
        short = left_row_shortfall(screened, values, num.lbg)
        assert np.array_equal(np.sort(short), violated)
        found += len(violated)
    assert found > 0  # some of the points do penetrate
    assert not len(left_row_shortfall(built, g, num.lbg))  # nothing left out


def exact_clearance(p, result) -> float:
    exact = Clearances(p.robot, p.obstacles, model_link_shapes(p.robot.model),
                       self_collision=False, smoothing=0.0)
    t = np.append(np.arange(0.0, result.duration, 1e-3), result.duration)
    return float(exact.batch(result.trajectory.q_poly(t)).min())


def planned(label: str, monkeypatch, patch=None):
    """The ball's plan by the two solves (the points only, then in full from that
    solution), each screened by ``by``: the ball has one way to solve, which is solved in
    full from its guess unless that fails, so the tests of the second solve's screening
    by rows make it fail (:func:`two_solves`)."""
    if label not in _PLANS:
        two_solves(monkeypatch)
        if patch is not None:
            patch(monkeypatch)
        p = ball_problem()
        _PLANS[label] = (p, planner.plan(p))
        monkeypatch.undo()
    return _PLANS[label]


def two_solves(monkeypatch):
    """The solve in full from the guess fails at once: the two solves follow."""
    from planner.collocation import avoidance
    from planner.result import PlanResult, Status

    def fails(problem, progress, motion, far, ways):
        return PlanResult(success=False, status=Status.SOLVER_FAILED, message="made to fail",
                          problem=problem, method="collocation")

    monkeypatch.setattr(avoidance, "_solve_in_full", fails)


def unscreened(monkeypatch):
    from planner.collocation import avoidance

    monkeypatch.setattr(avoidance, "screened", lambda method, by: {})


def test_a_screened_plan_is_the_plan_without_screening(monkeypatch):
    """The ball's plan with the far rows screened out of both solves is the plan with
    every row in the NLP: the same duration to 1e-6, the same smallest clearance at 1 kHz
    (the margin kept); the screened NLPs hold fewer rows."""
    from planner.collocation import method

    sizes = []
    build = method.build_nlp

    def spy(structure, left=()):
        built = build(structure, left)
        sizes.append((len(left), built.nlp.ng))
        return built

    p, screened = planned("screened", monkeypatch,
                          lambda m: m.setattr(method, "build_nlp", spy))
    _, full = planned("full", monkeypatch, unscreened)
    assert screened.success and full.success
    assert len(sizes) >= 2 and all(left > 0 for left, _ in sizes)
    assert screened.duration == pytest.approx(full.duration, rel=1e-6)
    assert exact_clearance(p, screened) == pytest.approx(exact_clearance(p, full), abs=1e-5)
    assert exact_clearance(p, screened) >= p.clearance - 1e-4


def test_a_row_left_out_wrongly_is_taken_in(monkeypatch):
    """With every row between points also left out of the full solve (the ones active at
    the optimum among them), the rows the solution violates are taken in and the problem
    solved again from it: the plan is the one without screening, keeping the margin."""
    from planner.collocation import method
    from planner.collocation.nlp import clearance

    def wrongly(laid, x, p, lbg, by):
        left = clearance.screened_rows(laid, x, p, lbg, by)
        if by == "rows":
            every = laid.layout.clearance_rows["interval"].ravel().tolist()
            left = tuple(sorted(set(left) | set(every)))
        return left

    two_solves(monkeypatch)
    monkeypatch.setattr(method, "screened_rows", wrongly)
    p = ball_problem()
    result = planner.plan(p)
    monkeypatch.undo()
    assert result.success, result.message
    assert any("fell short on a solution" in n for n in result.notes), result.notes
    _, full = planned("full", monkeypatch, unscreened)
    assert result.duration == pytest.approx(full.duration, rel=1e-6)
    assert exact_clearance(p, result) >= p.clearance - 1e-4


def test_a_failed_screened_solve_is_solved_again_with_every_row(monkeypatch):
    """A screened full solve that fails (made to here: its first solve reports an
    iteration limit) is solved again from its guess with every row in the NLP: the plan
    is the one without screening (to 1e-7: IPOPT takes another path to it)."""
    from planner.collocation import method

    solve = method.CollocationSolve._solve
    failed = []

    def failing(self, x0, warm, near=None):
        att = solve(self, x0, warm, near)
        if self.screen == "rows" and self.built.left and not failed:
            failed.append(len(self.built.left))
            return dataclasses.replace(att, status="Maximum_Iterations_Exceeded",
                                       success=False)
        return att

    two_solves(monkeypatch)
    monkeypatch.setattr(method.CollocationSolve, "_solve", failing)
    p = ball_problem()
    result = planner.plan(p)
    monkeypatch.undo()
    assert failed and result.success, result.message
    assert any("solved again from the guess with every row in" in n for n in result.notes)
    _, full = planned("full", monkeypatch, unscreened)
    assert result.duration == pytest.approx(full.duration, rel=1e-7)
    assert exact_clearance(p, result) >= p.clearance - 1e-4


def test_one_way_is_solved_in_full_from_its_guess_and_a_failure_falls_back(monkeypatch):
    """The ball has one way within the guesses' gap: it is solved in full from its guess
    (the link pairs far from active screened out), to the optimum of the two solves
    within IPOPT's tolerance, keeping the margin. When that solve fails, the two solves
    follow and the iterations count all three."""
    from planner.collocation import avoidance

    p = ball_problem()
    direct = planner.plan(p)
    assert direct.success, direct.message
    assert any("the quickest solved in full from its guess" in n for n in direct.notes)
    assert not any("points only" in n for n in direct.notes)
    assert exact_clearance(p, direct) >= p.clearance - 1e-4
    _, two = planned("screened", monkeypatch)
    assert any("solved first with the clearance at the points only" in n
               for n in two.notes)
    assert direct.duration == pytest.approx(two.duration, rel=1e-5)

    real = avoidance._solve_in_full
    spent = []

    def failing(*args):
        out = real(*args)
        spent.append(out.iterations)
        out.success = False
        return out

    monkeypatch.setattr(avoidance, "_solve_in_full", failing)
    fallback = planner.plan(p)
    monkeypatch.undo()
    assert fallback.success and spent and spent[0] > 0
    assert any("the solve in full from the guess failed" in n for n in fallback.notes)
    assert fallback.duration == pytest.approx(two.duration, rel=1e-9)
    assert fallback.iterations == spent[0] + two.iterations
