"""Link shapes on the arm: the DH skeleton is contained, the clearances match coal on the
posed shapes, the self-collision pairs are the non-adjacent ones, and the point-speed
bound and the bound between two instants hold on random motions."""

from __future__ import annotations

import numpy as np
import pytest
from dh_reference import dh_frames_numpy, link_frames_numpy
from geometry_reference import coal_distance

from planner import Robot
from planner.dh import DHJoint, dh_model
from planner.errors import InputError
from planner.geometry import (
    Box,
    Capsule,
    Clearances,
    HalfSpace,
    Sphere,
    default_link_shapes,
    derived_link_radii,
    interval_clearance_bound,
    shape_speed_weights,
)
from planner.model import JointLimits, RobotModel


def dh_frames(model: RobotModel, q: np.ndarray) -> list[np.ndarray]:
    """DH frames base_T_i for i = 0..n from the model's DH table, plain numpy (the test's
    own reference)."""
    return dh_frames_numpy(model.dh, q)


def link_frames(model: RobotModel, q: np.ndarray) -> list[np.ndarray]:
    """The chain's link frames (where the shapes are given), from the DH table."""
    return link_frames_numpy(model.dh, q)


def skeleton_points(model: RobotModel, q: np.ndarray, per_piece: int = 7) -> np.ndarray:
    """Points of the DH polyline: o_{i-1} -> + d z_{i-1} -> + a x_i = o_i, and the tool."""
    frames = dh_frames(model, q)
    pts = []
    u = np.linspace(0.0, 1.0, per_piece)
    for i, j in enumerate(model.dh, start=1):
        o, z = frames[i - 1][:3, 3], frames[i - 1][:3, 2]
        d = j.d + (0.0 if j.is_revolute else q[i - 1])
        mid = o + d * z
        end = frames[i][:3, 3]
        pts += [o + t * (mid - o) for t in u] + [mid + t * (end - mid) for t in u]
    tool = frames[-1] @ np.array(model.tool_offset)
    pts += [frames[-1][:3, 3] + t * (tool[:3, 3] - frames[-1][:3, 3]) for t in u]
    return np.array(pts)


def point_segment(p, a, b) -> float:
    d = b - a
    den = d @ d
    t = 0.0 if den == 0 else min(max((p - a) @ d / den, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + t * d)))


def posed_capsules(model, shapes, q) -> list[Capsule]:
    """The shapes in the base frame from the test's own frames."""
    frames = link_frames(model, q)
    out = []
    for s in shapes:
        T = frames[s.frame]
        ends = []
        for p, slide in ((s.a, s.a_slide), (s.b, s.b_slide)):
            local = np.array(p) + (0 if slide is None else q[slide.joint] * np.array(
                slide.direction))
            ends.append(T[:3, :3] @ local + T[:3, 3])
        out.append(Capsule(ends[0], ends[1], s.radius))
    return out


def random_chain() -> RobotModel:
    """A 6-joint chain with two prismatic joints, offsets and twists, a tool offset."""
    rng = np.random.default_rng(5)
    joints = []
    for i, kind in enumerate(["revolute", "prismatic", "revolute", "revolute",
                              "prismatic", "revolute"]):
        lo, hi = (-2.5, 2.5) if kind == "revolute" else (-0.2, 0.3)
        joints.append(DHJoint(
            name=f"j{i}", type=kind, a=float(rng.uniform(-0.3, 0.3)),
            alpha=float(rng.uniform(-np.pi, np.pi)), d=float(rng.uniform(-0.2, 0.3)),
            theta=float(rng.uniform(-1, 1)),
            limits=JointLimits(lo, hi, 2.0, 10.0, 50.0), mass=1.0,
            com=(0.0, 0.0, 0.0), inertia=(0.01, 0.01, 0.01, 0.0, 0.0, 0.0)))
    tool = np.eye(4)
    tool[:3, 3] = [0.05, -0.02, 0.1]
    return dh_model("random", joints, tool_offset=tuple(tuple(r) for r in tool))


@pytest.fixture(scope="module")
def arms(robots) -> dict[str, Robot]:
    return {"chula2": robots["chula2"], "puma560": robots["puma560"],
            "random": Robot(random_chain())}


