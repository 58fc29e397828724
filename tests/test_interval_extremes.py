"""The extremes of a piecewise polynomial inside each interval
(:func:`planner.constraints.joint_limits.interval_extremes`), against a reference that
takes every interval's and component's critical points one at a time with
``numpy.roots``, on polynomials of full and of lower degree (leading coefficients
zero), constant pieces and pieces without a critical point inside."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

from planner.constraints.joint_limits import interval_extremes


def reference(poly, center):
    c, h = poly.c, np.diff(poly.x)
    N, n = c.shape[1], c.shape[2]
    value, frac = c[-1].copy(), np.zeros((N, n))
    for i in range(N):
        for j in range(n):
            coeffs = np.trim_zeros(np.polyder(c[:, i, j]), "f")
            if coeffs.size < 2:
                continue
            roots = np.roots(coeffs).real
            roots = roots[(roots > 0) & (roots < h[i])]
            if roots.size:
                vals = np.polyval(c[:, i, j], roots)
                k = np.argmax(np.abs(vals - center[j]))
                value[i, j], frac[i, j] = vals[k], roots[k] / h[i]
    return value, frac


@pytest.mark.parametrize("degree", [3, 4, 5])
def test_the_batched_extremes_equal_one_interval_at_a_time(degree):
    rng = np.random.default_rng(degree)
    N, n = 40, 6
    c = rng.normal(size=(degree + 1, N, n))
    c[0, :10, 0] = 0.0  # one degree lower
    c[:2, 10:20, 1] = 0.0  # two lower
    c[:-1, 20:25, 2] = 0.0  # constant pieces
    c[:-2, 25:30, 3] = 0.0  # straight lines: no critical point
    poly = PPoly(c, np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 2.0, N))]))
    center = rng.normal(size=n)
    value, frac = interval_extremes(poly, center)
    ref_value, ref_frac = reference(poly, center)
    assert np.allclose(value, ref_value, rtol=1e-9, atol=1e-12)
    assert np.allclose(frac, ref_frac, rtol=1e-9, atol=1e-12)
    # each value is the polynomial's at the returned fraction of its interval
    h = np.diff(poly.x)
    at = poly.x[:-1, None] + frac * h[:, None]
    for j in range(n):
        assert np.allclose(poly(at[:, j])[:, j], value[:, j], rtol=1e-9, atol=1e-12)
