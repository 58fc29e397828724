"""The planned motion as meshcat commands: the scene, the frames' poses at a fixed frame
rate as one ``set_animation`` command, and a camera that frames the whole motion.

The same command list feeds the offline HTML page (:mod:`planner.viz.html`) and a live
``meshcat.Visualizer`` (:func:`show_live`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from meshcat.commands import Delete, SetAnimation, SetTransform
from meshcat.path import Path

from planner.errors import InputError
from planner.geometry.records import obstacle_extent
from planner.problem import Problem
from planner.robot import Robot
from planner.trajectory import Samples, Trajectory
from planner.viz.markers import (
    CameraView,
    frame_view,
    look_commands,
    problem_commands,
    problem_markers,
    tool_path_commands,
)
from planner.viz.scene import ROOT, SceneSizes, drawn_robot, frame_path

DEFAULT_RATE = 30.0  # animation frames per second
logger = logging.getLogger(__name__)


def motion_samples(motion: Trajectory | Samples, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Times every 1/rate s from 0 and a last one at the end, and the positions there.

    Args:
        motion: a trajectory, or samples of one (strictly increasing times from 0; they
            are interpolated by cubic Hermite segments through their velocities).
        rate: frames per second [1/s].

    Returns:
        t: times [s], shape (N,); q: joint positions [rad or m], shape (N, n).
    """
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(f"the animation rate must be a positive number of frames per "
                         f"second, got {rate!r}")
    if isinstance(motion, Trajectory):
        s = motion.sample_uniform(rate)
        return s.t, s.q
    t0 = np.asarray(motion.t, float).reshape(-1)
    q0 = np.asarray(motion.q, float)
    if t0.size == 0 or q0.shape[0] != t0.size:
        raise InputError("the samples need as many position rows as times, and at least one")
    if t0.size > 1 and np.any(np.diff(t0) <= 0):
        raise InputError("the sample times must increase strictly")
    duration = float(t0[-1] - t0[0])
    t = np.arange(int(np.floor(duration * rate * (1 + 1e-12))) + 1) / rate
    t = np.append(t[t < duration - 1e-9], duration)
    if t0.size == 1:
        return t, q0.copy()
    qd0 = np.asarray(motion.qd, float) if motion.qd is not None else None
    if qd0 is not None and qd0.shape == q0.shape and np.all(np.isfinite(qd0)):
        from scipy.interpolate import CubicHermiteSpline  # samples only: a plan needs none

        q = CubicHermiteSpline(t0 - t0[0], q0, qd0, axis=0)(t)
    else:
        q = np.stack([np.interp(t, t0 - t0[0], q0[:, k]) for k in range(q0.shape[1])], 1)
    return t, q


def link_frames(robot: Robot, q: np.ndarray) -> np.ndarray:
    """base_T_i of every link frame at every row of q (N, n): shape (N, n, 4, 4)."""
    Q = np.atleast_2d(np.asarray(q, float))
    if Q.shape[1] != robot.n:
        raise InputError(f"the motion has {Q.shape[1]} joints, the robot "
                         f"{robot.name} has {robot.n}")
    out = np.array(robot.functions.frames.map(Q.shape[0])(Q.T))  # (4 n, 4 N)
    return out.reshape(robot.n, 4, Q.shape[0], 4).transpose(2, 0, 1, 3)


