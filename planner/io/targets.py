"""Reading the points of a scenario: start, goal, via points and retime path waypoints.

Each point is checked against the robot: the right number of entries, positions inside
the joint ranges, velocities within the (scaled) velocity limits, a non-zero tool axis.
Errors name the key, the joint and the allowed range.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from ruamel.yaml.comments import CommentedSeq

from planner.errors import InputError
from planner.io.yaml_reader import Reader, kind_of, number_problem, position_of, to_number
from planner.limits import Limits, position_violation, velocity_violation
from planner.problem import JointTarget, Target, ToolTarget
from planner.robot import Robot

JOINT_KEYS = ("positions", "velocities", "accelerations")
TOOL_KEYS = ("tool_position", "tool_axis")
MAX_TOOL_DISTANCE = 1e3  # [m]: anything farther is a typo, not a target
# retime waypoints: 2000 take about 17 s and 1.2 GB to retime on Chula 2
MAX_WAYPOINTS = 1000


def read_target(r: Reader, robot: Robot, limits: Limits, *, joint_only: bool = False,
                via: bool = False) -> Target:
    """A start, goal or via point from its mapping.

    Args:
        r: the point's mapping.
        robot: the arm (joint count, names, units).
        limits: the limits in force (position range, scaled velocity bounds).
        joint_only: only positions/velocities are allowed (the start).
        via: a via point (velocities None means free rather than at rest).

    Returns:
        A JointTarget (positions [rad or m], velocities or None, each shape (n,)) or a
        ToolTarget (position [m] shape (3,), unit axis shape (3,) or None).
    """
    allowed = JOINT_KEYS if joint_only else JOINT_KEYS + TOOL_KEYS
    r.check_keys(allowed)
    has_joint = any(r.has(k) for k in JOINT_KEYS)
    has_tool = any(r.has(k) for k in TOOL_KEYS)
    if has_joint and has_tool:
        key = next(k for k in TOOL_KEYS if r.has(k))
        r.error("give either joint positions (positions, velocities, accelerations) or a "
                "tool target "
                "(tool_position, tool_axis), not both", key)
    if has_tool:
        return _fitting(r, _read_tool(r), robot)
    if not has_joint:
        what = "'positions'" if joint_only else "'positions' or 'tool_position'"
        r.error(f"needs {what}")
    q = joint_vector(r, "positions", r.raw("positions"), robot)
    check_in_range(r, "positions", q, robot, limits)
    qd = None
    if r.has("velocities"):
        qd = joint_vector(r, "velocities", r.raw("velocities"), robot)
        _check_velocities(r, qd, robot, limits)
        from planner.feasibility import leaves_range

        label = "start" if joint_only else "via point" if via else "goal"
        outward = leaves_range(q, qd, robot, limits, label)
        if outward:
            _raise_at(r, "velocities", r.data["velocities"], outward[0], outward[1])
    qdd = None
    if r.has("accelerations"):  # used under jerk or effort-rate limits only
        if not limits.has_rates:
            r.error("accelerations of a point are used only with jerk or effort-rate limits "
                    "(limits.jerk, limits.effort_rate); without them they are free",
                    "accelerations")
        qdd = joint_vector(r, "accelerations", r.raw("accelerations"), robot)
        over = np.flatnonzero(np.abs(qdd) > limits.acceleration * (1 + 1e-9))
        if over.size:
            j = int(over[0])
            r.error(f"joint {robot.joint_names[j]} acceleration {qdd[j]:g} exceeds its limit "
                    f"{limits.acceleration[j]:g}", "accelerations")
    return JointTarget(positions=q, velocities=qd, accelerations=qdd)


def _read_tool(r: Reader) -> ToolTarget:
    position = np.array(r.vector("tool_position", 3))
    if np.linalg.norm(position) > MAX_TOOL_DISTANCE:
        r.error(f"is {np.linalg.norm(position):.3g} m from the base; at most "
                f"{MAX_TOOL_DISTANCE:g} m is accepted", "tool_position")
    axis = None
    if r.has("tool_axis"):
        axis = np.array(r.vector("tool_axis", 3))
        norm = float(np.linalg.norm(axis))
        if not norm > 1e-9:
            r.error("must be a non-zero direction (it is normalised), e.g. [0, 0, -1]",
                    "tool_axis")
        axis = axis / norm
    return ToolTarget(position=position, axis=axis)


def _fitting(r: Reader, target: ToolTarget, robot: Robot) -> ToolTarget:
    """``target`` when the arm has joints enough for what it constrains (a position 3
    coordinates, an axis 2 more); else an InputError that says which part to drop."""
    n = robot.n
    if n < 3:
        r.error(f"a tool position constrains 3 coordinates, but {robot.name} has {n} "
                "joints: give joint positions instead", "tool_position")
    if target.axis is not None and n < 5:
        r.error(f"a tool position and axis constrain 5 coordinates, but {robot.name} has "
                f"{n} joints: drop tool_axis (a position alone constrains 3)", "tool_axis")
    return target


def check_in_range(r: Reader, key: str, q: np.ndarray, robot: Robot, limits: Limits,
                   value: Any = None, keypath: str | None = None) -> None:
    """Raise an InputError at the offending entry when ``q`` (shape (n,)) leaves the joint
    ranges (:func:`planner.limits.position_violation` says which and why); entries past a
    bound by no more than its rounding tolerance are clipped onto the range (in place)."""
    outside = position_violation(q, robot.model, limits)
    if outside:
        _raise_at(r, key, r.data[key] if value is None else value, *outside, keypath)
    np.clip(q, limits.lower, limits.upper, out=q)


def _check_velocities(r: Reader, qd: np.ndarray, robot: Robot, limits: Limits) -> None:
    too_fast = velocity_violation(qd, robot.model, limits)
    if too_fast:
        _raise_at(r, "velocities", r.data["velocities"], *too_fast)


def _raise_at(r: Reader, key: str, seq: Any, index: int | None, reason: str,
              keypath: str | None = None) -> None:
    """Raise an InputError at entry ``index`` of list ``seq`` (None: at the list itself),
    else at ``key`` of the reader's mapping."""
    line, col = None, None
    if isinstance(seq, CommentedSeq):
        if index is None:
            line, col = seq.lc.line + 1, seq.lc.col + 1
        else:
            line, col = position_of(seq, index)
    if line is None:
        line, col = position_of(r.data, key)
    raise InputError(reason, file=r.file, line=line, column=col,
                     key=keypath or r.keypath(key))


