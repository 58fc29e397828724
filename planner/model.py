"""Robot model files: validated, frozen descriptions of serial DH chains.

A model file (YAML) lists the joints of a serial chain of revolute and prismatic joints
in standard (distal) Denavit-Hartenberg convention,
``parent_T_child = Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`` for a revolute joint and
``Rz(theta) Tz(d + q) Tx(a) Rx(alpha)`` for a prismatic one. Link ``i`` carries frame
``i`` at its distal end; its centre of mass and inertia are given in that frame. See
``docs/model-format.md`` for every key; :func:`planner.io.load_model` reads one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

JOINT_TYPES = ("revolute", "prismatic")
AXES = ("x", "y", "z", "-x", "-y", "-z")
# Coulomb friction's sign(qd) is smoothed as tanh(qd / w) with this default width w
# [rad/s or m/s]: 99 % of the friction at 2.6 w (see docs/model-format.md).
COULOMB_WIDTH = 0.05


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint.

    Attributes:
        lower, upper: position range [rad or m].
        velocity: |qd| bound [rad/s or m/s].
        acceleration: |qdd| bound [rad/s^2 or m/s^2], or None for no bound.
        effort: |tau| bound [N m or N].
        jerk: |qddd| bound [rad/s^3 or m/s^3], or None for no bound.
        effort_rate: |d tau/dt| bound [N m/s or N/s], or None for no bound.
    """

    lower: float
    upper: float
    velocity: float
    acceleration: float | None
    effort: float
    jerk: float | None = None
    effort_rate: float | None = None


@dataclass(frozen=True)
class Joint:
    """One joint and the link it moves.

    Attributes:
        name: joint name (a CSV column suffix).
        type: 'revolute' or 'prismatic'.
        a, alpha, d, theta: DH constants [m, rad, m, rad]; the joint variable adds to
            theta (revolute) or d (prismatic).
        limits: the joint's limits.
        mass: link mass [kg].
        com: centre of mass in the link frame [m], shape (3,).
        inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass, in the link
            frame [kg m^2].
        viscous: viscous friction [N m s/rad or N s/m].
        coulomb: Coulomb friction [N m or N], applied as ``coulomb * tanh(qd / coulomb_width)``
            (:func:`planner.dynamics.coulomb_term`).
        coulomb_width: velocity width of the smooth sign of Coulomb friction [rad/s or
            m/s].
        armature: rotor inertia reflected to the joint [kg m^2 or kg].
    """

    name: str
    type: str
    a: float
    alpha: float
    d: float
    theta: float
    limits: JointLimits
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    viscous: float = 0.0
    coulomb: float = 0.0
    armature: float = 0.0
    coulomb_width: float = COULOMB_WIDTH

    @property
    def is_revolute(self) -> bool:
        return self.type == "revolute"

    @property
    def inertia_matrix(self) -> np.ndarray:
        """Inertia about the centre of mass as a (3, 3) matrix [kg m^2]."""
        return inertia_matrix(self.inertia)


@dataclass(frozen=True)
class Payload:
    """A point mass carried by the tool.

    Attributes:
        mass: [kg].
        position: in the tool frame [m], shape (3,).
    """

    mass: float = 0.0
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LinkShape:
    """A collision shape given in a model file, in the frame of the link it belongs to.

    Attributes:
        link: the link (1..n: the link joint ``link`` moves).
        a, b: end points of the capsule's segment in frame ``link`` [m] (equal: a sphere).
        radius: [m] > 0.
        name: used in messages ('' gives 'link 2 shape 1').
    """

    link: int
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float
    name: str = ""


@dataclass(frozen=True)
class Collision:
    """A model's collision geometry (see ``docs/model-format.md``).

    Attributes:
        radius: one capsule radius [m] for the default shapes of every link, or None
            for the radii derived from the links' masses and inertias.
        radii: ((link, radius), ...) per-link radii of the default shapes, overriding
            ``radius``.
        shapes: shapes given per joint; a link with shapes given has no default shape.
        allowed_pairs: link index pairs (0 = base) that may touch: no self-collision
            check between them.
    """

    radius: float | None = None
    radii: tuple[tuple[int, float], ...] = ()
    shapes: tuple[LinkShape, ...] = ()
    allowed_pairs: tuple[tuple[int, int], ...] = ()


@dataclass(frozen=True)
class RobotModel:
    """A validated robot model.

    Attributes:
        name: robot name.
        joints: the joints from base to tool.
        gravity: gravity vector in the base frame [m/s^2], shape (3,).
        tool_offset: last-frame-to-tool transform, (4, 4) as nested tuples.
        tool_axis: axis of the tool frame that points along the tool ('x', '-z', ...).
        payload: the carried point mass.
        source: file the model was read from ('' when built in code).
        file_hash: sha256 of that file's bytes ('' when built in code).
        description: free text (where the numbers come from).
        collision: the collision geometry (default: capsules around the DH skeleton).
    """

    name: str
    joints: tuple[Joint, ...]
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    tool_offset: tuple[tuple[float, ...], ...] = field(
        default_factory=lambda: tuple(tuple(r) for r in np.eye(4))
    )
    tool_axis: str = "z"
    payload: Payload = field(default_factory=Payload)
    source: str = ""
    file_hash: str = ""
    description: str = ""
    collision: Collision = field(default_factory=Collision)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def tool_axis_vector(self) -> np.ndarray:
        """Unit vector of the approach axis in the tool frame, shape (3,)."""
        sign = -1.0 if self.tool_axis.startswith("-") else 1.0
        v = np.zeros(3)
        v["xyz".index(self.tool_axis[-1])] = sign
        return v

    def lower(self) -> np.ndarray:
        return np.array([j.limits.lower for j in self.joints])

    def upper(self) -> np.ndarray:
        return np.array([j.limits.upper for j in self.joints])

    def velocity_limits(self) -> np.ndarray:
        return np.array([j.limits.velocity for j in self.joints])

    def acceleration_limits(self) -> np.ndarray:
        """Acceleration bounds, +inf where a joint gives none, shape (n,)."""
        return np.array([
            np.inf if j.limits.acceleration is None else j.limits.acceleration
            for j in self.joints
        ])

    def effort_limits(self) -> np.ndarray:
        return np.array([j.limits.effort for j in self.joints])

    def jerk_limits(self) -> np.ndarray:
        """Jerk bounds, +inf where a joint gives none, shape (n,)."""
        return np.array([np.inf if j.limits.jerk is None else j.limits.jerk
                         for j in self.joints])

    def effort_rate_limits(self) -> np.ndarray:
        """Effort-rate bounds, +inf where a joint gives none, shape (n,)."""
        return np.array([np.inf if j.limits.effort_rate is None else j.limits.effort_rate
                         for j in self.joints])


def inertia_matrix(six: tuple[float, ...]) -> np.ndarray:
    """(3, 3) inertia matrix from [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]."""
    ixx, iyy, izz, ixy, ixz, iyz = six
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def __getattr__(name: str):
    """``planner.model.load_model``, kept for older scripts: the reader lives in
    :mod:`planner.io` (this module, part of the core, does not import it up front)."""
    if name == "load_model":
        from planner.io.model_file import load_model

        return load_model
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
