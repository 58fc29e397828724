"""Joint limits in force for one problem: the model's limits times the problem's scales."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model import RobotModel
from planner.options import exact, option

KINDS = ("position", "velocity", "acceleration", "effort")


@dataclass(frozen=True)
class LimitScales:
    """Fractions of the model's limits that a problem plans under, each in (0, 1].

    Attributes:
        velocity_scale, acceleration_scale, effort_scale: factors on the model's
            velocity, acceleration and effort limits.
    """

    velocity_scale: float = option(1.0, key="limits.velocity_scale", positive=True, high=1.0)
    acceleration_scale: float = option(1.0, key="limits.acceleration_scale", positive=True,
                                       high=1.0)
    effort_scale: float = option(1.0, key="limits.effort_scale", positive=True, high=1.0)


@dataclass(frozen=True, eq=False)
class Limits:
    """Bounds per joint, each shape (n,).

    Attributes:
        lower, upper: position bounds [rad or m].
        velocity: |qd| bounds [rad/s or m/s].
        acceleration: |qdd| bounds [rad/s^2 or m/s^2], +inf where there is none.
        effort: |tau| bounds [N m or N].
        scales: the scales these bounds were derived with from a model's limits
            (:meth:`from_model`), or None for bounds given directly.
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    effort: np.ndarray
    scales: LimitScales | None = None

    @classmethod
    def from_model(
        cls,
        model: RobotModel,
        scales: LimitScales | None = None,
        *,
        velocity_scale: float | None = None,
        acceleration_scale: float | None = None,
        effort_scale: float | None = None,
    ) -> Limits:
        """The model's limits, velocity, acceleration and effort scaled by ``scales``
        (or by the keyword factors, each 1 when not given)."""
        if scales is None:
            given = {"velocity_scale": velocity_scale, "acceleration_scale": acceleration_scale,
                     "effort_scale": effort_scale}
            scales = LimitScales(**{k: v for k, v in given.items() if v is not None})
        return cls(
            lower=model.lower(),
            upper=model.upper(),
            velocity=model.velocity_limits() * scales.velocity_scale,
            acceleration=model.acceleration_limits() * scales.acceleration_scale,
            effort=model.effort_limits() * scales.effort_scale,
            scales=scales,
        )

    @property
    def n(self) -> int:
        return int(self.lower.shape[0])

    def contains(self, q: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Per joint: is q (shape (n,)) within [lower - tol, upper + tol]?"""
        return (q >= self.lower - tol) & (q <= self.upper + tol)

    def per_joint(self, joint_names: tuple[str, ...]) -> dict[str, dict[str, float]]:
        """{joint: {'lower', 'upper', 'velocity', 'acceleration', 'effort'}} [SI units];
        an acceleration without a bound is +inf."""
        return {name: {"lower": float(self.lower[j]), "upper": float(self.upper[j]),
                       "velocity": float(self.velocity[j]),
                       "acceleration": float(self.acceleration[j]),
                       "effort": float(self.effort[j])}
                for j, name in enumerate(joint_names)}


POSITION_TOLERANCE = 1e-9  # [rad or m]


def position_violation(q: np.ndarray, model: RobotModel, limits: Limits) -> tuple[int, str] | None:
    """The first joint whose position ``q[j]`` (shape (n,)) leaves its range, as
    (j, a sentence naming the joint, the value and the range), or None.

    Positions at most :data:`POSITION_TOLERANCE` past a bound count as inside: they are
    the bound written with rounding (readers clip them onto it).
    """
    tol = np.full(len(model.joints), POSITION_TOLERANCE)
    for j, joint in enumerate(model.joints):
        lo, hi = limits.lower[j], limits.upper[j]
        if not lo - tol[j] <= q[j] <= hi + tol[j]:
            unit = "rad" if joint.is_revolute else "m"
            excess = float(lo - q[j] if q[j] < lo else q[j] - hi)
            return j, (f"joint {joint.name} = {exact(q[j])} {unit} is outside its range "
                       f"[{exact(lo)}, {exact(hi)}] {unit} (by {excess:.3g} {unit}; "
                       f"{tol[j]:g} is accepted and clipped)")
    return None


def velocity_violation(qd: np.ndarray, model: RobotModel, limits: Limits
                       ) -> tuple[int, str] | None:
    """The first joint whose velocity ``qd[j]`` (shape (n,)) exceeds its limit in force
    (to 1e-9 relative), as (j, a sentence), or None."""
    for j, joint in enumerate(model.joints):
        if abs(qd[j]) > limits.velocity[j] * (1 + 1e-9):
            unit = "rad/s" if joint.is_revolute else "m/s"
            return j, (f"joint {joint.name} velocity {qd[j]:g} {unit} exceeds its limit "
                       f"{limits.velocity[j]:g} {unit} (after velocity_scale); a target's velocity "
                       "must be within the velocity limit")
    return None