def joint_vector(r: Reader, key: str, value: Any, robot: Robot,
                 keypath: str | None = None) -> np.ndarray:
    """One number per joint (revolute entries may be written 'pi/2'), shape (n,)."""
    n = robot.n
    if not isinstance(value, list):
        _raise_at(r, key, value, None, f"must be a list of {n} numbers (one per joint "
                  f"{', '.join(robot.joint_names)}), got {kind_of(value)}", keypath)
    if len(value) != n:
        _raise_at(r, key, value, None, f"must have {n} entries (one per joint "
                  f"{', '.join(robot.joint_names)}), got {len(value)}", keypath)
    out = []
    for j, item in enumerate(value):
        joint = robot.model.joints[j]
        x = to_number(item, angle=joint.is_revolute)
        if x is None:
            _raise_at(r, key, value, j, f"entry {j} (joint {joint.name}) must be "
                      f"{number_problem(item, angle=joint.is_revolute)}", keypath)
        out.append(x)
    return np.array(out)


def read_path(root: Reader, robot: Robot, limits: Limits) -> tuple[np.ndarray, ...]:
    """The retime waypoints under ``path``: a list of position lists, each shape (n,)."""
    seq = root.data["path"]
    if isinstance(seq, list) and len(seq) > MAX_WAYPOINTS:
        _raise_at(root, "path", seq, None, f"has {len(seq)} waypoints; at most {MAX_WAYPOINTS} "
                  "are accepted (retiming time and memory grow with their number)")
    points = []
    for i, item in enumerate(root.items("path")):
        keypath = f"{root.keypath('path')}[{i}]"
        if not isinstance(item, list):
            _raise_at(root, "path", seq, i, f"must be a list of {robot.n} joint positions, "
                      f"got {kind_of(item)}", keypath)
        q = joint_vector(root, "path", item, robot, keypath)
        check_in_range(root, "path", q, robot, limits, value=item, keypath=keypath)
        points.append(q)
    return tuple(points)


__all__ = ["check_in_range", "joint_vector", "read_path", "read_target"]
