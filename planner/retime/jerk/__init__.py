"""The jerk-limited timing of a fixed path (``method: retime`` under a jerk or
effort-rate limit).

- :mod:`~planner.retime.jerk.timing`: :func:`retime_jerk`, the time-optimal timing of a
  :class:`~planner.retime.path.JointPath` with the path jerk a piecewise-constant
  control, seeded by TOPPRA's profile.
- :mod:`~planner.retime.jerk.compose`, :mod:`~planner.retime.jerk.path_expr`: the
  exact composition of the path with that timing, and the path's derivatives in CasADi.
- :mod:`~planner.retime.jerk.margins`: the bounds' validation and their margins.
- :mod:`~planner.retime.jerk.method`: :class:`JerkSolve`, its method object.
"""

from planner.retime.jerk.timing import JerkRetimeStats, retime_jerk

__all__ = ["JerkRetimeStats", "retime_jerk"]
