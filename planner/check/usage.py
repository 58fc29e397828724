"""What the check between points measured: usage per kind, interval and item."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.check.grid import dense_grid
from planner.check.kinds import JOINT_KINDS, CheckContext, LimitKind, registered

if TYPE_CHECKING:  # annotations only: the check sits below the trajectory
    from planner.limits import Limits
    from planner.samples import Samples
    from planner.trajectory import Trajectory

PER_INTERVAL = 40  # samples per interval beyond the first: both ends and 39 between
TOLERANCE = 1e-3  # accepted usage above 1 (0.1 %)
MARGIN = 2e-4  # a tightening aims this far below the limit


def format_usage(u: float) -> str:
    """A usage as printed everywhere (report, messages, notes): six decimals, and the
    excess written out when a value above 1 would round to 1.000000."""
    text = f"{u:.6f}"
    if u > 1.0 and text == "1.000000":
        return f"1 + {u - 1.0:.2e}"
    return text


@dataclass(frozen=True, eq=False)
class LimitUsage:
    """How close each joint comes to each joint limit, as a fraction of the limit
    (see :mod:`planner.check.kinds.joint_limits`). Values above 1 are violations.

    Attributes:
        usage: kind -> shape (n,) fraction, for kind in position, velocity,
            acceleration, effort.
        at_time: kind -> shape (n,) time [s] where each maximum occurs.
        samples_per_interval: density of the grid the check used.
    """

    usage: dict[str, np.ndarray]
    at_time: dict[str, np.ndarray]
    samples_per_interval: int

    @property
    def worst_per_joint(self) -> np.ndarray:
        """Largest usage over the kinds, per joint, shape (n,)."""
        return np.max(np.vstack([self.usage[k] for k in JOINT_KINDS]), axis=0)

    @property
    def worst(self) -> float:
        return float(np.max(self.worst_per_joint))

    def worst_kind_per_joint(self) -> list[str]:
        stack = np.vstack([self.usage[k] for k in JOINT_KINDS])
        return [JOINT_KINDS[i] for i in np.argmax(stack, axis=0)]

    def as_dict(self, joint_names: tuple[str, ...]) -> dict:
        """JSON-ready {joint: {kind: usage, ..., 'worst': usage, 'worst_kind': kind}}."""
        kinds = self.worst_kind_per_joint()
        out = {}
        for j, name in enumerate(joint_names):
            entry = {k: float(self.usage[k][j]) for k in JOINT_KINDS}
            entry["worst"] = float(self.worst_per_joint[j])
            entry["worst_kind"] = kinds[j]
            out[name] = entry
        return out


def compute_limit_usage(samples: Samples, limits: Limits, samples_per_interval: int) -> LimitUsage:
    """Usage of every joint limit over the given samples (at any times)."""
    ctx = CheckContext(robot=None, limits=limits)
    usage, at_time = {}, {}
    for name in JOINT_KINDS:
        v = registered()[name].usage(samples, ctx)
        usage[name] = v.max(axis=0)
        at_time[name] = samples.t[np.argmax(v, axis=0)]
    return LimitUsage(usage, at_time, samples_per_interval)


@dataclass(frozen=True, eq=False)
class Check:
    """The check between points of one trajectory.

    Attributes:
        per_interval, tolerance: the grid (``per_interval + 1`` samples per interval,
            both ends included) and the accepted usage above 1.
        kinds: the kinds checked, by name.
        items: kind -> the items' names (the joints for joint kinds).
        window: kind -> usage at every sample, shape (N, per_interval + 1, items).
        times: the sample times, shape (N, per_interval + 1).
    """

    per_interval: int
    tolerance: float
    kinds: dict[str, LimitKind]
    items: dict[str, tuple[str, ...]]
    window: dict[str, np.ndarray]
    times: np.ndarray

    # -- reductions -----------------------------------------------------------------
    def usage(self, kind: str) -> np.ndarray:
        """Worst usage within each interval, per item, shape (N, items)."""
        return self.window[kind].max(axis=1)

    def at_time(self, kind: str) -> np.ndarray:
        """Where :meth:`usage` occurs [s], shape (N, items)."""
        arg = np.argmax(self.window[kind], axis=1)  # (N, items)
        return np.take_along_axis(self.times, arg, axis=1)

    def at_samples(self, kind: str, index) -> np.ndarray:
        """Worst usage per interval and item over the samples ``index`` of each
        interval (0 its start, per_interval its end), shape (N, items)."""
        return self.window[kind][:, index, :].max(axis=1)

    def per_item(self, kind: str) -> np.ndarray:
        """Worst usage over the trajectory, per item, shape (items,)."""
        return self.window[kind].max(axis=(0, 1)) if self.window[kind].size else \
            np.zeros(len(self.items[kind]))

    @property
    def worst_usage(self) -> dict[str, float]:
        """Worst usage per kind."""
        return {k: float(np.max(w, initial=0.0)) for k, w in self.window.items()}

    @property
    def worst(self) -> float:
        return max(self.worst_usage.values(), default=0.0)

    def tolerance_of(self, kind: str) -> float:
        """The accepted usage above 1 for ``kind``: its own (0 for the position range)
        or the check's ``tolerance``."""
        own = self.kinds[kind].tolerance if kind in self.kinds else None
        return self.tolerance if own is None else own

    def passed_kind(self, kind: str) -> bool:
        """Whether every usage of ``kind`` is at most ``1 + tolerance_of(kind)``."""
        return not np.any(self.over(kind))

    @property
    def passed(self) -> bool:
        """Whether every usage is within its kind's tolerance."""
        return all(self.passed_kind(k) for k in self.window)

    def over(self, kind: str) -> np.ndarray:
        """(N, items): where the usage within an interval exceeds
        ``1 + tolerance_of(kind)``."""
        return self.usage(kind) > 1.0 + self.tolerance_of(kind)

    def worst_entry(self) -> tuple[str, int, int, float]:
        """(kind, interval, item, usage) of the worst usage (among the kinds that fail,
        when some do: a position a hair past its range outranks an effort within the
        tolerance)."""
        failing = [k for k in self.window if not self.passed_kind(k)]
        best = ("", 0, 0, -1.0)
        for kind in failing or list(self.window):
            u = self.usage(kind)
            if u.size:
                j, i = np.unravel_index(int(np.argmax(u)), u.shape)
                if u[j, i] > best[3]:
                    best = (kind, int(j), int(i), float(u[j, i]))
        return best

    def describe(self) -> str:
        """'effort of q2 at 0.312 s: 1.003400' for the worst entry (see
        :func:`format_usage`)."""
        kind, j, i, u = self.worst_entry()
        return (f"{kind} of {self.items[kind][i]} at {self.at_time(kind)[j, i]:.4g} s: "
                f"{format_usage(u)}")

    def limit_usage(self) -> LimitUsage:
        """The joint kinds reduced per joint (the report's and the files' figure)."""
        usage = {k: self.per_item(k) for k in JOINT_KINDS}
        at_time = {}
        for k in JOINT_KINDS:
            flat = self.window[k].reshape(-1, self.window[k].shape[2])
            at_time[k] = self.times.ravel()[np.argmax(flat, axis=0)]
        return LimitUsage(usage, at_time, self.per_interval)


def check_trajectory(traj: Trajectory, limits: Limits, *, problem=None,
                     per_interval: int = PER_INTERVAL,
                     tolerance: float = TOLERANCE) -> Check:
    """Check ``traj`` on the dense grid against every registered kind that applies, and
    the problem's own constraints (``Problem.constraints``).

    Args:
        traj: the trajectory.
        limits: the effective joint limits.
        problem: the problem (kinds that need scenario data read it), or None.
        per_interval: samples per interval beyond the first (even: midpoints included).
        tolerance: the accepted usage above 1.
    """
    grid = dense_grid(traj, per_interval)
    ctx = CheckContext(robot=traj.robot, limits=limits, problem=problem)
    kinds = {name: k for name, k in registered().items() if k.applies(ctx)}
    kinds.update({c.name: c for c in getattr(problem, "constraints", ())})  # a problem's own
    window = {name: grid.window(k.usage(grid.samples, ctx, grid)) for name, k in kinds.items()}
    items = {name: k.items(ctx) for name, k in kinds.items()}
    times = grid.samples.t.reshape(grid.intervals, per_interval + 1)
    return Check(per_interval, tolerance, kinds, items, window, times)
