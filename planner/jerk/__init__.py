"""Jerk and effort-rate limits: usage on dense samples, the jerk-limited retiming of a
fixed path, and a jerk-limited joint-space collocation.

- :mod:`planner.jerk.usage`: the exact effort rate ``d tau/dt`` and the usage of jerk
  and effort-rate bounds.
- :mod:`planner.jerk.retime`: :func:`retime_jerk`, time-optimal timing of a
  :class:`~planner.retime.path.JointPath` under jerk and effort-rate limits.
- :mod:`planner.jerk.collocation`: :func:`plan_jerk`, minimum-time rest-to-rest motion
  with the jerk as a piecewise-constant control.
"""

from planner.jerk.collocation import JerkPlanStats, plan_jerk
from planner.jerk.retime import JerkRetimeStats, retime_jerk
from planner.jerk.usage import (
    JerkSamples,
    JerkUsage,
    dense_jerk_samples,
    effort_rate_batch,
    effort_rate_function,
    jerk_usage,
    trajectory_jerk_usage,
)

__all__ = [
    "JerkPlanStats",
    "JerkRetimeStats",
    "JerkSamples",
    "JerkUsage",
    "dense_jerk_samples",
    "effort_rate_batch",
    "effort_rate_function",
    "jerk_usage",
    "plan_jerk",
    "retime_jerk",
    "trajectory_jerk_usage",
]
