"""Signed distances against coal on the same shapes, the smoothed forms' bounds, and the
exact derivatives against finite differences."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from geometry_reference import coal_distance

from planner.geometry import (
    Box,
    Capsule,
    HalfSpace,
    Sphere,
    capsule_box_function,
    capsule_capsule_function,
    capsule_halfspace_function,
    capsule_sphere_function,
    signed_distance,
    smoothing_gap,
)

EXACT = 1e-9


def random_capsule(rng, scale=0.3) -> Capsule:
    return Capsule(rng.normal(size=3) * scale, rng.normal(size=3) * scale,
                   rng.uniform(0.01, 0.1))


def random_obstacle(kind: str, rng):
    if kind == "sphere":
        return Sphere(rng.normal(size=3) * 0.3, rng.uniform(0.01, 0.2))
    if kind == "capsule":
        return random_capsule(rng)
    if kind == "box":
        return Box.from_rpy(rng.normal(size=3) * 0.3, rng.uniform(0.05, 0.5, 3),
                            rng.uniform(-np.pi, np.pi, 3))
    return HalfSpace(rng.normal(size=3) * 0.3, rng.normal(size=3))


KINDS = ("sphere", "capsule", "box", "halfspace")


@pytest.mark.parametrize("kind", KINDS)
def test_exact_distances_agree_with_coal_on_random_poses(kind):
    """smoothing = 0 is the exact signed distance, penetration included."""
    rng = np.random.default_rng(100 + KINDS.index(kind))
    ours, ref = [], []
    for _ in range(400):
        cap, obs = random_capsule(rng), random_obstacle(kind, rng)
        ours.append(signed_distance(cap, obs, smoothing=0.0))
        ref.append(coal_distance(cap, obs))
    ours, ref = np.array(ours), np.array(ref)
    assert np.max(np.abs(ours - ref)) < EXACT
    # both signs occur, so penetration is tested too
    assert np.sum(ref < 0) > 20 and np.sum(ref > 0) > 20


def test_capsules_near_parallel_and_parallel_agree_with_coal():
    """Parallel and nearly parallel segments, overlapping or not, crossing in projection
    or side by side: the cases where the closest pair is not unique or ill-conditioned."""
    rng = np.random.default_rng(7)
    worst = 0.0
    count = 0
    for angle in (0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 1e-1):
        for _ in range(40):
            frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
            u1 = frame[:, 0]
            u2 = np.cos(angle) * u1 + np.sin(angle) * frame[:, 1]
            h = rng.uniform(1e-3, 0.2)  # offset along the common normal
            c1 = rng.normal(size=3) * 0.1
            c2 = c1 + h * frame[:, 2] + rng.uniform(-0.4, 0.4) * u1
            l1, l2 = rng.uniform(0.05, 0.6, 2)
            first = Capsule(c1 - 0.5 * l1 * u1, c1 + 0.5 * l1 * u1, rng.uniform(0.01, 0.05))
            second = Capsule(c2 - 0.5 * l2 * u2, c2 + 0.5 * l2 * u2, rng.uniform(0.01, 0.05))
            d = signed_distance(first, second, smoothing=0.0)
            worst = max(worst, abs(d - coal_distance(first, second)))
            count += 1
    assert count == 280
    assert worst < EXACT


def test_degenerate_capsules_are_spheres():
    rng = np.random.default_rng(8)
    for kind in KINDS:
        for _ in range(50):
            p = rng.normal(size=3) * 0.3
            point = Capsule(p, p, rng.uniform(0.01, 0.1))
            obs = random_obstacle(kind, rng)
            assert abs(signed_distance(point, obs, 0.0) - coal_distance(point, obs)) < EXACT


def test_capsule_through_a_box_gives_the_penetration_depth():
    """The segment crosses the box: the separating-axis branch, against coal's EPA."""
    rng = np.random.default_rng(9)
    for _ in range(100):
        box = random_obstacle("box", rng)
        center = np.array(box.center) + box.rotation_matrix @ (
            rng.uniform(-0.4, 0.4, 3) * box.half_size)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        half = rng.uniform(0.3, 0.8)
        cap = Capsule(center - half * direction, center + half * direction,
                      rng.uniform(0.01, 0.05))
        ref = coal_distance(cap, box)
        assert ref < -cap.radius + 1e-12  # the axis is inside the box
        assert abs(signed_distance(cap, box, 0.0) - ref) < 1e-7  # EPA's own tolerance


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("eps", [1e-4, 1e-3])
def test_smoothed_distances_are_conservative_within_the_stated_gap(kind, eps):
    rng = np.random.default_rng(200 + KINDS.index(kind))
    gap = smoothing_gap(kind, eps)
    below = []
    for _ in range(300):
        cap, obs = random_capsule(rng), random_obstacle(kind, rng)
        below.append(coal_distance(cap, obs) - signed_distance(cap, obs, smoothing=eps))
    below = np.array(below)
    assert np.min(below) >= -EXACT  # never above the exact distance
    assert np.max(below) <= gap + EXACT
    assert np.max(below) > 0.01 * eps  # the smoothing does act


