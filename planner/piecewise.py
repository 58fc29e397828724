"""Piecewise polynomials in time, in numpy alone.

A plan's trajectory is a piecewise polynomial over the mesh: positions, velocities,
accelerations and the planned efforts. :class:`Piecewise` holds one and evaluates it;
it has the layout and the conventions of the piecewise polynomials the retiming builds
with scipy (``c`` of shape (degree + 1, pieces, ...) with the highest power first, ``x``
the breakpoints; a piece is the half-open interval from its breakpoint to the next, the
last piece is closed, and times outside the breakpoints use the nearest end piece), so
every consumer takes either. A collocation plan makes its polynomials with this class,
which needs no scipy: importing scipy's interpolation costs more than planning the
reference problem, and the trajectory files are written before anything imports it.

Values are summed from the lowest power up, each coefficient times the running power of
the offset into the piece, and a derivative's coefficients are the rising factorials
times the coefficients of the higher powers: the same operations in the same order as
scipy's piecewise polynomial, so both give the same numbers to the last bit
(``tests/test_piecewise.py`` checks it).
"""

from __future__ import annotations

import numpy as np


class Piecewise:
    """A piecewise polynomial in one variable with array values.

    Args:
        c: coefficients, shape (degree + 1, pieces, *value shape), highest power first:
            on piece i, ``p(t) = sum_k c[k, i] (t - x[i])^(degree - k)``.
        x: breakpoints, strictly increasing, shape (pieces + 1,).
    """

    def __init__(self, c, x) -> None:
        c = np.ascontiguousarray(c, dtype=float)
        x = np.ascontiguousarray(x, dtype=float)
        if c.ndim < 2 or c.shape[0] < 1:
            raise ValueError(f"coefficients of shape {c.shape}: expected (degree + 1, "
                             "pieces, ...)")
        if x.ndim != 1 or len(x) != c.shape[1] + 1:
            raise ValueError(f"{len(x)} breakpoints for {c.shape[1]} pieces: expected "
                             f"{c.shape[1] + 1}")
        if not np.all(np.diff(x) > 0):
            raise ValueError("breakpoints must be strictly increasing")
        self.c, self.x = c, x

    @property
    def degree(self) -> int:
        return self.c.shape[0] - 1

    def __call__(self, t) -> np.ndarray:
        """Values at times ``t`` (any shape): shape ``t.shape + value shape``."""
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        piece = np.clip(np.searchsorted(self.x, flat, side="right") - 1, 0,
                        self.c.shape[1] - 1)
        offset = (flat - self.x[piece]).reshape((-1,) + (1,) * (self.c.ndim - 2))
        coeffs = self.c[:, piece]  # (degree + 1, len(t), *value shape)
        value = np.zeros(coeffs.shape[1:])
        power = np.ones_like(offset)
        for k in range(coeffs.shape[0]):
            value = value + coeffs[-1 - k] * power
            if k < coeffs.shape[0] - 1:
                power = power * offset
        return value.reshape(t.shape + self.c.shape[2:])

    def derivative(self, nu: int = 1) -> Piecewise:
        """The ``nu``-th derivative, piece by piece (a polynomial of degree
        ``max(degree - nu, 0)``)."""
        if nu < 0:
            raise ValueError(f"derivative order {nu}: expected at least 0")
        c = self.c.copy() if nu == 0 else self.c[:-nu].copy()
        if c.shape[0] == 0:
            return Piecewise(np.zeros((1,) + self.c.shape[1:]), self.x)
        # the power p = rows - 1 - k of row k becomes p - nu, times p (p - 1) ... (p - nu + 1)
        rows = c.shape[0]
        factor = np.array([_rising(rows - k, nu) for k in range(rows)], dtype=float)
        c *= factor.reshape((-1,) + (1,) * (c.ndim - 1))
        return Piecewise(c, self.x)

    def __repr__(self) -> str:
        return (f"Piecewise(degree={self.degree}, pieces={self.c.shape[1]}, "
                f"span=[{self.x[0]:g}, {self.x[-1]:g}])")


def _rising(a: int, n: int) -> int:
    """The rising factorial a (a + 1) ... (a + n - 1)."""
    out = 1
    for i in range(n):
        out *= a + i
    return out


__all__ = ["Piecewise"]
