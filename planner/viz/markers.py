"""The problem drawn in the base frame: start, goal and via targets, obstacles, the tool's
path, and a camera that frames the whole motion.

A tool target is a sphere at its position, with an arrow along its approach axis when it
has one; a joint target is drawn where the tool would be (its forward kinematics), with
the tool's axis there. Obstacles are translucent spheres of their own radius.
"""

from __future__ import annotations

from dataclasses import dataclass

import meshcat.geometry as g
import numpy as np
from meshcat.commands import SetObject, SetProperty
from meshcat.path import Path

from planner.problem import JointTarget, Problem, Target
from planner.robot import Robot
from planner.viz.scene import COLORS, ROOT, SceneSizes, arrow_pieces, placed

CAMERA_PATH = Path(("Cameras", "default", "rotated", "<object>"))
CAMERA_FOV = 75.0  # [deg] vertical field of view of the viewer's default camera
VIEW_AZIMUTH, VIEW_ELEVATION = np.radians(-55.0), np.radians(25.0)


def target_point(robot: Robot, target: Target) -> tuple[np.ndarray, np.ndarray | None]:
    """Where a target puts the tool: (position (3,) [m], unit axis (3,) or None)."""
    if isinstance(target, JointTarget):
        base_T_tool = robot.fk(target.positions)
        return base_T_tool[:3, 3], base_T_tool[:3, :3] @ robot.model.tool_axis_vector
    axis = None if target.axis is None else np.asarray(target.axis, float)
    return np.asarray(target.position, float).reshape(3), axis


def problem_markers(robot: Robot, problem: Problem) -> list[tuple[str, np.ndarray,
                                                                   np.ndarray | None]]:
    """(name, position, axis) of the start, the via points in order, and the goal."""
    named = [("start", problem.start)]
    named += [(f"via_{k}", v) for k, v in enumerate(problem.via, start=1)]
    named.append(("goal", problem.goal))
    return [(name, *target_point(robot, t)) for name, t in named]


def problem_commands(robot: Robot, problem: Problem, sizes: SceneSizes) -> list:
    """Commands drawing the targets and obstacles under ``/meshcat/problem``."""
    out = []
    for name, position, axis in problem_markers(robot, problem):
        kind = name.split("_")[0]
        base = ROOT + ("problem", name)
        T = np.eye(4)
        T[:3, 3] = position
        out += placed(Path(base + ("point",)), g.Sphere(sizes.marker_radius),
                      g.MeshPhongMaterial(color=COLORS[kind], opacity=0.85), T)
        if axis is not None and np.linalg.norm(axis) > 0:
            for p in arrow_pieces(0, "axis", position, axis, sizes.tool_length,
                                  0.3 * sizes.link_radius, kind):
                out += placed(Path(base + (p.name,)), p.geometry,
                              g.MeshPhongMaterial(color=COLORS[kind], opacity=0.6),
                              p.frame_T_piece)
    from planner.viz.shapes import obstacle_commands

    for k, obstacle in enumerate(problem.obstacles, start=1):
        out += obstacle_commands(Path(ROOT + ("problem", f"obstacle_{k}")), obstacle,
                                 g.MeshPhongMaterial(color=COLORS["obstacle"], opacity=0.35))
    return out


def tool_path_commands(tool_positions: np.ndarray) -> list:
    """The tool's path as a line through positions (N, 3) [m], at ``/meshcat/path/tool``."""
    pts = np.ascontiguousarray(np.asarray(tool_positions, float).T, dtype=np.float32)
    line = g.Line(g.PointsGeometry(pts), g.LineBasicMaterial(color=COLORS["path"]))
    return [SetObject(line, path=Path(ROOT + ("path", "tool")))]


@dataclass(frozen=True)
class CameraView:
    """A camera placement in the base frame (z up) [m].

    Attributes:
        position: camera position, shape (3,).
        target: the point it looks at and orbits about, shape (3,).
    """

    position: np.ndarray
    target: np.ndarray

    @staticmethod
    def y_up(v) -> list[float]:
        """Base-frame (z up) coordinates in the viewer's y-up world: (x, z, -y)."""
        x, y, z = (float(c) for c in v)
        return [x, z, -y]

    def commands(self) -> list:
        """Sets the viewer's default camera position. The viewer's orbit controls look at
        their target, which commands cannot move: at the base origin unless the page moves
        it (``html`` does; frame about the origin for a live viewer)."""
        return [SetProperty("position", self.y_up(self.position), CAMERA_PATH)]


def frame_view(points: np.ndarray, margin: float, center: bool = True) -> CameraView:
    """The nearest camera, on a fixed view direction, that sees every one of ``points``
    (N, 3) [m] padded by ``margin`` [m], in a square view of the viewer's field of view
    (a wider window only adds room at the sides).

    Args:
        center: look at the middle of the points' bounding box; else at the origin.
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    target = 0.5 * (pts.min(axis=0) + pts.max(axis=0)) if center else np.zeros(3)
    ce = np.cos(VIEW_ELEVATION)
    back = np.array([ce * np.cos(VIEW_AZIMUTH), ce * np.sin(VIEW_AZIMUTH),
                     np.sin(VIEW_ELEVATION)])  # from the target towards the camera
    right = np.cross(-back, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, -back)
    r = pts - target
    tan_half = np.tan(np.radians(CAMERA_FOV) / 2)
    # a point at depth (distance - r.back) is seen when |r.right|, |r.up| <= tan_half depth
    sideways = np.maximum(np.abs(r @ right), np.abs(r @ up)) + margin
    distance = float(np.max(sideways / tan_half + r @ back + margin))
    return CameraView(target + distance * back, target)


def look_commands() -> list:
    """A light background; neither the viewer's 20 m grid (the floor has its own, sized
    to the arm) nor its axes triad at the origin (the base plate is there)."""
    return [
        SetProperty("visible", False, Path(("Grid",))),
        SetProperty("top_color", [0.96, 0.97, 0.98], Path(("Background",))),
        SetProperty("bottom_color", [0.78, 0.81, 0.85], Path(("Background",))),
        SetProperty("visible", False, Path(("Axes",))),
    ]
