"""Obstacle avoidance end to end, against independent references.

- planned trajectories' clearance recomputed at 1 kHz: link capsules placed by a numpy
  product of the DH matrices written here, distances by coal (boxes, spheres, capsules)
  or the closed form of a segment above a plane (half-spaces);
- every shipped scenario with obstacles needs them: its obstacle-free plan collides;
- constraints at the collocation points alone let a link cut through a thin obstacle
  between points on a coarse mesh; the planner with its bound between points does not;
- the retiming refuses a colliding path; a start in collision is an input error.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import coal
import numpy as np
import pytest

import planner
from planner.errors import InputError
from planner.geometry import Capsule, HalfSpace, Sphere, model_link_shapes
from planner.io import load_scenario
from planner.problem import Problem
from planner.result import Status
from tests.dh_reference import link_frames_numpy
from tests.geometry_reference import coal_geometry

ROOT = Path(__file__).resolve().parents[1]
AVOIDING = ["fixture", "puma_wall"]  # shipped scenarios that need avoidance
# the pillar (benchmarks/scenarios/pillar.yaml) is planned in bench_obstacles (9 to 18 s a
# plan, and every shipped scenario is planned by several tests): here only its path search
PILLAR = ROOT / "benchmarks" / "scenarios" / "pillar.yaml"
INTERVALS = 24
_PLANS: dict = {}


def link_frames(model, q: np.ndarray) -> list[np.ndarray]:
    """The chain's link frames base_T_i for i = 0..n, from the DH table (independent of
    planner.dynamics)."""
    return link_frames_numpy(model.dh, q)


def link_capsules(model, shapes, q) -> list[tuple[Capsule, int]]:
    """Each moving link shape as a base-frame Capsule, with its link index."""
    frames = link_frames(model, q)
    out = []
    for s in shapes:
        ends = []
        for p, slide in ((s.a, s.a_slide), (s.b, s.b_slide)):
            p = np.array(p, float)
            if slide is not None:
                p = p + q[slide.joint] * np.asarray(slide.direction, float)
            ends.append((frames[s.frame] @ np.append(p, 1.0))[:3])
        out.append((Capsule(ends[0], ends[1], s.radius), s.link))
    return out


def reference_distance(capsule: Capsule, obstacle) -> float:
    if isinstance(obstacle, HalfSpace):
        n, p = np.asarray(obstacle.normal), np.asarray(obstacle.point)
        return min(n @ (np.asarray(capsule.a) - p), n @ (np.asarray(capsule.b) - p)) \
            - capsule.radius
    g1, t1 = coal_geometry(capsule)
    g2, t2 = coal_geometry(obstacle)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    coal.distance(g1, t1, g2, t2, req, res)
    return float(res.min_distance)


def obstacle_clearance_1khz(problem: Problem, traj) -> float:
    """The smallest link-obstacle clearance of ``traj`` sampled every millisecond."""
    model = problem.robot.model
    shapes = [s for s in model_link_shapes(model) if s.link > 0]  # the post never moves
    t = np.append(np.arange(0.0, traj.duration, 1e-3), traj.duration)
    Q = traj.q_poly(t)
    best = np.inf
    for q in Q:
        for capsule, _ in link_capsules(model, shapes, q):
            for ob in problem.obstacles:
                best = min(best, reference_distance(capsule, ob))
    return best


def scenario(name: str, **changes) -> Problem:
    p = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    options = dataclasses.replace(p.collocation, intervals=INTERVALS)
    return dataclasses.replace(p, collocation=options, **changes)


def plan_once(name: str, free: bool = False):
    key = (name, free)
    if key not in _PLANS:
        p = scenario(name)
        if free:
            p = dataclasses.replace(p, obstacles=())
        _PLANS[key] = (p, planner.plan(p))
    return _PLANS[key]


@pytest.mark.parametrize("name", AVOIDING)
def test_planned_clearance_holds_at_1khz_against_coal(name):
    problem, result = plan_once(name)
    assert result.success, result.message
    c = obstacle_clearance_1khz(problem, result.trajectory)
    assert c >= problem.clearance - 1e-4, c
    assert result.verification["worst_usage"]["clearance"] <= 1.001


@pytest.mark.parametrize("name", AVOIDING)
def test_the_obstacle_free_plan_collides(name):
    problem, _ = plan_once(name)
    free_problem, free = plan_once(name, free=True)
    assert free.success, free.message
    assert obstacle_clearance_1khz(problem, free.trajectory) < 0.0


PIN_INTERVALS = 10  # a coarse mesh: the links move about 0.1 m between points


def _pin_problem(between: bool) -> Problem:
    """A thin obstacle (a 1 cm pin) in the way of link 2 on the reference motion."""
    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    options = dataclasses.replace(p.collocation, intervals=PIN_INTERVALS,
                                  clearance_between_points=between)
    return dataclasses.replace(p, collocation=options,
                               obstacles=(Sphere((0.42, 0.25, 0.4), 0.01, name="pin"),))


def test_constraints_at_the_points_alone_cut_through_a_thin_obstacle():
    """With the bound between points off (and no check), the solution keeps the margin
    at every collocation point while a link passes through the pin between two of them."""
    from planner.collocation.method import CollocationSolve
    from planner.collocation.solution import to_trajectory
    from planner.geometry import problem_clearances

    points_only = _pin_problem(between=False)
    solve = CollocationSolve(points_only)  # the straight guess, through the pin
    solve.build()
    att = solve.attempt()
    assert att.success, att.status
    clear = problem_clearances(points_only)
    points = np.vstack([att.solution.q, att.solution.q_mid])
    assert clear.batch(points).min() >= points_only.clearance - 1e-6
    traj = to_trajectory(points_only.robot, solve.built.kernels.scheme, att.solution)
    assert obstacle_clearance_1khz(points_only, traj) < 0.0  # through the pin


def test_the_planner_keeps_the_margin_around_a_thin_obstacle():
    """The planner, with its bound between points, keeps the margin everywhere around the
    pin that constraints at the points alone cut through (the test above)."""
    guarded = _pin_problem(between=True)
    result = planner.plan(guarded)
    assert result.success, result.message
    assert obstacle_clearance_1khz(guarded, result.trajectory) >= guarded.clearance - 1e-4


def test_retime_refuses_a_colliding_path():
    p = load_scenario(ROOT / "scenarios" / "retime.yaml")
    ball = Sphere(np.array(p.robot.fk(0.5 * (p.start.positions + p.goal.positions))[:3, 3]),
                  0.05, name="ball")
    result = planner.plan(dataclasses.replace(p, obstacles=(ball,), path=()))
    assert not result.success and result.status == Status.INFEASIBLE
    assert "the path collides" in result.message and "obstacle 'ball'" in result.message
    assert "s = " in result.message and "joint positions" in result.message


def test_retime_certifies_the_path_between_its_samples(monkeypatch):
    """With two samples per waypoint segment, a small ball at a point of the path that
    no sample hits is missed by the samples; the certified bound between them is not
    met there, its halving finds the collision, and the path is refused. A ball well
    clear of the path passes the same certification."""
    import planner.retime.clearance as rc
    from planner.retime.path import build_path

    p = load_scenario(ROOT / "scenarios" / "retime.yaml")
    wp = np.vstack([p.start.positions, *p.path, p.goal.positions])
    path, _ = build_path(wp, p.limits, p.robot.joint_names)
    monkeypatch.setattr(rc, "PER_SEGMENT", 2)
    s_hit = 0.5 * (path.knots[1] + path.knots[2]) + 0.13 * (path.knots[2] - path.knots[1])
    tip = np.array(p.robot.fk(path(np.array([s_hit]))[0])[:3, 3])
    ball = Sphere(tip, 0.01, name="ball")
    grid = np.unique(np.concatenate([np.linspace(a, b, 3) for a, b in
                                     zip(path.knots[:-1], path.knots[1:], strict=True)]))
    clear = dataclasses.replace(p, obstacles=(ball,))
    from planner.geometry import problem_clearances

    assert problem_clearances(clear).batch(path(grid)).min() >= p.clearance  # missed
    message = rc.path_clearance_failure(clear, path)
    assert message.startswith("the path collides") and "obstacle 'ball'" in message
    far = dataclasses.replace(p, obstacles=(Sphere((-0.6, -0.6, 1.2), 0.05, name="far"),))
    assert rc.path_clearance_failure(far, path) == ""


def test_a_start_in_collision_is_an_input_error(tmp_path):
    body = (f"robot: {ROOT / 'models' / 'chula2.yaml'}\n"
            "start: {positions: [0, 0, 0, 0, 0]}\n"
            "goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}\n"
            "obstacles:\n  - {center: [0.55, 0.0, 0.4], radius: 0.05, name: ball}\n")
    path = tmp_path / "s.yaml"
    path.write_text(body)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    msg = info.value.message
    assert "s.yaml:2:" in msg and "start.positions" in msg
    assert "in collision" in msg and "obstacle 'ball'" in msg and "link" in msg


def test_model_file_collision_shapes_and_pairs(tmp_path):
    text = (ROOT / "models" / "chula2.yaml").read_text()
    text = text.replace("joints:\n", "collision: {radius: 0.05, base_radius: 0.08, "
                        "allowed_pairs: [[1, 3]]}\njoints:\n", 1)
    text = text.replace("    link: {mass: 0.4,", "    collision: {shapes: [{center: [0, 0, 0], "
                        "radius: 0.06, name: gripper}]}\n    link: {mass: 0.4,", 1)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    from planner.io.model_file import load_model

    model = load_model(path)
    shapes = model_link_shapes(model)
    by_name = {s.name: s for s in shapes}
    assert by_name["link 0 post"].radius == 0.08 and by_name["link 1 a"].radius == 0.05
    assert "gripper" in by_name and by_name["gripper"].link == 5
    assert "link 5 a" not in by_name  # replaced by the given shape
    assert model.collision.allowed_pairs == ((1, 3),)
    bad = text.replace("allowed_pairs: [[1, 3]]", "allowed_pairs: [[1, 9]]")
    path.write_text(bad)
    with pytest.raises(InputError, match="allowed_pairs"):
        load_model(path)


def test_files_report_and_animation_carry_the_clearance(tmp_path):
    import json

    from meshcat.commands import SetObject

    from planner.export import write_outputs
    from planner.viz.animation import build_animation

    problem, result = plan_once("fixture")
    write_outputs(result, tmp_path, animation=False)
    meta = json.loads((tmp_path / "trajectory.json").read_text())["meta"]
    clearance = meta["clearance"]
    assert clearance["margin"] == problem.clearance
    assert clearance["minimum"] >= problem.clearance - 1e-4
    (line,) = [c for c in clearance["closest"] if c["obstacle"] == "obstacle 'fixture'"]
    # the closest approach agrees with coal at that instant (within the smoothing gap)
    q = result.trajectory.q_poly(line["time"])
    shapes = [s for s in model_link_shapes(problem.robot.model) if s.link > 0]
    ref = min(reference_distance(c, problem.obstacles[0])
              for c, _ in link_capsules(problem.robot.model, shapes, q))
    assert ref - 4e-4 <= line["clearance"] <= ref + 1e-9
    assert meta["obstacles"][0]["name"] == "fixture" and "size" in meta["obstacles"][0]
    text = (tmp_path / "report.txt").read_text()
    assert "obstacle 'fixture': link" in text and " mm at " in text
    scene = build_animation(problem.robot, result.trajectory, problem)
    paths = [c.path.lower() for c in scene.commands if isinstance(c, SetObject)]
    assert any("obstacle_1" in p for p in paths)
    assert sum("collision_" in p for p in paths) >= len(model_link_shapes(problem.robot.model))


def test_no_collision_free_path_found_is_exit_3_naming_the_blocking_pair(monkeypatch, tmp_path):
    """With a search budget too small to find a way around, the plan fails as infeasible
    and says which link the obstacle blocks; the CLI exits 3."""
    from planner.cli import main
    from planner.collocation import avoidance

    monkeypatch.setattr(avoidance, "MAX_ITERATIONS", 1)
    result = planner.plan(planner.load_scenario(PILLAR))
    assert not result.success and result.status == Status.INFEASIBLE
    assert "no collision-free path found to the goal" in result.message
    assert "vs obstacle 'pillar' blocks the way" in result.message
    assert main(["plan", str(PILLAR), "--out",
                 str(tmp_path / "out"), "--quiet"]) == 3
    assert not (tmp_path / "out" / "trajectory.csv").exists()


def test_the_nlp_clearance_rows_agree_with_coal_for_every_obstacle_kind():
    """The NLP takes the obstacles as parameters, one kernel per kind: its clearance rows
    at every node, for a sphere, a capsule, a rotated box and a half-space (and the self
    pairs), are the coal distances of the DH capsules (numpy frames), lowered by at most
    the smoothing gap; moving an obstacle keeps the built NLP."""
    from planner.collocation.bounds import PointFactors, numeric_nlp, uniform_fractions
    from planner.collocation.nlp import build_nlp, structure_of
    from planner.collocation.nlp.clearance import KINDS, UNIT
    from planner.geometry import (
        Box,
        model_geometry,
        obstacle_kind,
        smoothing_gap,
    )

    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    obstacles = (HalfSpace((0.0, 0.0, -0.7), (0.1, 0.0, 1.0), name="floor"),
                 Sphere((0.4, 0.3, 0.3), 0.05, name="ball"),
                 Box.from_rpy((0.3, -0.4, 0.2), (0.1, 0.2, 0.3), (0.3, -0.2, 0.5), name="box"),
                 Capsule((0.5, 0.0, 0.0), (0.5, 0.1, 0.6), 0.03, name="pillar"),
                 Sphere((-0.3, 0.2, 0.5), 0.08, name="ball2"))
    p = dataclasses.replace(p, collocation=dataclasses.replace(p.collocation, intervals=6),
                            obstacles=obstacles)
    built = build_nlp(structure_of(p))
    lay, scales = built.layout, built.kernels.scales
    rng = np.random.default_rng(3)
    model = p.robot.model
    Q = model.lower() + rng.uniform(size=(lay.N + 1, model.n)) * (model.upper() - model.lower())
    x = np.zeros(lay.nx)
    x[lay.node[:, :model.n]] = Q / scales.q
    x[lay.t_interval] = 1.0
    num = numeric_nlp(p, built, factors=PointFactors.ones(lay), fractions=uniform_fractions(lay),
                      phase_guess=np.ones(lay.P), regularization=0.0)
    g = np.array(built.nlp.jac_g(x, num.p)[0]).ravel()
    got = g[lay.clearance_rows["node"]] * UNIT  # (N+1, m)
    geo = model_geometry(model)
    shapes = model_link_shapes(model)
    order = [o for kind in KINDS for o in obstacles if obstacle_kind(o) == kind]
    for i, q in enumerate(Q):
        caps = [c for c, _ in link_capsules(model, shapes, q)]
        want = [reference_distance(caps[k], o) for o in order for k in geo.moving]
        want += [reference_distance(caps[k], caps[m]) for k, m in geo.self_pairs]
        gaps = [smoothing_gap(obstacle_kind(o), geo.smoothing) for o in order
                for _ in geo.moving]
        gaps += [smoothing_gap("capsule", geo.smoothing)] * len(geo.self_pairs)
        assert got[i].shape == (len(want),)
        assert np.all(got[i] <= np.array(want) + 1e-9), (got[i], want)
        assert np.all(got[i] >= np.array(want) - np.array(gaps) - 1e-9), (got[i], want)
    moved = dataclasses.replace(p, obstacles=(obstacles[0], Sphere((0.1, 0.5, 0.2), 0.02),
                                              *obstacles[2:]))
    assert build_nlp(structure_of(moved)) is built


@pytest.mark.parametrize("kind", ["sphere", "capsule"])
def test_the_interval_rows_bound_the_clearance_on_every_piece(kind):
    """The NLP's interval kernel (the bound between points) is at most the smallest
    clearance sampled along the scheme's own interpolant on each piece of the interval,
    on seeded random Hermite–Simpson intervals that satisfy the scheme's equations."""
    from planner.collocation.nlp.clearance import UNIT, clearance_kernels
    from planner.collocation.nlp.kernels import build_kernels
    from planner.collocation.schemes.hermite_simpson import HermiteSimpson
    from planner.geometry import model_geometry, obstacle_parameters

    model = load_scenario(ROOT / "scenarios" / "reference.yaml").robot.model
    scales = build_kernels(model, "hermite_simpson").scales
    _, interval = clearance_kernels(model, "hermite_simpson", kind)
    geo = model_geometry(model)
    distance = geo.obstacle_function(kind)
    obstacle = (Sphere((0.45, 0.2, 0.35), 0.05) if kind == "sphere"
                else Capsule((0.5, 0.3, 0.0), (0.5, 0.3, 0.7), 0.03))
    par = obstacle_parameters(obstacle)
    scheme, n, k = HermiteSimpson(), model.n, len(geo.moving)
    rng = np.random.default_rng(11)
    gaps = []
    for _ in range(20):
        h = rng.uniform(0.02, 0.2)
        q0 = model.lower() + rng.uniform(size=n) * (model.upper() - model.lower())
        v0 = rng.normal(scale=1.0, size=n)
        a0, am, a1 = (rng.normal(scale=10.0, size=n) for _ in range(3))
        acc = scheme.acceleration_coefficients(a0, am, a1, h)

        def state(t, q0=q0, v0=v0, acc=acc):
            q = q0 + v0 * t + sum(c * t ** (j + 2) / ((j + 1) * (j + 2))
                                  for j, c in enumerate(acc))
            v = v0 + sum(c * t ** (j + 1) / (j + 1) for j, c in enumerate(acc))
            return q, v

        (qm, vm), (q1, v1) = state(h / 2), state(h)
        z = [np.concatenate([q / scales.q, v / scales.qd, a / scales.qdd])
             for q, v, a in ((q0, v0, a0), (qm, vm, am), (q1, v1, a1))]
        u = np.concatenate([z[0], z[1], [h], z[2]])
        bound = np.array(interval(u, np.concatenate([[1.0], par]))).ravel() * UNIT
        pieces = len(bound) // k
        for i in range(pieces):
            t = np.linspace(i * h / pieces, (i + 1) * h / pieces, 101)
            sampled = np.array([np.array(distance(state(x)[0], par)).ravel() for x in t])
            smallest = sampled.min(axis=0)
            assert np.all(bound[i * k:(i + 1) * k] <= smallest + 1e-9)
            gaps.append(smallest - bound[i * k:(i + 1) * k])
    assert np.median(gaps) < 0.05  # a bound, not a vacuous one: within a few cm


