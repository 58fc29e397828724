"""User mistakes in a problem given to the collocation planner, raised as InputError."""

from __future__ import annotations

import numpy as np

from planner.collocation.bounds import T_MIN
from planner.errors import InputError
from planner.limits import position_violation, velocity_violation
from planner.options import check_fields, spec_of
from planner.problem import JointTarget, Problem, ToolTarget


def validate(problem: Problem) -> None:
    """Raise :class:`~planner.errors.InputError` when ``problem`` cannot be planned as
    given (wrong shapes, values out of range, a missing duration, ...)."""
    lim = problem.limits
    opts = problem.collocation
    file = problem.source or None
    check_fields(opts, file=file)  # each option's own range and choices
    phases = len(problem.via) + 1
    if opts.intervals < 2 * phases:
        raise InputError(f"needs at least {2 * phases} intervals (2 per phase), got "
                         f"{opts.intervals!r}", file=file, key="collocation.intervals")
    kind = problem.objective.kind
    wrong = problem.objective.problem()
    if wrong:
        raise InputError(wrong, file=file, key="objective")
    wrong = spec_of(Problem, "duration").problem(problem.duration)
    if wrong:
        raise InputError(wrong, file=file, key="duration")
    if problem.duration is not None and problem.duration < phases * T_MIN:
        raise InputError(f"must be at least {phases * T_MIN:g} s ({T_MIN:g} s per phase), "
                         f"got {problem.duration:g}", file=file, key="duration")
    if kind == "minimum_torque" and problem.duration is None:
        raise InputError("minimum_torque needs a fixed duration (the key 'duration' [s])",
                         file=file, key="duration")
    for name, arr in (("velocity", lim.velocity), ("effort", lim.effort)):
        if np.any(~(arr > 0)):
            raise InputError(f"{name} limits must be positive", file=file, key="limits")
    _check_joint(problem.start, "start", problem, start=True)
    for i, target in enumerate(problem.via):
        _check_target(target, f"via[{i}]", problem)
    _check_target(problem.goal, "goal", problem)


def _vector(value, size: int, key: str, file) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise InputError(f"must be {size} finite numbers, got {np.shape(value)}", file=file,
                         key=key)
    return arr


def _check_target(target, key: str, problem: Problem) -> None:
    if isinstance(target, ToolTarget):
        file = problem.source or None
        _vector(target.position, 3, f"{key}.tool_position", file)
        if target.axis is not None:
            axis = _vector(target.axis, 3, f"{key}.tool_axis", file)
            if np.linalg.norm(axis) < 1e-9:
                raise InputError("must be a nonzero direction", file=file,
                                 key=f"{key}.tool_axis")
    elif isinstance(target, JointTarget):
        _check_joint(target, key, problem)
    else:
        raise InputError(f"must be a joint target or a tool target, got {type(target).__name__}",
                         file=problem.source or None, key=key)


def _check_joint(target, key: str, problem: Problem, start: bool = False) -> None:
    file = problem.source or None
    if not isinstance(target, JointTarget):
        raise InputError("must be joint positions", file=file, key=key)
    lim = problem.limits
    n = problem.robot.n
    q = _vector(target.positions, n, f"{key}.positions", file)
    outside = position_violation(q, problem.robot.model, lim)
    if outside:
        raise InputError(outside[1], file=file, key=f"{key}.positions")
    if target.velocities is not None:
        v = _vector(target.velocities, n, f"{key}.velocities", file)
        too_fast = velocity_violation(v, problem.robot.model, lim)
        if too_fast:
            raise InputError(too_fast[1], file=file, key=f"{key}.velocities")
