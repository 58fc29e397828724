"""coal, the reference for the signed distances: the project's shapes as coal's."""

from __future__ import annotations

import coal
import numpy as np

from planner.geometry import Box, Capsule, Sphere


def _frame_along(axis: np.ndarray) -> np.ndarray:
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def coal_geometry(shape):
    """(coal geometry, its placement) for one of the project's shapes."""
    if isinstance(shape, Capsule):
        a, b = np.array(shape.a), np.array(shape.b)
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            return coal.Sphere(shape.radius), coal.Transform3s(np.eye(3), a)
        return (coal.Capsule(shape.radius, length),
                coal.Transform3s(_frame_along(b - a), 0.5 * (a + b)))
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius), coal.Transform3s(np.eye(3), np.array(shape.center))
    if isinstance(shape, Box):
        return (coal.Box(*shape.size),
                coal.Transform3s(shape.rotation_matrix, np.array(shape.center)))
    n = np.array(shape.normal)
    return coal.Halfspace(n, float(n @ np.array(shape.point))), coal.Transform3s()


def coal_distance(first, second) -> float:
    g1, t1 = coal_geometry(first)
    g2, t2 = coal_geometry(second)
    request = coal.DistanceRequest()
    result = coal.DistanceResult()
    return float(coal.distance(g1, t1, g2, t2, request, result))