def test_smoothed_halfspace_is_smooth_where_the_exact_one_has_a_kink():
    """A capsule parallel to a table top: the exact distance is min of two end heights."""
    f = capsule_halfspace_function(1e-3)
    x = ca.SX.sym("x")
    a = ca.vertcat(0, 0, 0.1 + x)
    b = ca.vertcat(0.3, 0, 0.1 - x)
    expr = f(a, b, 0.02, ca.DM([0, 0, 0]), ca.DM([0, 0, 1]))
    g = ca.Function("g", [x], [ca.gradient(expr, x)])
    slopes = [float(g(v)) for v in (-1e-6, 0.0, 1e-6)]
    assert np.ptp(slopes) < 1e-2  # continuous through the tie
    assert abs(float(ca.Function("v", [x], [expr])(0.0)) - (0.1 - 0.02 - 5e-4)) < 1e-12


# -- derivatives ------------------------------------------------------------------------

def _rotation(rng) -> np.ndarray:
    q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return q * np.sign(np.linalg.det(q))


def _functions(eps):
    return {
        "sphere": (capsule_sphere_function(eps), lambda rng: [
            rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3, 0.05,
            rng.normal(size=3) * 0.3, 0.1]),
        "capsule": (capsule_capsule_function(eps), lambda rng: [
            rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3, 0.05,
            rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3, 0.04]),
        "box": (capsule_box_function(eps), lambda rng: [
            rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3, 0.05,
            rng.normal(size=3) * 0.3,
            _rotation(rng),
            rng.uniform(0.05, 0.3, 3)]),
        "halfspace": (capsule_halfspace_function(eps), lambda rng: [
            rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3, 0.05,
            rng.normal(size=3) * 0.3, np.array([0.0, 0.6, 0.8])]),
    }


@pytest.mark.parametrize("eps", [0.0, 1e-4])
@pytest.mark.parametrize("kind", KINDS)
def test_exact_derivatives_match_finite_differences(kind, eps):
    """Derivatives with respect to the capsule's end points (what the arm moves)."""
    f, sample = _functions(eps)[kind]
    a = ca.SX.sym("a", 3)
    b = ca.SX.sym("b", 3)
    rng = np.random.default_rng(300 + KINDS.index(kind))
    worst = 0.0
    for _ in range(60):
        args = sample(rng)
        expr = f(a, b, *args[2:])
        value = ca.Function("v", [a, b], [expr])
        grad = ca.Function("g", [a, b], [ca.jacobian(expr, ca.vertcat(a, b))])
        x0 = np.concatenate([args[0], args[1]])
        exact = np.array(grad(x0[:3], x0[3:])).ravel()
        step = 1e-6
        fd = np.zeros(6)
        for i in range(6):
            e = np.zeros(6)
            e[i] = step
            hi, lo = x0 + e, x0 - e
            fd[i] = (float(value(hi[:3], hi[3:])) - float(value(lo[:3], lo[3:]))) / (2 * step)
        worst = max(worst, float(np.max(np.abs(exact - fd))))
    assert worst < 1e-5


