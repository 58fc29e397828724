"""Scales of the decision variables and constraints, from the model's nominal limits.

The NLP works with ``q / q_scale``, ``qd / qd_scale`` and ``qdd / qdd_scale`` and with
efforts ``tau / tau_scale``, so that every variable and every constraint is of order one
whatever the joint type (rad or m) and size. The scales are constants of a model (the
limits in force for one problem enter only as bounds), so that one built NLP serves every
problem on that model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model import RobotModel, range_scale

# A joint without an acceleration limit is scaled by the acceleration that reaches its
# velocity limit within this time [s] when that is less than what its effort gives.
_RISE_TIME = 0.05


@dataclass(frozen=True, eq=False)
class Scales:
    """Per-joint scales, each shape (n,).

    Attributes:
        q: positions [rad or m] (half the joint range).
        qd: velocities [rad/s or m/s] (the velocity limit).
        qdd: accelerations [rad/s^2 or m/s^2] (the acceleration limit, or an estimate
            of what the effort limit gives when the model sets none).
        tau: efforts [N m or N] (the effort limit).
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray

    @property
    def point(self) -> np.ndarray:
        """Scales of one point's stacked (q, qd, qdd), shape (3 n,)."""
        return np.concatenate([self.q, self.qd, self.qdd])


def model_scales(model: RobotModel, mass_diagonal: np.ndarray) -> Scales:
    """The scales of ``model``.

    Args:
        model: the robot model.
        mass_diagonal: diagonal of the mass matrix at a typical configuration, shape (n,)
            [kg m^2 or kg], used where a joint has no acceleration limit.
    """
    half_range = range_scale(model.lower(), model.upper())  # pi: a continuous joint
    velocity = model.velocity_limits()
    effort = model.effort_limits()
    accel = model.acceleration_limits()
    by_effort = effort / np.maximum(mass_diagonal, 1e-9)
    estimate = np.minimum(by_effort, velocity / _RISE_TIME)
    qdd = np.where(np.isfinite(accel), accel, estimate)
    return Scales(q=np.maximum(half_range, 1e-3), qd=velocity, qdd=qdd, tau=effort)