def random_q(model, rng, count):
    return rng.uniform(model.lower(), model.upper(), (count, model.n))


# -- the default shapes -----------------------------------------------------------------

@pytest.mark.parametrize("name", ["chula2", "puma560", "random"])
def test_default_shapes_contain_the_dh_skeleton(arms, name):
    model = arms[name].model
    shapes = default_link_shapes(model)
    rng = np.random.default_rng(21)
    worst = -np.inf
    for q in random_q(model, rng, 100):
        caps = posed_capsules(model, shapes, q)
        for p in skeleton_points(model, q):
            inside = min(point_segment(p, np.array(c.a), np.array(c.b)) - c.radius
                         for c in caps)
            worst = max(worst, inside)
    assert worst <= 1e-12


def test_frame_origins_are_contained_including_the_quill_ends(arms):
    model = arms["chula2"].model
    shapes = default_link_shapes(model)
    for q3 in (-0.25, -0.1, 0.0):
        q = np.array([0.3, -0.7, q3, 0.4, 1.0])
        caps = posed_capsules(model, shapes, q)
        for T in dh_frames(model, q):
            o = T[:3, 3]
            assert min(point_segment(o, np.array(c.a), np.array(c.b)) - c.radius
                       for c in caps) <= 1e-12


def test_radii_derived_from_the_models(arms):
    assert set(derived_link_radii(arms["chula2"].model).values()) == {0.04}
    puma = derived_link_radii(arms["puma560"].model)
    assert (puma[0], puma[2], puma[3]) == (0.13, 0.13, 0.08)
    shapes = {s.name: s for s in default_link_shapes(arms["puma560"].model)}
    assert set(shapes) == {"link 0 post", "link 2 a", "link 2 d3", "link 3 a", "link 3 d4"}
    # joint 4's axis piece, in link 3's frame (on joint 3's axis): from the foot at
    # a3 = 0.0203 m along x_3, then d4 = 0.4318 m along z_3 of the DH table (y here,
    # alpha3 = -pi/2)
    d4 = shapes["link 3 d4"]
    assert (d4.a, d4.b) == ((0.0203, 0.0, 0.0), (0.0203, 0.4318, 0.0))


def test_radius_overrides_and_their_errors(arms):
    model = arms["chula2"].model
    shapes = default_link_shapes(model, radius=0.05, radii={3: 0.02})
    assert {s.link: s.radius for s in shapes} == {0: 0.05, 1: 0.05, 2: 0.05, 3: 0.02, 5: 0.05}
    with pytest.raises(InputError, match="positive"):
        default_link_shapes(model, radius=-0.01)
    with pytest.raises(InputError, match="link 9 does not exist"):
        default_link_shapes(model, radii={9: 0.01})


# -- the clearances ---------------------------------------------------------------------

OBSTACLES = (
    Sphere((0.45, 0.30, 0.35), 0.08, "pillar"),
    Box.from_rpy((0.35, -0.25, 0.1), (0.2, 0.15, 0.2), (0.2, -0.3, 0.7), "fixture"),
    Capsule((-0.3, 0.4, 0.0), (-0.3, 0.4, 0.6), 0.05, "post"),
    HalfSpace((0, 0, -0.05), (0.05, 0, 1), "table"),
)


@pytest.mark.parametrize("name", ["chula2", "puma560", "random"])
def test_clearances_match_coal_on_the_posed_shapes(arms, name):
    robot = arms[name]
    model = robot.model
    clear = Clearances(robot, OBSTACLES, smoothing=0.0)
    rng = np.random.default_rng(22)
    Q = random_q(model, rng, 40)
    values = clear.batch(Q)
    for q, row in zip(Q, values, strict=True):
        caps = posed_capsules(model, clear.shapes, q)
        ref = [coal_distance(caps[p.shape], OBSTACLES[p.obstacle]) if p.obstacle is not None
               else coal_distance(caps[p.shape], caps[p.other]) for p in clear.pairs]
        assert np.max(np.abs(row - np.array(ref))) < 1e-9
        assert np.array_equal(clear(q), row)


