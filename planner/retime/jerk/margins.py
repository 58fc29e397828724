"""The bounds of the jerk-limited planners, and tightening them for a re-solve by what the
dense check found in excess (shared by the jerk-limited retiming and collocation)."""

from __future__ import annotations

import numpy as np

from planner.errors import InputError

MARGIN = 1e-6  # every solve's bounds are this fraction inside the true ones
MARGIN_STEP = 1e-3  # extra tightening per round, as a fraction


def positive_bounds(name: str, value, n: int, allow_none: bool = False) -> np.ndarray | None:
    """``value`` (a number or n of them) as bounds of shape (n,), each > 0 (``inf``: none);
    None stays None when ``allow_none``.

    Raises:
        InputError: at key ``limits.<name>`` for a NaN or a bound that is not positive.
    """
    if value is None and allow_none:
        return None
    arr = np.broadcast_to(np.asarray(value, float), (n,)).copy()
    if np.any(np.isnan(arr)) or np.any(arr <= 0):
        raise InputError(f"must be {n} bounds > 0 (inf for none), got {arr.tolist()}",
                         key=f"limits.{name}")
    return arr


def initial_factors(kinds, n: int) -> dict[str, np.ndarray]:
    """Factor ``1 - MARGIN`` on every bound of every kind, shape (n,) each."""
    return {k: np.full(n, 1.0 - MARGIN) for k in kinds}


def tighten(factors: dict[str, np.ndarray], used: dict[str, np.ndarray],
            joint_names: tuple[str, ...], solve: int, notes: list[str]) -> bool:
    """Shrink in place the factor of every bound whose dense usage exceeds 1, by the
    excess and a step ``clip(excess, MARGIN, MARGIN_STEP)``; note each one.

    Returns:
        True when some bound was exceeded (a re-solve is needed).
    """
    exceeded = False
    for kind, factor in factors.items():
        over = used[kind] > 1.0
        if not over.any():
            continue
        exceeded = True
        for j in np.flatnonzero(over):
            notes.append(f"solve {solve}: {kind} of {joint_names[j]} exceeded its limit by "
                         f"{100 * (used[kind][j] - 1):.2g} % between check points; "
                         "tightened for the next solve")
        excess = used[kind][over] - 1.0
        factor[over] *= (1 - np.clip(excess, MARGIN, MARGIN_STEP)) / (1 + excess)
    return exceeded