def quaternions_of(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices R (N, 3, 3).

    Each is computed from the largest of the trace and the three diagonal entries, the
    choice that keeps the division well away from zero (F. L. Markley, "Unit quaternion
    from rotation matrix", Journal of Guidance, Control, and Dynamics 31(2), 2008), and
    normalised. The sign is that of the formula chosen (q and -q are the same rotation).
    """
    R = np.asarray(R, float).reshape(-1, 3, 3)
    diag = np.stack([R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], axis=1)
    trace = diag.sum(axis=1)
    choice = np.argmax(np.column_stack([diag, trace]), axis=1)
    quat = np.empty((len(R), 4))
    w = choice == 3
    quat[w, 0] = R[w, 2, 1] - R[w, 1, 2]
    quat[w, 1] = R[w, 0, 2] - R[w, 2, 0]
    quat[w, 2] = R[w, 1, 0] - R[w, 0, 1]
    quat[w, 3] = 1.0 + trace[w]
    for i in range(3):
        m = choice == i
        j, k = (i + 1) % 3, (i + 2) % 3
        quat[m, i] = 1.0 - trace[m] + 2.0 * R[m, i, i]
        quat[m, j] = R[m, j, i] + R[m, i, j]
        quat[m, k] = R[m, k, i] + R[m, i, k]
        quat[m, 3] = R[m, k, j] - R[m, j, k]
    return quat / np.linalg.norm(quat, axis=1, keepdims=True)


class FrameClips:
    """The lowered form of meshcat's ``set_animation`` for the link frames: one clip per
    frame path with a position (vector3) and a quaternion (x, y, z, w) track whose keys
    are packed as float32 arrays (the viewer's msgpack decodes them to Float32Array, and
    three.js accepts ``times``/``values`` in place of ``keys``).

    Args:
        t: key times [s], shape (N,).
        frames: poses, shape (N, n, 4, 4).
        rate: the clips' frames per second (key times are stored in frames).
    """

    def __init__(self, t: np.ndarray, frames: np.ndarray, rate: float) -> None:
        self.t, self.frames, self.rate = np.asarray(t, float), np.asarray(frames), rate

    @staticmethod
    def quaternions(R: np.ndarray) -> np.ndarray:
        """(x, y, z, w) of rotations R (N, 3, 3), sign-continuous along N."""
        quat = quaternions_of(R)
        for k in range(1, len(quat)):
            if quat[k] @ quat[k - 1] < 0:
                quat[k] = -quat[k]
        return quat

    def lower(self) -> list[dict]:
        import umsgpack

        def packed(x: np.ndarray):
            return umsgpack.Ext(0x17, np.ascontiguousarray(x, dtype="<f4").tobytes())

        times = packed(self.t * self.rate)
        out = []
        for i in range(self.frames.shape[1]):
            T = self.frames[:, i]
            tracks = [
                {"name": ".position", "type": "vector3", "times": times,
                 "values": packed(T[:, :3, 3].ravel())},
                {"name": ".quaternion", "type": "quaternion", "times": times,
                 "values": packed(self.quaternions(T[:, :3, :3]).ravel())},
            ]
            out.append({"path": frame_path(i + 1).lower(),
                        "clip": {"fps": float(self.rate), "name": "default", "tracks": tracks}})
        return out


@dataclass(frozen=True, eq=False)
class AnimationScene:
    """Everything the viewer needs for one motion.

    Attributes:
        commands: meshcat command objects, in order (scene, start pose, camera, animation).
        t: key times [s], shape (N,); frames: link poses there, shape (N, n, 4, 4).
        tool: tool positions [m], shape (N, 3).
        camera: the framing camera (base frame).
        sizes: the drawing sizes used.
        notes: what could not be drawn as the model says (a visual mesh that no longer
            loads: that link drawn as the skeleton's pieces).
    """

    commands: list
    t: np.ndarray
    frames: np.ndarray
    tool: np.ndarray
    camera: CameraView
    sizes: SceneSizes
    notes: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])


def build_animation(robot: Robot, motion: Trajectory | Samples, problem: Problem | None = None,
                    *, rate: float | None = None, play: bool = True,
                    center_camera: bool = True) -> AnimationScene:
    """The full command list of a motion's animation.

    Args:
        robot: the arm.
        motion: the trajectory or its samples.
        problem: draw its targets, via points and obstacles when given.
        rate: animation frames per second [1/s] (default 30).
        play: start playing when loaded.
        center_camera: aim the camera at the motion's bounding-box centre (the page can
            move the orbit target); else at the base origin (what a live viewer keeps).
    """
    rate = DEFAULT_RATE if rate is None else float(rate)
    t, q = motion_samples(motion, rate)
    frames = link_frames(robot, q)
    tool = (frames[:, -1] @ robot.model.n_T_tool)[:, :3, 3]
    sizes = SceneSizes.from_model(robot.model)

    drawn, notes = drawn_robot(robot.model, sizes)
    for note in notes:
        logger.warning("%s", note)
    commands = look_commands() + drawn
    if problem is not None and problem.obstacles:  # the shapes the planner kept clear
        from planner.viz.shapes import link_shape_commands

        commands += link_shape_commands(robot.model)
    points = [np.zeros((1, 3)), frames[:, :, :3, 3].reshape(-1, 3), tool]
    if problem is not None:
        commands += problem_commands(robot, problem, sizes)
        points += [np.array([p for _, p, _ in problem_markers(robot, problem)])]
        points += [obstacle_extent(ob) for ob in problem.obstacles]
    commands += tool_path_commands(tool)
    commands += [SetTransform(frames[0, i], frame_path(i + 1)) for i in range(robot.n)]
    camera = frame_view(np.vstack(points), margin=sizes.tool_length + sizes.housing_length,
                        center=center_camera)
    commands += camera.commands()
    commands.append(SetAnimation(FrameClips(t, frames, rate), play=play, repetitions=1))
    return AnimationScene(commands, t, frames, tool, camera, sizes, tuple(notes))


def show_live(vis, robot: Robot, motion: Trajectory | Samples, problem: Problem | None = None,
              *, rate: float | None = None, play: bool = True) -> AnimationScene:
    """Draw and animate a motion in a live meshcat viewer (e.g. from a notebook).

    Args:
        vis: a ``meshcat.Visualizer`` (its server listens on 127.0.0.1 by default), or
            anything with ``vis.window.send(command)``.
        robot, motion, problem, rate, play: as for :func:`build_animation`; the camera
            orbits the base origin, framed to keep the whole motion in view.

    Returns:
        The scene that was sent.
    """
    scene = build_animation(robot, motion, problem, rate=rate, play=play, center_camera=False)
    vis.window.send(Delete(Path(ROOT)))  # a drawing sent before
    for command in scene.commands:
        vis.window.send(command)
    return scene
