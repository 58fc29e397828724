"""Obstacles and link collision shapes as meshcat solids: spheres, boxes, capsules (a
cylinder and two spheres) and half-spaces (a thin square plate on the boundary plane)."""

from __future__ import annotations

import meshcat.geometry as g
import numpy as np
from meshcat.path import Path

from planner.geometry.shapes import Box, Capsule, HalfSpace, Sphere
from planner.viz.scene import placed

PLATE = (2.0, 0.004)  # half-space plate: edge length and thickness [m]


def _frame_y_along(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A placement whose origin is the midpoint of a-b and whose y axis points along it
    (meshcat's cylinders lie along y)."""
    T = np.eye(4)
    T[:3, 3] = 0.5 * (a + b)
    d = b - a
    length = float(np.linalg.norm(d))
    if length < 1e-12:
        return T
    y = d / length
    helper = np.eye(3)[int(np.argmin(np.abs(y)))]
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    T[:3, :3] = np.column_stack([x, y, np.cross(x, y)])
    return T


def capsule_commands(path: Path, a, b, radius: float, material) -> list:
    """A capsule: a cylinder between the end points and a sphere at each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    out = []
    for k, p in enumerate((a, b)):
        T = np.eye(4)
        T[:3, 3] = p
        out += placed(path.append(f"end_{k}"), g.Sphere(float(radius)), material, T)
    length = float(np.linalg.norm(b - a))
    if length > 1e-9:
        out += placed(path.append("body"), g.Cylinder(length, float(radius)), material,
                      _frame_y_along(a, b))
    return out


def obstacle_commands(path: Path, obstacle, material) -> list:
    """The commands drawing one obstacle at ``path`` (base frame)."""
    if isinstance(obstacle, Sphere):
        T = np.eye(4)
        T[:3, 3] = obstacle.center
        return placed(path, g.Sphere(obstacle.radius), material, T)
    if isinstance(obstacle, Capsule):
        return capsule_commands(path, obstacle.a, obstacle.b, obstacle.radius, material)
    if isinstance(obstacle, Box):
        T = np.eye(4)
        T[:3, :3] = obstacle.rotation_matrix
        T[:3, 3] = obstacle.center
        return placed(path, g.Box(list(obstacle.size)), material, T)
    assert isinstance(obstacle, HalfSpace)
    n = np.asarray(obstacle.normal)
    T = _frame_y_along(np.zeros(3), n)  # y along the normal
    T[:3, 3] = np.asarray(obstacle.point) - 0.5 * PLATE[1] * n
    return placed(path, g.Box([PLATE[0], PLATE[1], PLATE[0]]), material, T)


__all__ = ["capsule_commands", "obstacle_commands"]
