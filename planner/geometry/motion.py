"""The clearance of a planned motion: over time, and per obstacle (for the report, the
files and the check between points)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.geometry.model_shapes import problem_clearances
from planner.geometry.summary import ClosestApproach, closest_approaches

PER_INTERVAL = 40  # samples per trajectory interval for the summary


@dataclass(frozen=True, eq=False)
class MotionClearance:
    """The clearance along one motion.

    Attributes:
        margin: the problem's clearance margin [m].
        times: sample times [s], shape (K,).
        minimum: the smallest clearance over every entry at each sample [m], shape (K,).
        approaches: per obstacle (then the self pairs) the closest approach.
    """

    margin: float
    times: np.ndarray
    minimum: np.ndarray
    approaches: list[ClosestApproach]

    def as_dict(self) -> dict:
        """JSON-ready: the margin, the overall minimum and the per-obstacle lines."""
        return {"margin": self.margin,
                "minimum": float(np.min(self.minimum)) if self.minimum.size else None,
                "samples_per_interval": PER_INTERVAL,
                "closest": [{"obstacle": a.obstacle, "pair": a.pair,
                             "clearance": a.clearance, "time": a.time}
                            for a in self.approaches]}


def motion_clearance(problem, trajectory, per_interval: int = PER_INTERVAL
                     ) -> MotionClearance | None:
    """The clearance of ``trajectory`` for ``problem`` (None: no obstacles), sampled
    ``per_interval + 1`` times per interval, by the exact distances (as the check between
    points measures them; the smoothed ones of the NLP read up to the smoothing gap
    lower, so that a point exactly at the margin would seem inside it)."""
    clear = problem_clearances(problem, exact=True)
    if clear is None or clear.size == 0 or trajectory is None:
        return None
    t = trajectory.dense_times(per_interval)
    q = trajectory.q_poly(t)
    values = clear.batch(q)
    return MotionClearance(problem.clearance, t, values.min(axis=1),
                           closest_approaches(clear, t, q))


def clearance_meta(problem, trajectory) -> dict | None:
    """``trajectory.json``'s ``meta.clearance`` (None: no obstacles)."""
    summary = motion_clearance(problem, trajectory)
    return None if summary is None else summary.as_dict()


__all__ = ["MotionClearance", "clearance_meta", "motion_clearance"]
