"""Joint limits in force for one problem: the model's limits times the problem's scales."""

from __future__ import annotations

import dataclasses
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


@dataclass(frozen=True)
class RateLimits:
    """Jerk and effort-rate limits of a problem, beside or instead of the model's.

    Attributes:
        jerk: |qddd| bound per joint [rad/s^3 or m/s^3], replacing the model's
            ``limits.jerk``; None: the model's.
        jerk_scale: factor in (0, 1] on the jerk limits in force.
        effort_rate: |d tau/dt| bound per joint [N m/s or N/s], replacing the model's
            ``limits.effort_rate``; None: the model's.
        effort_rate_scale: factor in (0, 1] on the effort-rate limits in force.
    """

    jerk: tuple[float, ...] | None = option(None, kind=tuple, key="limits.jerk",
                                            positive=True, optional=True)
    jerk_scale: float = option(1.0, key="limits.jerk_scale", positive=True, high=1.0)
    effort_rate: tuple[float, ...] | None = option(None, kind=tuple, key="limits.effort_rate",
                                                   positive=True, optional=True)
    effort_rate_scale: float = option(1.0, key="limits.effort_rate_scale", positive=True,
                                      high=1.0)

    def effective(self, model: RobotModel) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(jerk, effort_rate) in force, each shape (n,) with +inf where a joint has no
        bound, or None when no joint has one."""
        out = []
        for given, of_model, scale in ((self.jerk, model.jerk_limits(), self.jerk_scale),
                                       (self.effort_rate, model.effort_rate_limits(),
                                        self.effort_rate_scale)):
            bound = (np.asarray(given, float) if given is not None else of_model) * scale
            out.append(bound if np.any(np.isfinite(bound)) else None)
        return out[0], out[1]


@dataclass(frozen=True)
class ToolTilt:
    """The tool's approach axis stays within ``angle`` of ``axis`` for the whole motion.

    Attributes:
        axis: a direction in the base frame (normalised when used), shape (3,).
        angle: the largest angle between the approach axis and ``axis`` [rad].
    """

    axis: tuple[float, float, float] = (0.0, 0.0, -1.0)
    angle: float = option(0.2, key="limits.tool_tilt.angle", positive=True, high=np.pi)

    @property
    def unit_axis(self) -> np.ndarray:
        a = np.asarray(self.axis, float)
        return a / np.linalg.norm(a)


@dataclass(frozen=True)
class ToolLimits:
    """Limits on the tool frame's motion (:mod:`planner.constraints.tool_speed` and
    :mod:`planner.constraints.tool_tilt`).

    Attributes:
        tool_speed: bound of the speed of the tool frame's origin [m/s], or None.
        tool_tilt: bound of the approach axis's tilt, or None.
    """

    tool_speed: float | None = option(None, kind=float, key="limits.tool_speed", positive=True,
                                      high=100.0, optional=True)
    tool_tilt: ToolTilt | None = None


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
        jerk: |qddd| bounds [rad/s^3 or m/s^3], +inf where a joint has none; None when
            no joint has one (then the motion is planned without jerk limits).
        effort_rate: |d tau/dt| bounds [N m/s or N/s], likewise.
        rates: the jerk and effort-rate settings these were derived with, or None.
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    effort: np.ndarray
    scales: LimitScales | None = None
    jerk: np.ndarray | None = None
    effort_rate: np.ndarray | None = None
    rates: RateLimits | None = None

    @classmethod
    def from_model(
        cls,
        model: RobotModel,
        scales: LimitScales | None = None,
        *,
        velocity_scale: float | None = None,
        acceleration_scale: float | None = None,
        effort_scale: float | None = None,
        rates: RateLimits | None = None,
    ) -> Limits:
        """The model's limits, velocity, acceleration and effort scaled by ``scales``
        (or by the keyword factors, each 1 when not given); jerk and effort rate from
        ``rates`` (default: the model's, unscaled)."""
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
            **_rate_fields(model, rates),
        )

    @property
    def has_rates(self) -> bool:
        """Whether a jerk or effort-rate limit is in force."""
        return self.jerk is not None or self.effort_rate is not None

    @property
    def n(self) -> int:
        return int(self.lower.shape[0])

    def contains(self, q: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Per joint: is q (shape (n,)) within [lower - tol, upper + tol]?"""
        return (q >= self.lower - tol) & (q <= self.upper + tol)

    def per_joint(self, joint_names: tuple[str, ...]) -> dict[str, dict[str, float]]:
        """{joint: {'lower', 'upper', 'velocity', 'acceleration', 'effort'}} [SI units],
        with 'jerk' and 'effort_rate' when such limits are in force; a limit without a
        bound is +inf."""
        return {name: {"lower": float(self.lower[j]), "upper": float(self.upper[j]),
                       "velocity": float(self.velocity[j]),
                       "acceleration": float(self.acceleration[j]),
                       "effort": float(self.effort[j]),
                       **{k: float(getattr(self, k)[j]) for k in ("jerk", "effort_rate")
                          if getattr(self, k) is not None}}
                for j, name in enumerate(joint_names)}

    def scale_dict(self) -> dict[str, float] | None:
        """The scales these limits were derived with, by key (jerk and effort-rate
        scales only when such a limit is in force), or None."""
        if self.scales is None:
            return None
        out = dataclasses.asdict(self.scales)
        if self.has_rates:
            rates = self.rates or RateLimits()
            out.update(jerk_scale=rates.jerk_scale, effort_rate_scale=rates.effort_rate_scale)
        return out


def _rate_fields(model: RobotModel, rates: RateLimits | None) -> dict:
    jerk, effort_rate = (rates or RateLimits()).effective(model)
    return {"jerk": jerk, "effort_rate": effort_rate,
            "rates": rates if jerk is not None or effort_rate is not None else None}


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