def test_pairs_names_and_adjacency(arms):
    clear = Clearances(arms["chula2"], OBSTACLES[:1])
    assert clear.names[0] == "link 1 a vs obstacle 'pillar'"
    self_pairs = {n for n, p in zip(clear.names, clear.pairs, strict=True) if p.other is not None}
    # links 0..5 with shapes 0, 1, 2, 3 (quill, zero length when retracted), 5
    assert self_pairs == {"link 0 post vs link 2 a", "link 0 post vs link 3 d",
                          "link 0 post vs link 5 a", "link 1 a vs link 3 d",
                          "link 1 a vs link 5 a"}
    assert not any("link 0" in n and "obstacle" in n for n in clear.names)  # static
    allowed = Clearances(arms["chula2"], (), allowed_pairs=[(1, 3), (5, 0)])
    assert set(allowed.names) == {"link 0 post vs link 2 a", "link 0 post vs link 3 d",
                                  "link 1 a vs link 5 a"}
    puma = Clearances(arms["puma560"], ())
    assert set(puma.names) == {"link 0 post vs link 3 a", "link 0 post vs link 3 d4"}
    with_base = Clearances(arms["chula2"], OBSTACLES[:1], include_static=True)
    assert with_base.names[0] == "link 0 post vs obstacle 'pillar'"


def test_clearance_jacobian_matches_finite_differences(arms):
    robot = arms["random"]
    clear = Clearances(robot, OBSTACLES)
    rng = np.random.default_rng(23)
    for q in random_q(robot.model, rng, 10):
        J = np.array(clear.jacobian(q))
        step = 1e-6
        fd = np.column_stack([(clear(q + step * e) - clear(q - step * e)) / (2 * step)
                              for e in np.eye(robot.n)])
        assert np.max(np.abs(J - fd)) < 1e-5


def test_worst_names_the_binding_pair(arms):
    clear = Clearances(arms["chula2"], (Sphere((0.55, 0.0, 0.4), 0.05, "ball"),))
    name, value = clear.worst(np.zeros(5))
    assert name == "link 2 a vs obstacle 'ball'" and value < 0


# -- the speed bound --------------------------------------------------------------------

def _shape_points(model, shape, q, offsets, us):
    """Points of the posed shape: along the segment plus fixed offsets in its frame."""
    T = link_frames(model, q)[shape.frame]
    ends = []
    for p, slide in ((shape.a, shape.a_slide), (shape.b, shape.b_slide)):
        ends.append(np.array(p) + (0 if slide is None else q[slide.joint] * np.array(
            slide.direction)))
    local = [(1 - u) * ends[0] + u * ends[1] + v for u in us for v in offsets]
    return np.array([T[:3, :3] @ x + T[:3, 3] for x in local])


@pytest.mark.parametrize("name", ["chula2", "puma560", "random"])
def test_no_point_of_a_shape_moves_faster_than_the_bound(arms, name):
    model = arms[name].model
    shapes = default_link_shapes(model)
    weights = shape_speed_weights(model, shapes)
    rng = np.random.default_rng(24)
    ratio = 0.0
    for q in random_q(model, rng, 60):
        qd = rng.normal(size=model.n) * model.velocity_limits()
        for k, shape in enumerate(shapes):
            dirs = rng.normal(size=(6, 3))
            offsets = shape.radius * dirs / np.linalg.norm(dirs, axis=1)[:, None]
            us = (0.0, 0.3, 1.0)
            step = 1e-6
            v = (_shape_points(model, shape, q + step * qd, offsets, us)
                 - _shape_points(model, shape, q - step * qd, offsets, us)) / (2 * step)
            fastest = float(np.max(np.linalg.norm(v, axis=1)))
            bound = float(weights[k] @ np.abs(qd))
            assert fastest <= bound * (1 + 1e-6) + 1e-9
            if bound > 0:
                ratio = max(ratio, fastest / bound)
    assert ratio > 0.8  # the bound is attained closely on some shape: not a vacuous constant


