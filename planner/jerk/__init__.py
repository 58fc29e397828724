"""Jerk and effort-rate usage of a motion on dense samples (no transcription: the
collocation plans jerk and effort-rate limits through :mod:`planner.constraints`, the
retiming through :mod:`planner.retime.jerk`).

- :mod:`planner.jerk.usage`: the exact effort rate ``d tau/dt`` and the usage of jerk
  and effort-rate bounds.
"""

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
    "JerkSamples",
    "JerkUsage",
    "dense_jerk_samples",
    "effort_rate_batch",
    "effort_rate_function",
    "jerk_usage",
    "trajectory_jerk_usage",
]
