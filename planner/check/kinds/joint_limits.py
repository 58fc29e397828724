"""The joint limits: position range, and |velocity|, |acceleration|, |effort| bounds.

Position usage is ``|q - mid| / half-range`` (1 at a bound); the others are
``|x| / bound`` (0 where a joint has no bound: infinite acceleration limits).
"""

from __future__ import annotations

import numpy as np

from planner.check.kinds.base import LimitKind, register


class PositionLimit(LimitKind):
    name = "position"
    unit_word = "range"

    def usage(self, samples, ctx, grid=None):
        lim = ctx.limits
        mid = 0.5 * (lim.upper + lim.lower)
        half = 0.5 * (lim.upper - lim.lower)
        return np.abs(samples.q - mid) / half


class BoundLimit(LimitKind):
    """``|x| / bound`` for the samples' field ``field`` and the limits' ``name``."""

    def __init__(self, name: str, field: str) -> None:
        self.name = name
        self.field = field
        self.unit_word = f"{name} limit"

    def usage(self, samples, ctx, grid=None):
        bound = getattr(ctx.limits, self.name)
        value = np.abs(getattr(samples, self.field))
        with np.errstate(invalid="ignore"):
            return np.where(np.isfinite(bound), value / bound, 0.0)


POSITION = register(PositionLimit())
VELOCITY = register(BoundLimit("velocity", "qd"))
ACCELERATION = register(BoundLimit("acceleration", "qdd"))
EFFORT = register(BoundLimit("effort", "tau"))