@pytest.mark.parametrize("name", ["chula2", "random"])
def test_clearance_between_two_instants_keeps_the_bound(arms, name):
    """Straight joint lines and curved motions: the dense clearance never falls below
    (c0 + c1 - V h) / 2 on any interval, V from the joint speeds' bound."""
    robot = arms[name]
    model = robot.model
    clear = Clearances(robot, OBSTACLES, smoothing=0.0)
    rng = np.random.default_rng(25)
    tightest = np.inf
    for _ in range(20):
        q0 = rng.uniform(model.lower(), model.upper())
        amp = 0.3 * (model.upper() - model.lower()) * rng.uniform(0, 1, model.n)
        omega = rng.uniform(0.5, 3.0, model.n)
        t = np.linspace(0.0, 1.0, 401)
        Q = np.clip(q0 + amp * np.sin(omega * t[:, None]), model.lower(), model.upper())
        C = clear.batch(Q)
        qd_max = amp * omega  # |d/dt (amp sin(omega t))| <= amp omega
        speed = clear.max_speed(qd_max)
        for i0 in range(0, 400, 50):  # intervals of 50 samples
            i1 = i0 + 50
            bound = interval_clearance_bound(C[i0], C[i1], speed, t[i1] - t[i0])
            low = C[i0:i1 + 1].min(axis=0)
            assert np.all(low >= bound - 1e-12)
            tightest = min(tightest, float(np.min(low - bound)))
    assert tightest < 0.05  # the bound comes close on some interval


def test_ipopt_solves_with_the_clearances_as_constraints(arms):
    """The use the collocation will make of them: the configuration nearest to one that
    collides, with every clearance >= a margin; IPOPT converges to a feasible point."""
    import casadi as ca

    robot = arms["chula2"]
    clear = Clearances(robot, OBSTACLES[:2] + OBSTACLES[3:])
    margin = 0.005
    target = np.array([0.19, 0.35, -0.03, -0.96, 0.3])  # the wrist link in the pillar
    assert clear(target).min() < 0
    q = ca.SX.sym("q", robot.n)
    nlp = {"x": q, "f": ca.sumsqr(q - target), "g": clear.function(q)}
    solver = ca.nlpsol("s", "ipopt", nlp, {"ipopt.print_level": 0, "print_time": False})
    sol = solver(x0=np.zeros(robot.n), lbg=margin, ubg=np.inf,
                 lbx=robot.model.lower(), ubx=robot.model.upper())
    assert solver.stats()["success"]
    q_star = np.array(sol["x"]).ravel()
    exact = Clearances(robot, clear.obstacles, smoothing=0.0)(q_star)
    assert exact.min() >= margin - 1e-7
    assert np.isclose(clear(q_star).min(), margin, atol=1e-6)  # the constraint binds


def test_custom_link_shapes_with_spheres_and_slides(arms):
    """Shapes other than the defaults: a sphere at the tool, a capsule whose first end
    slides with the quill, given in another frame than their link's."""
    from planner.geometry import LinkCapsule, Slide, link_sphere

    robot = arms["chula2"]
    model = robot.model
    # in the link frames, on the joint axes: DH frame i is link frame i moved by
    # Tx(a_i) (a = 0.3, 0.25, 0.08 for links 1, 2, 5; no twist on these)
    shapes = (
        LinkCapsule(1, (0, 0, 0), (0.3, 0, 0), 0.03, name="arm 1"),
        LinkCapsule(3, (0.25, 0, -0.05), (0.25, 0, 0.02), 0.02, frame=2,
                    a_slide=Slide(2, (0, 0, 1)), name="quill tip"),
        link_sphere(5, (0.10, 0, 0), 0.03, name="tool ball"),
    )
    clear = Clearances(robot, OBSTACLES, shapes=shapes, smoothing=0.0)
    assert "arm 1 vs tool ball" in clear.names
    rng = np.random.default_rng(26)
    for q in random_q(model, rng, 30):
        caps = posed_capsules(model, shapes, q)
        ref = [coal_distance(caps[p.shape], OBSTACLES[p.obstacle]) if p.obstacle is not None
               else coal_distance(caps[p.shape], caps[p.other]) for p in clear.pairs]
        assert np.max(np.abs(clear(q) - np.array(ref))) < 1e-9
    seg = clear.segments_at(np.array([0, 0, -0.1, 0, 0]))
    assert np.allclose(seg[1], [[0.55, 0, 0.4 - 0.15], [0.55, 0, 0.4 + 0.02]])
