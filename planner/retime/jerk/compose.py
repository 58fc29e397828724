r"""The exact trajectory ``q(t) = q(s(t))`` of a piecewise-cubic path timing.

On each time interval the timing holds the path jerk ``u`` constant, so

.. math:: s(t_k + \tau) = s_k + \dot s_k \tau + \ddot s_k \tau^2 / 2 + u_k \tau^3 / 6 ,

and the path is one cubic between its knots. Each interval is split where ``s(t)``
crosses a knot (a root of the cubic above); on every piece ``q(s(t))`` is then a
polynomial of degree 9 in ``tau``, built from the Taylor terms of the path's cubic at the
piece's start (no fitting). ``qd``, ``qdd`` and the jerk are its exact derivatives; as
``s`` is C2 in t and ``q`` is C2 in s, accelerations are continuous.
"""

from __future__ import annotations

from math import factorial

import numpy as np
from scipy.interpolate import PPoly

from planner.retime.path import JointPath


def timing_poly(t: np.ndarray, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray,
                u: np.ndarray) -> PPoly:
    """``s(t)`` as a scalar PPoly (cubic) with breakpoints ``t`` (shape (N+1,))."""
    c = np.vstack([u / 6, sdd[:-1] / 2, sd[:-1], s[:-1]])
    return PPoly(c, t, extrapolate=True)


def _polymul(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Product of two polynomials, ascending coefficients."""
    return np.convolve(p, r)


def compose(path: JointPath, t: np.ndarray, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray,
            u: np.ndarray) -> PPoly:
    """``q(s(t))`` as a vector-valued PPoly of degree 9 (see the module docstring).

    Args:
        path: the geometric path.
        t: node times [s], shape (N+1,).
        s, sd, sdd: path position, speed [1/s] and acceleration [1/s^2] at the nodes,
            shape (N+1,).
        u: path jerk [1/s^3] on each interval, shape (N,).
    """
    s_of_t = timing_poly(t, s, sd, sdd, u)
    knots = path.knots[1:-1]
    breaks = [t[0]]
    for k in range(len(u)):
        lo, hi = min(s[k], s[k + 1]), max(s[k], s[k + 1])
        inside = knots[(knots > lo) & (knots < hi)]
        roots = []
        for knot in inside:
            rts = np.roots([u[k] / 6, sdd[k] / 2, sd[k], s[k] - knot])
            rts = rts[np.abs(rts.imag) < 1e-9].real
            h = t[k + 1] - t[k]
            rts = rts[(rts > 0) & (rts < h)]
            if rts.size:
                roots.append(t[k] + float(np.min(rts)))
        breaks += sorted(roots) + [t[k + 1]]
    tol = 1e-14 * max(1.0, abs(t[-1]))
    kept = [breaks[0]]
    for b in breaks[1:]:
        if b - kept[-1] > tol:
            kept.append(b)
    kept[-1] = t[-1]
    breaks = np.array(kept)
    a = breaks[:-1]
    sa = s_of_t(a)
    sda = s_of_t(a, 1)
    sdda = s_of_t(a, 2)
    ua = s_of_t(a, 3)
    # the path segment of each piece: that of its midpoint in s
    s_mid = s_of_t(0.5 * (breaks[:-1] + breaks[1:]))
    seg = np.clip(np.searchsorted(path.poly.x, s_mid, side="right") - 1, 0,
                  len(path.poly.x) - 2)
    pc = np.asarray(path.poly.c, float)[::-1]  # ascending powers, (deg+1, K-1, n)
    n = pc.shape[2]
    degree = pc.shape[0] - 1
    coeffs = np.zeros((len(a), 3 * degree + 1, n))
    for i in range(len(a)):
        # Taylor terms of the segment's cubic at s_a: q^(k)(s_a) / k!
        ds = sa[i] - path.poly.x[seg[i]]
        taylor = np.zeros((degree + 1, n))
        for k in range(degree + 1):
            for m in range(k, degree + 1):
                taylor[k] += pc[m, seg[i]] * factorial(m) / factorial(m - k) * ds ** (m - k)
            taylor[k] /= factorial(k)
        r = np.array([0.0, sda[i], sdda[i] / 2, ua[i] / 6])
        power = np.array([1.0])
        for k in range(degree + 1):
            coeffs[i, : power.size] += power[:, None] * taylor[k][None, :]
            power = _polymul(power, r)
    c = coeffs[:, ::-1, :].transpose(1, 0, 2)
    return PPoly(c, breaks, extrapolate=True)
