"""The interior (Bernstein) bounds of each scheme against scipy's Bernstein conversion.

A polynomial on an interval lies within the range of its Bernstein coefficients; the
schemes bound the inner coefficients of their velocity and acceleration polynomials.
These tests derive those coefficients independently, with ``scipy.interpolate.BPoly``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BPoly, PPoly

from planner.collocation.schemes.hermite_simpson import HermiteSimpson
from planner.collocation.schemes.trapezoidal import Trapezoidal


def random_intervals(seed: int, count: int = 50):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        v0, a0, v1, a1, am = rng.normal(size=5) * [1, 10, 1, 10, 10]
        yield v0, a0, v1, a1, am, rng.uniform(0.005, 0.2)


def inner(bpoly: BPoly) -> np.ndarray:
    return bpoly.c[1:-1, 0]


def test_hermite_simpson_bounds_are_the_inner_bernstein_coefficients():
    for v0, a0, v1, a1, am, h in random_intervals(1):
        bounds = dict()
        for kind, value in HermiteSimpson().interior_bounds(v0, a0, v1, a1, am, h):
            bounds.setdefault(kind, []).append(value)
        # velocity: the cubic Hermite of (v0, a0), (v1, a1)
        velocity = BPoly.from_derivatives([0.0, h], [[v0, a0], [v1, a1]])
        assert np.allclose(bounds["velocity"], inner(velocity), rtol=1e-12, atol=1e-12)
        # acceleration: the quadratic through a0, am, a1 at 0, h/2, h
        coeffs = np.polyfit([0.0, h / 2, h], [a0, am, a1], 2)
        acceleration = BPoly.from_power_basis(PPoly(coeffs[:, None], [0.0, h]))
        assert np.allclose(bounds["acceleration"], inner(acceleration), rtol=1e-9, atol=1e-9)


def test_trapezoidal_bound_is_the_inner_bernstein_coefficient():
    for v0, a0, v1, a1, am, h in random_intervals(2):
        ((kind, value),) = Trapezoidal().interior_bounds(v0, a0, v1, a1, am, h)
        assert kind == "velocity"
        # velocity: quadratic with v(0) = v0, v'(0) = a0, v(h) = v1 (linear acceleration)
        velocity = BPoly.from_derivatives([0.0, h], [[v0, a0], [v1]])
        assert value == pytest.approx(inner(velocity)[0], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("scheme", [HermiteSimpson(), Trapezoidal()])
def test_bounded_coefficients_enclose_the_polynomial(scheme):
    """The convex-hull property the bounds rely on, on the scheme's own velocity."""
    for v0, a0, v1, a1, am, h in random_intervals(3, 20):
        values = [v0, v1] + [v for k, v in scheme.interior_bounds(v0, a0, v1, a1, am, h)
                             if k == "velocity"]
        ends = [[v0, a0], [v1, a1]] if scheme.midpoints else [[v0, a0], [v1]]
        velocity = BPoly.from_derivatives([0.0, h], ends)
        t = np.linspace(0.0, h, 201)
        assert np.all(np.abs(velocity(t)) <= max(np.abs(values)) + 1e-12)


@pytest.mark.parametrize("scheme", [HermiteSimpson(), Trapezoidal()], ids=lambda s: s.name)
def test_the_travel_bound_holds_on_every_sub_interval(scheme):
    """The clearance rows' travel bound (planner.collocation.nlp.clearance) is at least
    the integral of |qd| over each sub-interval between collocation points, computed on
    a fine grid from the scheme's own acceleration polynomial, and the de Casteljau
    halves reproduce the velocity polynomial."""
    from planner.collocation.nlp.clearance import split_bernstein, travel_bound_expr

    rng = np.random.default_rng(7)
    for _ in range(200):
        h = rng.uniform(0.01, 0.5)
        v0, a0, am, a1 = rng.normal(scale=[1.0, 20.0, 20.0, 20.0])
        coeffs_a = scheme.acceleration_coefficients(a0, am, a1, np.array(h))
        s = np.linspace(0.0, h, 4001)
        vel = v0 + sum(c * s ** (k + 1) / (k + 1) for k, c in enumerate(coeffs_a))
        v1 = float(vel[-1])
        b = scheme.velocity_bernstein(v0, a0, v1, a1, h)
        basis = bernstein_values(len(b) - 1, s / h)
        assert np.allclose(basis @ np.array(b, float), vel, atol=1e-9)
        pieces = [(b, slice(None), h)]
        if scheme.midpoints:
            left, right = split_bernstein(b)
            half = len(s) // 2
            pieces = [(left, slice(0, half + 1), h / 2), (right, slice(half, None), h / 2)]
            u = np.linspace(0.0, 1.0, half + 1)
            assert np.allclose(bernstein_values(len(b) - 1, u) @ np.array(left), vel[:half + 1])
            assert np.allclose(bernstein_values(len(b) - 1, u) @ np.array(right), vel[half:])
        for coeffs, part, length in pieces:
            travel = np.trapezoid(np.abs(vel[part]), s[part])
            # equal where qd keeps its sign: within the fine grid's error (1e-8 here)
            assert travel <= float(travel_bound_expr(coeffs, length)) * (1 + 1e-6)


def bernstein_values(degree: int, u: np.ndarray) -> np.ndarray:
    from math import comb

    return np.column_stack([comb(degree, k) * u**k * (1 - u) ** (degree - k)
                            for k in range(degree + 1)])
