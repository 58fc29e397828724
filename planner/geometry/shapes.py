"""Collision shapes: obstacles in the base frame and shapes attached to the arm's links.

Every shape is a frozen dataclass validated on construction; a bad value raises
:class:`planner.errors.InputError` whose ``key`` names the field and whose reason says
what is allowed (a file reader adds the file and line). Lengths in metres.

Obstacles (the space they occupy is avoided):

- :class:`Sphere`: ``center``, ``radius``.
- :class:`Box`: ``center``, ``size`` (full edge lengths along the box's own axes) and
  ``rotation`` (``base_R_box``; :meth:`Box.from_rpy` takes roll, pitch, yaw).
- :class:`Capsule`: the points within ``radius`` of the segment ``a``-``b``.
- :class:`HalfSpace`: everything behind the plane through ``point`` whose outward
  ``normal`` points into free space (a table top: normal up; a wall: normal into the
  cell). The normal is stored normalised.

Link shapes (in a frame of the arm, see :class:`LinkCapsule`): capsules and spheres; a
sphere is the capsule whose two end points coincide.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from planner.errors import InputError
from planner.model import rpy_matrix

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


def _vec3(value, key: str, what: str) -> Vec3:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: must be 3 numbers, got {value!r}", key=key) from None
    if arr.shape != (3,):
        raise InputError(f"{what}: must be 3 numbers, got {value!r}", key=key)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: must be finite, got {value!r}", key=key)
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _positive(value, key: str, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what}: must be a number, got {value!r}", key=key) from None
    if not math.isfinite(x) or x <= 0.0:
        raise InputError(f"{what}: must be a positive length [m], got {value!r}", key=key)
    return x


def _label(kind: str, name: str) -> str:
    return f"{kind} '{name}'" if name else kind


def _set(obj, **values) -> None:
    for k, v in values.items():
        object.__setattr__(obj, k, v)


@dataclass(frozen=True)
class Sphere:
    """A sphere obstacle: ``center`` [m] in the base frame, ``radius`` [m] > 0."""

    center: Vec3
    radius: float
    name: str = ""

    def __post_init__(self) -> None:
        what = _label("sphere", self.name)
        _set(self, center=_vec3(self.center, "center", what),
             radius=_positive(self.radius, "radius", what))

    def __iter__(self):
        """``center, radius = sphere``: unpacks like the ``(center, radius)`` pairs that
        scenarios' spheres used to be (center as a (3,) array)."""
        return iter((np.array(self.center), self.radius))


@dataclass(frozen=True)
class Capsule:
    """A capsule obstacle: the points within ``radius`` [m] of the segment ``a``-``b``
    (base frame [m]); ``a == b`` is a sphere."""

    a: Vec3
    b: Vec3
    radius: float
    name: str = ""

    def __post_init__(self) -> None:
        what = _label("capsule", self.name)
        _set(self, a=_vec3(self.a, "a", what), b=_vec3(self.b, "b", what),
             radius=_positive(self.radius, "radius", what))


