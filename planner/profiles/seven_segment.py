r"""The minimum-time rest-to-rest motion of one axis under velocity, acceleration and jerk
limits: the classic seven-segment (jerk-limited, "S-curve") profile, in closed form.

The axis moves a distance ``D`` from rest (zero velocity and acceleration) to rest under
``|v| <= V``, ``|a| <= A``, ``|j| <= J``. The time-optimal jerk is bang-zero-bang in
seven phases

.. math:: j = (+J, 0, -J, 0, -J, 0, +J) \cdot \operatorname{sign} D

of durations ``(T_j, T_a, T_j, T_v, T_j, T_a, T_j)``: the acceleration ramps to its peak
in ``T_j``, holds for ``T_a``, ramps down; the velocity cruises for ``T_v``; the
deceleration mirrors the acceleration. To reach a speed ``v`` from rest,

- if ``v J >= A^2`` the acceleration reaches ``A``: ``T_j = A / J``, ``T_a = v / A - A / J``;
- otherwise it peaks at ``sqrt(v J)``: ``T_j = sqrt(v / J)``, ``T_a = 0``;

covering ``d(v) = v (2 T_j + T_a) / 2``. The peak speed is ``V`` when ``2 d(V) <= |D|``
(then ``T_v = (|D| - 2 d(V)) / V``), and otherwise the root of ``2 d(v) = |D|`` with
``T_v = 0``: ``v = (|D| \sqrt J / 2)^{2/3}`` when that is at most ``A^2 / J``, else
``v = (-A^2/J + \sqrt{A^4/J^2 + 4 A |D|}) / 2``. These cover the four cases (both
limits reached, the velocity limit not reached, the acceleration limit not reached,
neither).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SevenSegment:
    """A seven-segment profile starting at position ``start`` at t = 0.

    Attributes:
        start: initial position [rad or m].
        distance: signed displacement D [rad or m].
        durations: the seven phase durations [s], shape (7,) (some may be 0).
        jerks: the jerk of each phase [rad/s^3 or m/s^3], shape (7,).
        peak_velocity: the largest |v| reached [rad/s or m/s].
        peak_acceleration: the largest |a| reached [rad/s^2 or m/s^2].
    """

    start: float
    distance: float
    durations: np.ndarray
    jerks: np.ndarray
    peak_velocity: float
    peak_acceleration: float

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(np.sum(self.durations))

    @property
    def switch_times(self) -> np.ndarray:
        """Start time of each phase and the end, shape (8,)."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    def _phase_starts(self) -> np.ndarray:
        """(p, v, a) at the start of each phase and at the end, shape (8, 3), exact."""
        out = np.zeros((8, 3))
        out[0] = (self.start, 0.0, 0.0)
        for k, (h, j) in enumerate(zip(self.durations, self.jerks, strict=True)):
            p, v, a = out[k]
            out[k + 1] = (p + v * h + a * h**2 / 2 + j * h**3 / 6,
                          v + a * h + j * h**2 / 2, a + j * h)
        return out

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration and jerk at times ``t`` [s] (clipped to
        [0, duration]), each of shape (N,). At a switch time the jerk is the new
        phase's."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), 0.0, self.duration)
        starts = self.switch_times
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, 6)
        state = self._phase_starts()
        p0, v0, a0 = state[k].T
        j = self.jerks[k]
        tau = t - starts[k]
        p = p0 + v0 * tau + a0 * tau**2 / 2 + j * tau**3 / 6
        v = v0 + a0 * tau + j * tau**2 / 2
        a = a0 + j * tau
        at_end = t >= self.duration
        p = np.where(at_end, self.start + self.distance, p)
        v = np.where(at_end, 0.0, v)
        a = np.where(at_end, 0.0, a)
        return p, v, a, np.where(at_end, 0.0, j)


def _accel_phase(v: float, A: float, J: float) -> tuple[float, float]:
    """(T_j, T_a) of the fastest rise from rest to speed v."""
    if v * J >= A * A:
        return A / J, v / A - A / J
    return float(np.sqrt(v / J)), 0.0


def seven_segment(distance: float, velocity: float, acceleration: float, jerk: float,
                  start: float = 0.0) -> SevenSegment:
    """The time-optimal rest-to-rest profile over ``distance`` (see the module docstring).

    Args:
        distance: signed displacement D [rad or m].
        velocity, acceleration, jerk: the bounds V, A, J (> 0, finite).
        start: initial position [rad or m].

    Raises:
        ValueError: a bound that is not a finite positive number, or a non-finite D.
    """
    D, V, A, J = (float(x) for x in (distance, velocity, acceleration, jerk))
    for name, x in (("velocity", V), ("acceleration", A), ("jerk", J)):
        if not (np.isfinite(x) and x > 0):
            raise ValueError(f"{name} bound must be a finite positive number, got {x}")
    if not np.isfinite(D):
        raise ValueError(f"distance must be finite, got {D}")
    L = abs(D)
    sign = 1.0 if D >= 0 else -1.0
    tj, ta = _accel_phase(V, A, J)
    if L == 0.0:
        return SevenSegment(start, D, np.zeros(7), np.zeros(7), 0.0, 0.0)
    if V * (2 * tj + ta) <= L:  # the velocity limit is reached
        v = V
        tv = (L - V * (2 * tj + ta)) / V
    else:
        tv = 0.0
        v = (L * np.sqrt(J) / 2) ** (2.0 / 3.0)
        if v * J >= A * A:  # the acceleration limit is reached on the way
            r = A * A / J
            v = (-r + np.sqrt(r * r + 4 * A * L)) / 2
        tj, ta = _accel_phase(v, A, J)
    durations = np.array([tj, ta, tj, tv, tj, ta, tj])
    jerks = sign * J * np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])
    return SevenSegment(start, D, durations, jerks, float(v), float(J * tj))
