"""The fixed path of a retiming must keep the clearance margin along its whole length:
the timing cannot change where the path goes, so a path that collides is refused before
any timing, with where (path parameter, joint positions), which link and which obstacle.

The spline is sampled at :data:`PER_SEGMENT` + 1 points per waypoint segment (both
ends included); the timed trajectory is then checked again on the dense grid of the
check between points, 41 samples per TOPPRA interval.
"""

from __future__ import annotations

import numpy as np

from planner.geometry import problem_clearances

PER_SEGMENT = 200  # samples of the path per segment between waypoints


def path_clearance_failure(problem, path) -> str:
    """A sentence saying where ``path`` (a :class:`~planner.retime.path.JointPath`) comes
    closer to an obstacle than the margin, or ''."""
    clear = problem_clearances(problem)
    if clear is None or clear.size == 0:
        return ""
    segments = max(len(path.waypoints) - 1, 1)
    s = np.linspace(0.0, 1.0, PER_SEGMENT * segments + 1)
    q = path(s)
    values = clear.batch(q)
    k, j = np.unravel_index(int(np.argmin(values)), values.shape)
    if values[k, j] >= problem.clearance:
        return ""
    seg = path.segment_of(float(s[k]))
    pair = clear.pairs[j].name.replace(" vs ", " comes too close to ")
    joints = ", ".join(f"{x:.4g}" for x in q[k])
    return (f"the path collides: at s = {s[k]:.4f} (between waypoints {seg} and {seg + 1}, "
            f"joint positions [{joints}]) {pair} (clearance {values[k, j]:.4g} m, margin "
            f"{problem.clearance:g} m); add waypoints around it or plan with method "
            f"collocation")


__all__ = ["PER_SEGMENT", "path_clearance_failure"]