def test_ipopt_evaluates_f_and_g_by_the_compiled_kernels(monkeypatch):
    """The solver's f and g (``AssembledNLP.oracle``) are the compiled kernels' (the
    clearance kernels' among them), equal to those of the NLP built for CasADi's
    virtual machine (``PLANNER_NO_COMPILE``, every block an SX function) to 1e-12; and
    the plan is that NLP's plan (same iterations, the same duration to 1e-9)."""
    import casadi as ca

    from planner import caches
    from planner.collocation.bounds import PointFactors, numeric_nlp, uniform_fractions
    from planner.collocation.nlp import build_nlp, compiled, structure_of

    if not compiled.enabled():
        pytest.skip("compiling is switched off")
    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    p = dataclasses.replace(p, collocation=dataclasses.replace(p.collocation, intervals=8),
                            obstacles=(Sphere((0.45, 0.25, 0.4), 0.06, name="ball"),))
    memo = ("collocation.nlp", "collocation.solutions", "collocation.library",
            "collocation.clearance_library", "collocation.loaded")

    def oracle_and_plan():
        caches.clear(*memo)
        built = build_nlp(structure_of(p))
        nlp, lay = built.nlp, built.layout
        num = numeric_nlp(p, built, factors=PointFactors.ones(lay),
                          fractions=uniform_fractions(lay), phase_guess=np.ones(lay.P),
                          regularization=0.0)
        x, par = nlp.oracle["x"], nlp.oracle["p"]
        oracle = ca.Function("oracle", [x, par], [nlp.oracle["f"], nlp.oracle["g"]])
        return nlp, (lambda point: oracle(point, num.p)), planner.plan(p)

    fast_nlp, fast, with_compiled = oracle_and_plan()
    assert any(name.startswith("clear_") and "External" in str(f)
               for name, f in fast_nlp.functions.items()), fast_nlp.functions
    monkeypatch.setenv("PLANNER_NO_COMPILE", "1")
    vm_nlp, vm, with_vm = oracle_and_plan()
    assert not any("External" in str(f) for f in vm_nlp.functions.values())
    monkeypatch.undo()
    caches.clear(*memo)
    rng = np.random.default_rng(8)
    for _ in range(3):
        point = rng.uniform(-1.0, 1.0, fast_nlp.nx)
        for a, b in zip(fast(point), vm(point), strict=True):
            assert np.allclose(np.array(a), np.array(b), rtol=1e-12, atol=1e-12)
    assert with_compiled.success and with_vm.success
    assert with_compiled.iterations == with_vm.iterations
    assert abs(with_compiled.duration - with_vm.duration) <= 1e-9 * with_vm.duration


