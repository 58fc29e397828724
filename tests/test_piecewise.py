"""planner.piecewise: the numpy piecewise polynomial gives scipy's PPoly's numbers to
the last bit (scipy is the oracle), and the quaternions of the animation scipy's."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from scipy.interpolate import PPoly
from scipy.spatial.transform import Rotation

from planner.piecewise import Piecewise
from planner.viz.animation import quaternions_of


def _random(degree: int, pieces: int, shape: tuple[int, ...], seed: int):
    rng = np.random.default_rng(seed)
    x = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.4, pieces))])
    c = rng.normal(size=(degree + 1, pieces, *shape))
    return c, x, rng


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 5, 9])
@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
def test_values_and_derivatives_equal_scipys_bit_for_bit(degree, shape):
    c, x, rng = _random(degree, 37, shape, seed=degree)
    ours, theirs = Piecewise(c, x), PPoly(c, x)
    # inside, on every breakpoint (a piece's start belongs to it, the end to the last),
    # and outside on both sides (the end pieces continue)
    t = np.concatenate([rng.uniform(x[0] - 0.2, x[-1] + 0.2, 3000), x])
    for nu in range(4):
        a = ours.derivative(nu) if nu else ours
        b = theirs.derivative(nu) if nu else theirs
        assert np.array_equal(a.c, b.c)
        assert np.array_equal(a(t), b(t)), nu
        assert a(t).shape == b(t).shape == t.shape + shape
    assert np.array_equal(ours(0.3), theirs(0.3))  # a scalar time
    assert ours(np.array([[0.1, 0.2]])).shape == (1, 2, *shape)


def test_a_derivative_past_the_degree_is_zero():
    c, x, _ = _random(2, 4, (3,), seed=1)
    d = Piecewise(c, x).derivative(3)
    assert d.degree == 0 and np.all(d(np.linspace(0, x[-1], 11)) == 0.0)


def test_a_quintic_is_its_derivatives_integral():
    """An independent check of the values: on one piece, p(t) = t^5 - 2 t^2 + 3."""
    p = Piecewise(np.array([1.0, 0, 0, -2, 0, 3])[:, None], [0.0, 2.0])
    t = np.linspace(0, 2, 9)
    assert np.allclose(p(t), t**5 - 2 * t**2 + 3, rtol=1e-15, atol=1e-13)
    assert np.allclose(p.derivative()(t), 5 * t**4 - 4 * t, rtol=1e-15, atol=1e-13)
    assert np.allclose(p.derivative(2)(t), 20 * t**3 - 4, rtol=1e-15, atol=1e-13)


def test_it_pickles_and_refuses_malformed_input():
    c, x, _ = _random(3, 5, (2,), seed=2)
    p = Piecewise(c, x)
    q = pickle.loads(pickle.dumps(p))
    assert np.array_equal(q.c, p.c) and np.array_equal(q.x, p.x)
    with pytest.raises(ValueError, match="breakpoints for"):
        Piecewise(c, x[:-1])
    with pytest.raises(ValueError, match="strictly increasing"):
        Piecewise(c, x[::-1])
    with pytest.raises(ValueError, match="expected at least 0"):
        p.derivative(-1)


def test_quaternions_are_scipys_up_to_sign():
    rotations = Rotation.random(5000, random_state=3)
    half_turns = Rotation.from_rotvec(np.pi * np.array(
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, 0.8, 0], [0, 0.6, -0.8]]))
    R = np.concatenate([rotations.as_matrix(), half_turns.as_matrix(), np.eye(3)[None]])
    ours = quaternions_of(R)
    theirs = Rotation.from_matrix(R).as_quat()
    sign = np.sign(np.sum(ours * theirs, axis=1))[:, None]
    assert np.all(sign != 0)
    assert np.max(np.abs(ours - sign * theirs)) < 1e-15
    assert np.allclose(np.linalg.norm(ours, axis=1), 1.0, rtol=0, atol=1e-15)