@dataclass(frozen=True)
class Box:
    """A box obstacle.

    Attributes:
        center: the box's centre in the base frame [m].
        size: full edge lengths along the box's own x, y, z axes [m], each > 0.
        rotation: ``base_R_box``, a proper rotation matrix (rows), default identity.
        name: for messages.
    """

    center: Vec3
    size: Vec3
    rotation: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    name: str = ""

    def __post_init__(self) -> None:
        what = _label("box", self.name)
        size = _vec3(self.size, "size", what)
        if min(size) <= 0.0:
            raise InputError(f"{what}: every edge length must be positive [m], got "
                             f"{list(size)}", key="size")
        try:
            R = np.asarray(self.rotation, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{what}: must be a 3x3 matrix", key="rotation") from None
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise InputError(f"{what}: must be a 3x3 matrix of finite numbers",
                             key="rotation")
        err = float(np.max(np.abs(R.T @ R - np.eye(3))))
        if err > 1e-6 or np.linalg.det(R) < 0.0:
            raise InputError(f"{what}: is not a rotation matrix (R^T R differs from I by "
                             f"{err:.2g}, or det R < 0)", key="rotation")
        # Re-orthonormalise what passed the tolerance, so the distances are exact.
        u, _, vt = np.linalg.svd(R)
        R = u @ vt
        _set(self, center=_vec3(self.center, "center", what), size=size,
             rotation=tuple(tuple(float(x) for x in row) for row in R))

    @classmethod
    def from_rpy(cls, center, size, rpy=(0.0, 0.0, 0.0), name: str = "") -> Box:
        """A box whose orientation is ``Rz(yaw) Ry(pitch) Rx(roll)``, rpy [rad]."""
        r = _vec3(rpy, "rpy", _label("box", name))
        return cls(center, size, tuple(map(tuple, rpy_matrix(*r))), name)

    @property
    def half_size(self) -> np.ndarray:
        return 0.5 * np.array(self.size)

    @property
    def rotation_matrix(self) -> np.ndarray:
        return np.array(self.rotation)


@dataclass(frozen=True)
class HalfSpace:
    """A half-space obstacle: ``{x : normal . (x - point) <= 0}``.

    Attributes:
        point: a point of the boundary plane, base frame [m].
        normal: outward normal (into free space); stored as a unit vector.
        name: for messages.
    """

    point: Vec3
    normal: Vec3
    name: str = ""

    def __post_init__(self) -> None:
        what = _label("half-space", self.name)
        n = np.array(_vec3(self.normal, "normal", what))
        norm = float(np.linalg.norm(n))
        if norm < 1e-9:
            raise InputError(f"{what}: the normal must not be zero", key="normal")
        _set(self, point=_vec3(self.point, "point", what), normal=tuple(map(float, n / norm)))


Obstacle = Sphere | Capsule | Box | HalfSpace


@dataclass(frozen=True)
class Slide:
    """A q-dependent end point: the point moves by ``q[joint] * direction`` in its frame.

    Attributes:
        joint: 0-based joint index (the joint must be prismatic for a physical meaning,
            but any joint variable is accepted).
        direction: direction in the shape's frame (a unit vector for a DH quill).
    """

    joint: int
    direction: Vec3 = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        if not isinstance(self.joint, int | np.integer) or self.joint < 0:
            raise InputError(f"slide: joint must be a joint index >= 0, got {self.joint!r}",
                             key="joint")
        _set(self, joint=int(self.joint),
             direction=_vec3(self.direction, "direction", "slide"))


@dataclass(frozen=True)
class LinkCapsule:
    """A capsule attached to the arm.

    End point ``a`` is ``a + q[a_slide.joint] * a_slide.direction`` when ``a_slide`` is
    set (likewise ``b``), in frame ``frame`` (0 = base, i = DH frame i); the capsule is
    the points within ``radius`` of the segment between the end points.

    Attributes:
        link: the body the shape belongs to (0 = base, i = the link moved by joint i);
            it decides which pairs are adjacent for self-collision.
        a, b: end points in frame ``frame`` [m] (equal: a sphere).
        radius: [m] > 0.
        frame: the frame the points are given in; None means ``link``.
        a_slide, b_slide: optional q-dependent parts of the end points.
        name: used in the names of the clearances.
    """

    link: int
    a: Vec3
    b: Vec3
    radius: float
    frame: int | None = None
    a_slide: Slide | None = None
    b_slide: Slide | None = None
    name: str = ""

    def __post_init__(self) -> None:
        what = _label("link shape", self.name)
        if not isinstance(self.link, int | np.integer) or self.link < 0:
            raise InputError(f"{what}: link must be a link index >= 0 (0 = base), got "
                             f"{self.link!r}", key="link")
        frame = self.link if self.frame is None else self.frame
        if not isinstance(frame, int | np.integer) or frame < 0:
            raise InputError(f"{what}: frame must be a frame index >= 0, got {frame!r}",
                             key="frame")
        _set(self, link=int(self.link), frame=int(frame), a=_vec3(self.a, "a", what),
             b=_vec3(self.b, "b", what), radius=_positive(self.radius, "radius", what))

    def check_model(self, n: int) -> None:
        """Raise InputError if the shape refers to a frame or joint beyond ``n`` joints."""
        what = _label("link shape", self.name)
        if self.link > n:
            raise InputError(f"{what}: link {self.link} does not exist (links 0..{n})",
                             key="link")
        if self.frame > n:
            raise InputError(f"{what}: frame {self.frame} does not exist (frames 0..{n})",
                             key="frame")
        for key, s in (("a_slide", self.a_slide), ("b_slide", self.b_slide)):
            if s is not None and s.joint >= n:
                raise InputError(f"{what}: slide joint {s.joint} does not exist "
                                 f"(joints 0..{n - 1})", key=key)


def link_sphere(link: int, center, radius: float, frame: int | None = None,
                name: str = "") -> LinkCapsule:
    """A sphere attached to the arm: the capsule whose end points are both ``center``."""
    return LinkCapsule(link, center, center, radius, frame=frame, name=name)


_OBSTACLE_KEYS = {
    "sphere": ("center", "radius"),
    "box": ("center", "size", "rpy", "rotation"),
    "capsule": ("a", "b", "radius"),
    "half-space": ("point", "normal"),
}


def obstacle_from_mapping(data, key: str = "obstacle") -> Obstacle:
    """An obstacle from a plain mapping (as read from YAML), its kind told by its keys.

    ``{center, radius}`` a sphere; ``{center, size, rpy | rotation}`` a box (rpy [rad],
    default no rotation); ``{a, b, radius}`` a capsule; ``{point, normal}`` a
    half-space; each with an optional ``name``.

    Args:
        data: the mapping.
        key: its dotted path, prefixed to the key of every error (``obstacles[2]``).

    Raises:
        InputError: not a mapping, an unknown or missing key, or a bad value.
    """
    if not isinstance(data, dict):
        raise InputError("an obstacle must be a mapping such as {center: [x, y, z], "
                         "radius: r}", key=key)
    fields = set(data) - {"name"}
    name = str(data.get("name", ""))
    if "size" in fields:
        kind = "box"
    elif "normal" in fields or "point" in fields:
        kind = "half-space"
    elif "a" in fields or "b" in fields:
        kind = "capsule"
    else:
        kind = "sphere"
    allowed = _OBSTACLE_KEYS[kind]
    unknown = sorted(fields - set(allowed))
    if unknown:
        wrong = str(unknown[0])
        # a near miss of this kind's keys first, then of any kind's ('centre', 'normall')
        every = [k for keys in _OBSTACLE_KEYS.values() for k in keys]
        close = (difflib.get_close_matches(wrong, [*allowed, "name"], n=1, cutoff=0.6)
                 or difflib.get_close_matches(wrong, list(dict.fromkeys(every)), n=1,
                                              cutoff=0.6))
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError(f"unknown key for a {kind}{hint} (allowed: {', '.join(allowed)}, "
                         "name)", key=f"{key}.{wrong}")
    required = {"box": ("center", "size")}.get(kind, allowed)
    for k in required:
        if k not in data:
            raise InputError(f"a {kind} needs '{k}' (keys: {', '.join(allowed)}, name)",
                             key=f"{key}.{k}")
    try:
        if kind == "sphere":
            return Sphere(data["center"], data["radius"], name)
        if kind == "capsule":
            return Capsule(data["a"], data["b"], data["radius"], name)
        if kind == "half-space":
            return HalfSpace(data["point"], data["normal"], name)
        if "rpy" in data and "rotation" in data:
            raise InputError("give the orientation as rpy or as rotation, not both",
                             key="rotation")
        if "rotation" in data:
            return Box(data["center"], data["size"], data["rotation"], name)
        return Box.from_rpy(data["center"], data["size"], data.get("rpy", (0, 0, 0)), name)
    except InputError as err:
        raise InputError(err.reason, key=f"{key}.{err.key}" if err.key else key) from None
