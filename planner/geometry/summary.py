"""The closest approach to each obstacle along a sampled motion (for reports)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.geometry.clearance import Clearances, obstacle_label


@dataclass(frozen=True)
class ClosestApproach:
    """The smallest clearance to one obstacle (or between links) along a motion.

    Attributes:
        obstacle: the obstacle's label (``"obstacle 'pillar'"``), or ``"self"`` for
            the self-collision pairs.
        pair: name of the entry that comes closest (``"link 3 d vs obstacle 'pillar'"``).
        clearance: its smallest value [m].
        time: when [s] (the sample's time).
        index: the sample's index.
    """

    obstacle: str
    pair: str
    clearance: float
    time: float
    index: int


def closest_approaches(clearances: Clearances, times, q) -> list[ClosestApproach]:
    """One :class:`ClosestApproach` per obstacle (in order), then one for the self pairs
    if there are any, over the samples ``q`` (N, n) taken at ``times`` (N,) [s]."""
    t = np.asarray(times, dtype=float)
    values = clearances.batch(q)
    if values.shape[0] != t.shape[0]:
        raise ValueError(f"{t.shape[0]} times for {values.shape[0]} joint vectors")
    groups: dict[str, list[int]] = {}
    for k, p in enumerate(clearances.pairs):
        label = ("self" if p.obstacle is None
                 else obstacle_label(clearances.obstacles[p.obstacle], p.obstacle))
        groups.setdefault(label, []).append(k)
    out = []
    for label, cols in groups.items():
        block = values[:, cols]
        i, j = np.unravel_index(int(np.argmin(block)), block.shape)
        out.append(ClosestApproach(label, clearances.pairs[cols[j]].name,
                                   float(block[i, j]), float(t[i]), int(i)))
    return out
