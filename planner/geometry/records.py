"""Obstacles as plain mappings (the scenario's keys, for ``trajectory.json``) and short
descriptions (for ``planner check`` and ``planner info``)."""

from __future__ import annotations

import numpy as np

from planner.geometry.shapes import Box, Capsule, HalfSpace, LinkCapsule, Obstacle, Sphere


def obstacle_mapping(obstacle: Obstacle) -> dict:
    """The obstacle in the scenario file's keys (``obstacle_from_mapping`` reads it back);
    a box's orientation is given as its ``rotation`` matrix."""
    if isinstance(obstacle, Sphere):
        out = {"center": list(obstacle.center), "radius": obstacle.radius}
    elif isinstance(obstacle, Capsule):
        out = {"a": list(obstacle.a), "b": list(obstacle.b), "radius": obstacle.radius}
    elif isinstance(obstacle, Box):
        out = {"center": list(obstacle.center), "size": list(obstacle.size),
               "rotation": [list(r) for r in obstacle.rotation]}
    else:
        out = {"point": list(obstacle.point), "normal": list(obstacle.normal)}
    if obstacle.name:
        out["name"] = obstacle.name
    return out


def _v(x) -> str:
    return "[" + ", ".join(f"{float(c):.4g}" for c in x) + "]"


def describe_obstacle(obstacle: Obstacle) -> str:
    """One line: ``box 'fixture' center [0.4, 0, 0.05] size [0.2, 0.1, 0.1]``."""
    kind = type(obstacle).__name__.lower().replace("halfspace", "half-space")
    name = f" '{obstacle.name}'" if obstacle.name else ""
    if isinstance(obstacle, Sphere):
        body = f"center {_v(obstacle.center)} radius {obstacle.radius:.4g}"
    elif isinstance(obstacle, Capsule):
        body = f"a {_v(obstacle.a)} b {_v(obstacle.b)} radius {obstacle.radius:.4g}"
    elif isinstance(obstacle, Box):
        body = f"center {_v(obstacle.center)} size {_v(obstacle.size)}"
    else:
        body = f"point {_v(obstacle.point)} normal {_v(obstacle.normal)}"
    return f"{kind}{name} {body} m"


def describe_link_shape(shape: LinkCapsule) -> str:
    """One line: ``link 2 a: capsule r 0.04 in frame 2 from [-0.25, 0, 0] to [0, 0, 0]``."""
    slide = " (the end slides with the joint)" if (shape.a_slide or shape.b_slide) else ""
    kind = "sphere" if shape.a == shape.b and not slide else "capsule"
    where = f"at {_v(shape.a)}" if kind == "sphere" else f"from {_v(shape.a)} to {_v(shape.b)}"
    return (f"{shape.name or 'link ' + str(shape.link)}: {kind} radius {shape.radius:.3g} m "
            f"in frame {shape.frame} {where}{slide}")


LISTED = 5  # obstacles described one by one in a summary; the rest are counted


def obstacles_summary(problem) -> str:
    """``problem``'s obstacles in one line of bounded length: how many are kept clear by
    the margin (the first LISTED described), and how many lie out of the arm's reach and
    are left out; '' without any."""
    near, far = problem.obstacles, problem.far_obstacles
    if not near and not far:
        return ""
    parts = []
    if near:
        listed = "; ".join(describe_obstacle(ob) for ob in near[:LISTED])
        more = f"; and {len(near) - LISTED} more" if len(near) > LISTED else ""
        parts.append(f"{len(near)} obstacles kept {problem.clearance:g} m clear: {listed}{more}")
    if far:
        from planner.geometry.model_shapes import model_geometry
        from planner.geometry.reach import arm_reach

        geo = model_geometry(problem.robot.model)
        reach = arm_reach(problem.robot.model, geo.shapes, geo.moving)
        parts.append(f"{len(far)} obstacles out of reach of every link (farther than "
                     f"{reach:.3g} m + the margin from the base), left out")
    return "; ".join(parts)


def obstacle_extent(obstacle: Obstacle) -> np.ndarray:
    """Points whose bounding box contains the obstacle (a half-space: its point), (k, 3)."""
    if isinstance(obstacle, Sphere):
        return np.asarray(obstacle.center) + obstacle.radius * np.vstack([np.eye(3), -np.eye(3)])
    if isinstance(obstacle, Capsule):
        ends = np.vstack([obstacle.a, obstacle.b])
        return np.vstack([ends + obstacle.radius, ends - obstacle.radius])
    if isinstance(obstacle, Box):
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.asarray(obstacle.center) + (corners * obstacle.half_size) @ \
            obstacle.rotation_matrix.T
    assert isinstance(obstacle, HalfSpace)
    return np.asarray(obstacle.point)[None, :]


__all__ = ["describe_link_shape", "describe_obstacle", "obstacle_extent", "obstacle_mapping",
           "obstacles_summary"]