def test_gradients_are_finite_in_degenerate_configurations():
    """Parallel segments, zero-length segments, a segment along a box axis, a point on
    a segment: no NaN or inf reaches the solver (default smoothing)."""
    from planner.geometry import DEFAULT_SMOOTHING

    a = ca.SX.sym("a", 3)
    b = ca.SX.sym("b", 3)
    cases = [
        (capsule_capsule_function(DEFAULT_SMOOTHING), ([0, 0, 0], [1, 0, 0]),
         (0.05, ca.DM([0, 0.2, 0]), ca.DM([1, 0.2, 0]), 0.05)),
        (capsule_capsule_function(DEFAULT_SMOOTHING), ([0, 0, 0], [0, 0, 0]),
         (0.05, ca.DM([0, 0.2, 0]), ca.DM([0, 0.2, 0]), 0.05)),
        (capsule_capsule_function(DEFAULT_SMOOTHING), ([0, 0, 0], [1, 0, 0]),
         (0.05, ca.DM([0.5, -1, 0]), ca.DM([0.5, 1, 0]), 0.05)),
        (capsule_box_function(DEFAULT_SMOOTHING), ([0, 0, 1], [0, 0, 2]),
         (0.05, ca.DM([0, 0, 0]), ca.DM.eye(3), ca.DM([0.2, 0.2, 0.2]))),
        (capsule_box_function(DEFAULT_SMOOTHING), ([0, 0, 0], [0, 0, 0]),
         (0.05, ca.DM([0, 0, 0]), ca.DM.eye(3), ca.DM([0.2, 0.2, 0.2]))),
        (capsule_sphere_function(DEFAULT_SMOOTHING), ([0, 0, 0], [1, 0, 0]),
         (0.05, ca.DM([0.5, 0, 0]), 0.1)),
        (capsule_halfspace_function(DEFAULT_SMOOTHING), ([0, 0, 1], [1, 0, 1]),
         (0.05, ca.DM([0, 0, 0]), ca.DM([0, 0, 1]))),
    ]
    for f, (pa, pb), rest in cases:
        expr = f(a, b, *rest)
        grad = ca.Function("g", [a, b], [ca.jacobian(expr, ca.vertcat(a, b))])
        hess = ca.Function("h", [a, b], [ca.hessian(expr, ca.vertcat(a, b))[0]])
        assert np.all(np.isfinite(np.array(grad(pa, pb))))
        assert np.all(np.isfinite(np.array(hess(pa, pb))))


def test_capsule_box_special_placements_agree_with_coal():
    """Parallel to a face above it (a constant piece of the distance), along an edge's
    direction off a corner, end points in the face, edge and corner regions, along a
    box axis through the box."""
    box = Box.from_rpy((0.1, -0.2, 0.3), (0.4, 0.2, 0.3), (0.3, -0.5, 1.1))
    R, c = box.rotation_matrix, np.array(box.center)

    def world(p):
        return R @ np.asarray(p, float) + c

    local_segments = [
        ([-0.1, 0.0, 0.25], [0.1, 0.0, 0.25]),  # over the top face, parallel
        ([-0.5, 0.0, 0.25], [0.5, 0.0, 0.25]),  # longer than the face, parallel
        ([0.3, 0.2, -0.3], [0.3, 0.2, 0.3]),  # along z beside the x-y edge
        ([0.25, 0.15, 0.2], [0.6, 0.5, 0.6]),  # from the corner region outwards
        ([0.0, 0.0, -0.5], [0.0, 0.0, 0.5]),  # along z through the box
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # a point at the centre
        ([0.3, -0.3, 0.0], [0.3, 0.3, 0.0]),  # crossing the x face's normal line
    ]
    for a, b in local_segments:
        for r in (0.01, 0.2):
            cap = Capsule(world(a), world(b), r)
            ref = coal_distance(cap, box)
            assert abs(signed_distance(cap, box, 0.0) - ref) < 1e-7, (a, b, r)
