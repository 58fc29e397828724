r"""An explicit integrator of high order for smooth initial-value problems, in numpy alone.

The verification integrates the forward dynamics over each mesh interval to tolerances
of 1e-11 (:mod:`planner.collocation.verify`). :func:`integrate` does it by extrapolation
of Gragg's modified midpoint rule (the Gragg–Bulirsch–Stoer method; Hairer, Nørsett and
Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., section II.9): a step of
length H is made with the midpoint rule on n = 2, 4, 6, ... substeps, and since the
rule's error expands in even powers of H / n, extrapolating the results to n = infinity
(Aitken–Neville, in (H / n)^2) gives order 2k from k of them. The step is accepted at
the first column whose change from the previous column is within the tolerance in every
component (a max norm: no component's error hides behind the others); otherwise more
substeps are tried, and past the last column the step is shortened. On the
verification's problem (smooth, over one mesh interval at a time) one step usually
suffices: the reference plan takes 31 evaluations of the dynamics, against 50 for an
embedded Runge–Kutta pair of order 8 (DOP853) at the same tolerances; over many periods
of an oscillation it takes more than such a pair. It needs no table of coefficients.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

SUBSTEPS = (2, 4, 6, 8, 10, 12, 14, 16)  # the midpoint rule's substeps, column by column
SAFETY = 0.94  # of the step length predicted from a failed step's error
SHORTEST = 1e-12  # of the span: a step shorter than this is a failure


@dataclass(frozen=True)
class Integration:
    """The outcome of :func:`integrate`.

    Attributes:
        y: the state at the end of the span (the last state reached on a failure).
        success: whether the end was reached within the tolerance.
        message: why not ('' on success).
        evaluations: calls of the right-hand side.
        steps: accepted steps.
    """

    y: np.ndarray
    success: bool
    message: str
    evaluations: int
    steps: int


def integrate(fun: Callable[[float, np.ndarray], np.ndarray], span: tuple[float, float],
              y0: np.ndarray, *, rtol: float, atol: float) -> Integration:
    """Integrate ``y' = fun(t, y)`` from ``y(span[0]) = y0`` to ``span[1]``.

    Each component's error estimate on a step stays within ``atol + rtol * |y|`` (the
    larger |y| of the step's two ends). An exception raised by ``fun`` (a budget of
    evaluations, say) propagates to the caller.
    """
    t, end = float(span[0]), float(span[1])
    y = np.array(y0, dtype=float)
    length = end - t
    step = length
    evaluations = steps = 0
    while t < end:
        step = min(step, end - t)
        if step <= SHORTEST * max(abs(length), 1.0):
            return Integration(y, False, f"the step fell below {SHORTEST:g} of the span at "
                               f"t = {t:.6g}", evaluations, steps)
        f0 = fun(t, y)
        evaluations += 1
        table: list[list[np.ndarray]] = []
        errors: list[float] = []
        accepted = False
        for j, n in enumerate(SUBSTEPS):
            h = step / n
            previous, current = y, y + h * f0
            for m in range(1, n):
                previous, current = current, previous + 2.0 * h * fun(t + m * h, current)
            row = [0.5 * (previous + current + h * fun(t + step, current))]
            evaluations += n
            for k in range(1, j + 1):  # Aitken-Neville in (step / n)^2
                ratio = (n / SUBSTEPS[j - k]) ** 2
                row.append(row[k - 1] + (row[k - 1] - table[j - 1][k - 1]) / (ratio - 1.0))
            table.append(row)
            if j == 0:
                continue
            scale = atol + rtol * np.maximum(np.abs(y), np.abs(row[-1]))
            error = float(np.max(np.abs(row[-1] - row[-2]) / scale))
            if not np.isfinite(error):
                break
            errors.append(error)
            if error <= 1.0:
                accepted = True
                break
        if accepted:
            y = table[-1][-1]
            t = end if step >= end - t else t + step
            steps += 1
        step = _next_step(step, errors, accepted)
    return Integration(y, True, "", evaluations, steps)


def _next_step(step: float, errors: list[float], accepted: bool) -> float:
    """The next step length: for each column j reached (j = 1, 2, ...), the step its
    error predicts, ``step (0.65 / error)^(1 / (2 j + 1))`` (shrunk by a safety factor,
    within a factor of 0.2 to 4 of this one), divided by the evaluations that column
    costs; the step of the least work per unit length. No finite error: a quarter."""
    if not errors:
        return 0.25 * step
    best, chosen = np.inf, 0.25 * step
    cost = 1 + SUBSTEPS[0]
    for j, error in enumerate(errors, start=1):
        cost += SUBSTEPS[j]
        factor = SAFETY * (0.65 / max(error, 1e-300)) ** (1.0 / (2 * j + 1))
        candidate = step * min(4.0, max(0.2, factor))
        if not accepted:
            candidate = min(candidate, 0.9 * step)
        if cost / candidate < best:
            best, chosen = cost / candidate, candidate
    return chosen


__all__ = ["Integration", "integrate"]
