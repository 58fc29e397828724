"""Scenario files: a YAML 1.2 description of one motion, read into a :class:`Problem`.

Every key is checked: unknown keys get a "did you mean", wrong types and values out of
range an :class:`~planner.errors.InputError` naming the file, line, column and key.
Paths in a scenario are relative to the scenario file. ``docs/scenario-format.md`` lists
every key; in short::

    robot: ../models/chula2.yaml
    objective: minimum_time        # minimum_time | minimum_torque | {time: W1, torque: W2}
    duration: 1.5                  # fixed for minimum_torque; an upper bound otherwise
    start: {positions: [...], velocities: [...]}
    goal: {positions: [...]}       # or {tool_position: [x, y, z], tool_axis: [0, 0, -1]}
    via: [...]                     # collocation: points to pass, each like a goal
    limits: {velocity_scale: 1, acceleration_scale: 1, effort_scale: 1}   # in (0, 1]
    #        jerk: [...], jerk_scale: 1, effort_rate: [...], effort_rate_scale: 1
    method: collocation            # collocation | retime
    path: [[...], ...]             # retime: joint waypoints between start and goal
    collocation: {scheme: hermite_simpson, intervals: 50}
    retime: {gridpoints: 200, start_speed: 0, end_speed: 0}
    output: {rate: 100}
    payload: {mass: 0.5, position: [0, 0, 0]}   # replaces the model's payload
    obstacles: [{center: [x, y, z], radius: r}] # spheres, boxes, capsules, half-spaces
    clearance: 0.005               # margin [m] kept from every obstacle
    name: reference                # default: the file's stem
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from planner.errors import InputError, distinct_figures
from planner.geometry import model_geometry, obstacle_from_mapping, problem_clearances
from planner.geometry.reach import MAX_OBSTACLES, reachable, static_intersections
from planner.io.model_file import checked_robot, load_model, read_payload
from planner.io.targets import read_path, read_target
from planner.io.trajectory_files import rows_problem
from planner.io.yaml_reader import Reader, load_yaml, read_fields, read_value
from planner.limits import Limits, LimitScales, RateLimits, ToolLimits, ToolTilt
from planner.options import default_of, fields_with_spec, replace_checked, spec_of
from planner.problem import CollocationOptions, Objective, Problem, RetimeOptions, ToolTarget
from planner.robot import Robot

TOP_KEYS = ("robot", "name", "description", "objective", "duration", "start", "goal", "via",
            "limits", "method", "path", "collocation", "retime", "output", "payload",
            "obstacles", "clearance")
# command-line flags of the options ``with_options`` replaces: (object, field)
OVERRIDES = {"intervals": ("collocation", "intervals"), "scheme": ("collocation", "scheme"),
             "solver": ("collocation", "solver"),
             "gridpoints": ("retime", "gridpoints"), "rate": ("problem", "output_rate")}
ROUNDING = 1e-9  # [m] a given point may lie this far inside the clearance margin


def is_scenario(data: Any) -> bool:
    """Does a parsed YAML document look like a scenario (it has a 'robot' key)?"""
    return isinstance(data, dict) and "robot" in data


def load_scenario(path: str | Path) -> Problem:
    """Read and validate a scenario file.

    Args:
        path: the scenario YAML file.

    Returns:
        The problem it describes, with the robot loaded (payload override applied) and
        the limit scales (the limits in force follow from them).

    Raises:
        InputError: the file or the model it names is wrong; the message names the
            file, the line and the key.
    """
    path = Path(path)
    return read_scenario(load_yaml(path), path)


def read_scenario(data: Any, path: Path) -> Problem:
    """Validate a parsed scenario document ``data`` that came from file ``path``."""
    root = Reader(data, str(path))
    if "joints" in data and "robot" not in data:
        raise InputError("is a robot model file, not a scenario (a scenario names its model "
                         "under 'robot')", file=str(path))
    root.check_keys(TOP_KEYS)
    robot = _read_robot(root, path)
    name = _read_name(root, path)
    description = root.text("description", "")
    del description  # free text for the reader of the file
    top = read_fields(root, Problem, check_keys=False)  # method, duration
    scales, rates = _read_limits(root, robot)
    limits = Limits.from_model(robot.model, scales, rates=rates)
    method = top.get("method", default_of(Problem, "method"))
    objective = _read_objective(root)
    duration = top.get("duration")
    if objective.kind == "minimum_torque" and duration is None:
        root.error("the objective minimum_torque needs a fixed 'duration' [s]", "objective")

    start = read_target(root.sub("start"), robot, limits, joint_only=True)
    goal = read_target(root.sub("goal"), robot, limits)
    via = tuple(read_target(root.item_reader("via", i, item), robot, limits, via=True)
                for i, item in enumerate(root.items("via", [])))
    path_points = read_path(root, robot, limits) if root.has("path") else ()

    collocation, retime = CollocationOptions(), RetimeOptions()
    if method == "collocation":
        for key in ("path", "retime"):
            if root.has(key) and root.data[key] != []:
                root.error("is only used by method retime (add 'method: retime')", key)
        collocation = CollocationOptions(**read_fields(root.sub("collocation", None),
                                                       CollocationOptions))
    else:
        _check_retime_problem(root, objective, goal)
        _check_path_moves(root, start, path_points, goal)
        retime = RetimeOptions(**read_fields(root.sub("retime", None), RetimeOptions))

    output = read_fields(root.sub("output", None), Problem)
    rate = output.get("output_rate", default_of(Problem, "output_rate"))
    too_many = None if duration is None else rows_problem(duration, rate)
    if too_many:
        root.error(f"{too_many} (lower output.rate)", "duration")

    clearance = float(top.get("clearance", default_of(Problem, "clearance")))
    obstacles = _read_obstacles(root)
    _check_obstacles(root, robot, obstacles, clearance)
    problem = Problem(
        robot=robot, start=start, goal=goal, via=via, objective=objective,
        duration=duration, limits=limits, scales=scales, method=method, path=path_points,
        collocation=collocation, retime=retime, output_rate=float(rate), name=name,
        source=str(path), obstacles=obstacles, clearance=clearance,
        tool_limits=_read_tool_limits(root),
    )
    _check_points_free(root, problem)
    return problem


def with_options(problem: Problem, *, intervals: int | None = None, scheme: str | None = None,
                 gridpoints: int | None = None, rate: float | None = None,
                 solver: str | None = None) -> Problem:
    """A copy of ``problem`` with some solver or output options replaced (None: keep).

    Each value passes the same check as in a scenario file; an error names the
    command-line flag (``--intervals``, ...).

    Raises:
        InputError: an option is out of range.
    """
    given = {"intervals": intervals, "scheme": scheme, "gridpoints": gridpoints, "rate": rate,
             "solver": solver}
    changes: dict[str, dict[str, Any]] = {"collocation": {}, "retime": {}, "problem": {}}
    flags: dict[str, str] = {}
    for flag, value in given.items():
        if value is not None:
            owner, name = OVERRIDES[flag]
            changes[owner][name] = float(value) if flag == "rate" else value
            flags[name] = f"--{flag}"
    collocation = replace_checked(problem.collocation, flags, **changes["collocation"])
    retime = replace_checked(problem.retime, flags, **changes["retime"])
    return replace_checked(problem, flags, collocation=collocation, retime=retime,
                           **changes["problem"])


# -- parts -----------------------------------------------------------------------------

def _read_robot(root: Reader, path: Path) -> Robot:
    ref = root.text("robot")
    model_path = (path.parent / ref) if not Path(ref).is_absolute() else Path(ref)
    if not ref.strip():
        root.error("must name a model file", "robot")
    if not model_path.exists():
        root.error(f"model file '{ref}' not found (looked for {model_path.resolve()})", "robot")
    if model_path.is_dir():
        root.error(f"'{ref}' is a folder, not a model file", "robot")
    model = load_model(model_path)
    pay = root.sub("payload", None)
    if pay is not None:
        model = dataclasses.replace(model, payload=read_payload(pay, mass=None))
    return checked_robot(model)


def _read_limits(root: Reader, robot: Robot) -> tuple[LimitScales, RateLimits | None]:
    """The ``limits`` mapping: the scales, and the jerk and effort-rate settings (None
    when none is written); the tool's limits are :func:`_read_tool_limits`'s."""
    lim = root.sub("limits", None)
    if lim is None:
        return LimitScales(), None
    lim.check_keys([spec.name for cls in (LimitScales, RateLimits, ToolLimits)
                    for spec in fields_with_spec(cls).values()] + ["tool_tilt"])
    scales = LimitScales(**read_fields(lim, LimitScales, check_keys=False))
    given = read_fields(lim, RateLimits, check_keys=False)
    for key in ("jerk", "effort_rate"):
        if key in given and len(given[key]) != robot.n:
            lim.error(f"must have {robot.n} entries, one per joint, got {len(given[key])}", key)
        of_model = (robot.model.jerk_limits() if key == "jerk"
                    else robot.model.effort_rate_limits())
        if f"{key}_scale" in given and key not in given and not np.any(np.isfinite(of_model)):
            lim.error(f"scales the {key.replace('_', '-')} limits in force, but there are "
                      f"none: neither this scenario (limits.{key}) nor its model file "
                      f"({robot.model.source or robot.name}) gives one; give limits.{key}, "
                      f"or limits.{key} in the model's joints", f"{key}_scale")
    return scales, (RateLimits(**given) if given else None)


def _read_tool_limits(root: Reader) -> ToolLimits:
    """``limits.tool_speed`` [m/s] and ``limits.tool_tilt: {axis, angle}``."""
    lim = root.sub("limits", None)
    if lim is None:
        return ToolLimits()
    speed = read_fields(lim, ToolLimits, check_keys=False).get("tool_speed")
    tilt = None
    if lim.has("tool_tilt"):
        t = lim.sub("tool_tilt")
        t.check_keys(["axis", "angle"])
        for key in ("axis", "angle"):
            if not t.has(key):
                t.error("is required (tool_tilt: {axis: [x, y, z], angle: A})", key)
        axis = t.vector("axis", 3)
        if np.linalg.norm(axis) < 1e-9:
            t.error("must be a nonzero direction", "axis")
        angle = read_value(t, "angle", spec_of(ToolTilt, "angle"))
        tilt = ToolTilt(tuple(float(a) for a in axis), float(angle))
    return ToolLimits(tool_speed=speed, tool_tilt=tilt)


def _read_name(root: Reader, path: Path) -> str:
    name = root.text("name", path.stem)
    if not name.strip() or name in (".", "..") or any(c in name for c in "/\\\0\n"):
        root.error("must be a non-empty name usable as a folder name (no slashes)", "name")
    return name


def _read_objective(root: Reader) -> Objective:
    if not root.has("objective"):
        return Objective.minimum_time()
    value = root.raw("objective")
    if isinstance(value, str):
        kind = root.text("objective", choices=("minimum_time", "minimum_torque"))
        return Objective.minimum_time() if kind == "minimum_time" else Objective.minimum_torque()
    if not isinstance(value, dict):
        root.error("must be minimum_time, minimum_torque or a mapping {time: W1, torque: W2}",
                   "objective")
    w = root.sub("objective")
    weights = {"time": "time_weight", "torque": "torque_weight"}  # a missing weight is 0
    w.check_keys(weights)
    objective = Objective(**{name: read_value(w, key, spec_of(Objective, name)) if w.has(key)
                             else 0.0 for key, name in weights.items()})
    wrong = objective.problem()
    if wrong:
        root.error(wrong, "objective")
    return objective


def _check_retime_problem(root: Reader, objective: Objective, goal) -> None:
    """What method retime cannot do (end velocities along the path are checked by it)."""
    if objective.kind != "minimum_time":
        root.error("method retime computes the minimum-time timing of a path; use "
                   "objective: minimum_time", "objective")
    if isinstance(goal, ToolTarget):
        root.error("method retime needs a joint-space goal (positions), not a tool target",
                   "goal")
    if root.has("via") and root.data["via"] != []:
        root.error("is not used by method retime (list the waypoints under 'path')", "via")
    if root.has("collocation"):
        root.error("is only used by method collocation", "collocation")


def _check_path_moves(root: Reader, start, path_points, goal) -> None:
    """A retimed path whose waypoints are all the start's position has no length: an
    error at the goal's positions (or the path's, when it has waypoints)."""
    q0 = np.asarray(start.positions, float)
    points = [*path_points, np.asarray(goal.positions, float)]
    scale = max(float(np.max(np.abs(np.vstack([q0, *points])))), 1.0)
    if all(float(np.max(np.abs(q - q0))) <= 1e-12 * scale for q in points):
        where = "every waypoint of 'path' and the goal are" if path_points else "the goal is"
        reason = (f"{where} the start's position: the path has zero length, there is no "
                  "motion to time")
        if path_points:
            root.error(reason, "path")
        root.sub("goal").error(reason, "positions")


def _read_obstacles(root: Reader) -> tuple:
    """Spheres, boxes, capsules and half-spaces (:func:`obstacle_from_mapping`)."""
    out = []
    for i, item in enumerate(root.items("obstacles", [])):
        ob = root.item_reader("obstacles", i, item)
        values = dict(ob.data)
        for key in ("center", "a", "b", "point", "normal", "size", "rpy"):
            if key in values:
                values[key] = ob.vector(key, 3, angle=key == "rpy")
        if "radius" in values:
            values["radius"] = ob.number("radius", positive=True, high=1e3)
        if "name" in values:
            values["name"] = ob.text("name")
        try:
            out.append(obstacle_from_mapping(values, key=""))
        except InputError as err:
            field = err.key.lstrip(".").split(".")[0] if err.key else None
            if field is not None and field in ob.data:
                ob.error(err.reason, field)
            ob.error(err.reason + (f" ({field})" if field else ""))
    return tuple(out)


def _check_obstacles(root: Reader, robot: Robot, obstacles: tuple, margin: float) -> None:
    """Before anything is built from them: at most MAX_OBSTACLES obstacles within the
    arm's reach (those beyond it are left out, :mod:`planner.geometry.reach`), and none
    that intersects a part of the base (no joint moves it, so nothing could avoid it)."""
    if not obstacles:
        return
    geo = model_geometry(robot.model)
    near = [i for i, c in enumerate(reachable(robot.model, geo.shapes, geo.moving,
                                              obstacles, margin)) if c]
    if len(near) > MAX_OBSTACLES:
        root.error(f"{len(near)} of the {len(obstacles)} obstacles lie within reach of "
                   f"the arm (their distance from the base is within its reach plus the "
                   f"margin); at most {MAX_OBSTACLES} are accepted (each adds rows at every "
                   "point of the motion); those out of reach are left out", "obstacles")
    hits = static_intersections(geo, [obstacles[i] for i in near])
    if hits:
        j, k, depth = hits[0]
        i = near[j]
        seq = root.data["obstacles"]
        root.item_reader("obstacles", i, seq[i]).error(
            f"intersects the base's shape '{geo.shapes[k].name or k}' ({-depth:.4g} m "
            "deep), a part no joint moves, so no motion can avoid it (the base's shapes "
            "are not checked during the motion); move the obstacle clear of the base")


def _check_points_free(root: Reader, problem: Problem) -> None:
    """A start, goal or via point (in joint space) closer to an obstacle, or a link to
    another, than the clearance margin is an input error naming the pair.

    The exact distances decide (the smoothed ones the solver uses are up to 0.35 mm low,
    :mod:`planner.geometry.distance`), within ``ROUNDING`` [m]: a point exactly at the
    margin is accepted."""
    clear = problem_clearances(problem)
    if clear is None or clear.size == 0:
        return
    points = [("start", root.sub("start"), problem.start)]
    points.append(("goal", root.sub("goal"), problem.goal))
    points += [(f"via[{i}]", root.item_reader("via", i, item), problem.via[i])
               for i, item in enumerate(root.items("via", []))]
    for label, reader, target in points:
        if getattr(target, "positions", None) is None:
            continue  # a tool target: its joint positions are the solver's
        values = clear.exact(target.positions)
        i = int(np.argmin(values))
        value, name = float(values[i]), clear.pairs[i].name
        if value < problem.clearance - ROUNDING:
            what = "in collision" if value < 0 else "closer than the clearance margin"
            shown, margin = distinct_figures(value, problem.clearance)
            reader.error(f"the {label} is {what}: {name.replace(' vs ', ' with ')} "
                         f"(clearance {shown} m, margin {margin} m)", "positions")


__all__ = ["is_scenario", "load_scenario", "read_scenario", "with_options"]