@pytest.mark.parametrize("kind", ["sphere", "self"])
def test_the_nlp_loads_compiled_clearance_kernels_without_making_the_sx_ones(kind, monkeypatch):
    """Where their library exists, the NLP's clearance kernels are the compiled ones,
    loaded without making the SX kernels (nor deriving them), and equal to them (values
    and Hessians to 1e-12)."""
    from planner import caches
    from planner.collocation.nlp import clearance, compiled
    from planner.collocation.nlp.blocks import local_derivatives

    if not compiled.enabled():
        pytest.skip("compiling is switched off")
    model = load_scenario(ROOT / "scenarios" / "reference.yaml").robot.model
    if compiled.clearance_library(model, "hermite_simpson", kind) is None:
        pytest.skip("no C compiler")
    sx = clearance.clearance_kernels(model, "hermite_simpson", kind)
    caches.clear("collocation.loaded", "collocation.clearance_kernels",
                 "collocation.derivatives")

    def no_sx(*args):
        raise AssertionError("the SX clearance kernels were made")

    monkeypatch.setattr(clearance, "_clearance_kernels", no_sx)
    fast = clearance.evaluated_kernels(model, "hermite_simpson", kind)
    loaded = [compiled.compiled_clearance(model, "hermite_simpson", kind, which)
              for which in ("point", "interval")]
    monkeypatch.undo()
    rng = np.random.default_rng(9)
    for f, ext, (_, der) in zip(sx, fast, loaded, strict=True):
        assert "External" in str(ext) and ext.name() == f.name()
        ref = local_derivatives(f)
        for _ in range(3):
            args = [rng.uniform(-1, 1, f.size_in(i)) for i in range(f.n_in())]
            lam = rng.uniform(-1, 1, f.size1_out(0))
            assert np.allclose(np.array(ext(*args)), np.array(f(*args)), rtol=1e-12,
                               atol=1e-12)
            assert np.allclose(np.array(der.hess(*args, lam)), np.array(ref.hess(*args, lam)),
                               rtol=1e-12, atol=1e-12)
