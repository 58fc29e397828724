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





COLLISION_OPACITY = 0.18


def link_shape_commands(model) -> list:
    """The model's collision shapes (as the planner uses them), each under the path of
    the frame it is given in, so the animation moves them with the arm. A shape whose
    end slides with a prismatic joint (a quill) is drawn as its two end spheres: the
    fixed one in its frame, the sliding one at the origin of the frame the joint moves
    (where the default quill ends); the capsule between them changes length with q."""
    from planner.geometry import model_link_shapes
    from planner.viz.scene import COLORS, frame_path

    material = g.MeshPhongMaterial(color=COLORS["obstacle"], opacity=COLLISION_OPACITY,
                                   transparent=True)
    out = []
    for k, s in enumerate(model_link_shapes(model)):
        name = f"collision_{k}"
        if s.a_slide is None and s.b_slide is None:
            out += capsule_commands(frame_path(s.frame).append(name), s.a, s.b, s.radius,
                                    material)
            continue
        fixed, slide = (s.a, s.b_slide) if s.b_slide is not None else (s.b, s.a_slide)
        T = np.eye(4)
        T[:3, 3] = fixed
        out += placed(frame_path(s.frame).append(name).append("fixed_end"),
                      g.Sphere(s.radius), material, T)
        out += placed(frame_path(slide.joint + 1).append(name).append("sliding_end"),
                      g.Sphere(s.radius), material, np.eye(4))
    return out
__all__ = ["capsule_commands", "link_shape_commands", "obstacle_commands"]
