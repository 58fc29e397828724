"""The problem a scenario describes, as validated values: what the solvers consume.

A scenario file is read into a :class:`Problem` by :func:`planner.io.load_scenario`;
code and notebooks may also build one directly. Each option's default, range and choices
are declared once, on its field (:func:`planner.options.option`): the reader, the command
line's overrides and the solvers' checks all use that declaration.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np

from planner.errors import InputError
from planner.geometry.shapes import Obstacle, Sphere
from planner.limits import Limits, LimitScales, ToolLimits
from planner.options import option, spec_of
from planner.robot import Robot

Scheme = Literal["hermite_simpson", "trapezoidal"]
Method = Literal["collocation", "retime"]
Solver = Literal["ipopt", "fatrop"]
SCHEMES: tuple[str, ...] = get_args(Scheme)
METHODS: tuple[str, ...] = get_args(Method)
SOLVERS: tuple[str, ...] = get_args(Solver)
MAX_DURATION = 3600.0  # [s]
MAX_WEIGHT = 1e6  # of an objective term
MAX_ROWS = 2_000_000  # samples per exported file: beyond this the files are too large to use
MAX_INTERVALS = 2000  # mesh intervals, given or reached by refinement
DEFAULT_CLEARANCE = 0.005  # [m] between links and obstacles


@dataclass(frozen=True, eq=False)
class JointTarget:
    """A joint-space point.

    Attributes:
        positions: joint positions [rad or m], shape (n,).
        velocities: joint velocities [rad/s or m/s], shape (n,), or None: zero (at rest)
            for a start or goal, free for a via point.
        accelerations: joint accelerations [rad/s^2 or m/s^2], shape (n,), or None:
            zero at a start or goal planned under jerk limits (the only plans that use
            them), free otherwise.
    """

    positions: np.ndarray
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class ToolTarget:
    """A task-space point: where the tool frame's origin must be, and optionally where its
    approach axis (``RobotModel.tool_axis``) must point.

    Attributes:
        position: tool origin in the base frame [m], shape (3,).
        axis: unit direction in the base frame, shape (3,), or None for any.
    """

    position: np.ndarray
    axis: np.ndarray | None = None


Target = JointTarget | ToolTarget


def reached_at_rest(target: Target) -> bool:
    """Whether a start or goal is at rest: a tool target always (it is reached at rest),
    a joint target unless it gives a non-zero velocity."""
    return isinstance(target, ToolTarget) or target.velocities is None \
        or not np.any(target.velocities)


@dataclass(frozen=True)
class Objective:
    """Weights of ``time_weight * T + torque_weight * integral sum_i (tau_i/effort_i)^2 dt``.

    ``minimum_time`` is (1, 0) with a free duration; ``minimum_torque`` is (0, 1) with a
    fixed duration; anything else is a weighted objective.
    """

    time_weight: float = option(1.0, nonnegative=True, high=MAX_WEIGHT)
    torque_weight: float = option(0.0, nonnegative=True, high=MAX_WEIGHT)

    def problem(self) -> str | None:
        """Why these weights make no objective (a sentence), or None."""
        for name in ("time_weight", "torque_weight"):
            reason = spec_of(Objective, name).problem(getattr(self, name))
            if reason:
                return f"the {name.replace('_', ' ')} {reason}"
        if self.time_weight == 0 and self.torque_weight == 0:
            return "at least one of the weights time and torque must be greater than zero"
        return None

    @property
    def kind(self) -> str:
        if self.torque_weight == 0.0:
            return "minimum_time"
        if self.time_weight == 0.0:
            return "minimum_torque"
        return "weighted"

    @classmethod
    def minimum_time(cls) -> Objective:
        return cls(1.0, 0.0)

    @classmethod
    def minimum_torque(cls) -> Objective:
        return cls(0.0, 1.0)


# How the first solve on a refined mesh starts (CollocationOptions.refine_start).
REFINE_STARTS = ("near", "multipliers", "multipliers_and_limits")


@dataclass(frozen=True)
class CollocationOptions:
    """How the motion is transcribed (see ``docs/collocation.md``).

    Attributes:
        scheme: 'hermite_simpson' or 'trapezoidal'.
        intervals: number of mesh intervals (over the whole motion).
        regularization: weight of the smoothing term added to minimum-time objectives
            (0: none); it changes the minimum time by well under 0.1 %.
        interior_bounds: bound the inner Bernstein coefficients of each interval's
            velocity, acceleration and effort interpolants in the NLP.
        refine_rounds: how many times the NLP may be solved again with tightened bounds
            where a limit is exceeded between collocation points.
        scale_objective: scale the objective to a fixed value at the initial guess.
        accuracy: the largest accepted local integration error of the planned efforts,
            relative (``integration_error_relative`` of the verification); above it the
            mesh is refined where the error is.
        max_intervals: the most intervals mesh refinement may reach.
        mesh_rounds: how many times the mesh may be refined (0: never).
        solver: the NLP solver: 'ipopt', or 'fatrop' on the stage-form transcription
            (trapezoidal scheme, joint-space targets; see ``planner.collocation.fatrop``).
        clearance_between_points: bound the clearance between consecutive collocation
            points in the NLP (not only at them); off only to study what it prevents.
        refine_start: how the first solve on a refined mesh starts from the previous
            mesh's solution: 'near' (the solution alone, a small barrier parameter),
            'multipliers' (warm, with its multipliers carried over by
            :mod:`planner.collocation.warm`) or 'multipliers_and_limits' (and the
            fractions of the limits the check between points tightened); measured in
            ``benchmarks/RESULTS.md``, not better than 'near' over the first refinement.
    """

    scheme: Scheme = option("hermite_simpson", key="collocation.scheme", choices=SCHEMES)
    intervals: int = option(50, key="collocation.intervals", low=2, high=MAX_INTERVALS)
    accuracy: float = option(1e-3, key="collocation.accuracy", positive=True, high=1.0)
    max_intervals: int = option(MAX_INTERVALS, key="collocation.max_intervals", low=2,
                                high=MAX_INTERVALS)
    mesh_rounds: int = option(6, key="collocation.mesh_rounds", low=0, high=20)
    regularization: float = option(1e-4, nonnegative=True)
    interior_bounds: bool = option(True)
    refine_rounds: int = option(6, low=0, high=100)
    scale_objective: bool = option(True)
    solver: Solver = option("ipopt", key="collocation.solver", choices=SOLVERS)
    clearance_between_points: bool = option(True)
    refine_start: str = option("near", choices=REFINE_STARTS)


@dataclass(frozen=True)
class RetimeOptions:
    """TOPPRA settings.

    Attributes:
        gridpoints: number of path gridpoints, or None for the default choice.
        start_speed, end_speed: path speed ds/dt at the ends [1/s] (0: at rest).
    """

    gridpoints: int | None = option(None, kind=int, key="retime.gridpoints", low=2,
                                   high=20000, optional=True)
    start_speed: float = option(0.0, key="retime.start_speed", nonnegative=True, high=1e3)
    end_speed: float = option(0.0, key="retime.end_speed", nonnegative=True, high=1e3)


def _split_obstacles(robot: Robot, obstacles: tuple, margin: float) -> tuple[tuple, tuple]:
    """``obstacles`` as (those some link can come within ``margin`` of, the others);
    more of the first than MAX_OBSTACLES is an InputError keyed ``obstacles``. (The
    links are kept clear of each other with every obstacle out of reach too: the
    self-collision pairs do not ride on the obstacles kept,
    :func:`planner.geometry.keeps_links_apart`.)"""
    if not obstacles:
        return (), ()
    from planner.geometry.model_shapes import model_geometry  # the geometry sits above
    from planner.geometry.reach import MAX_OBSTACLES, reachable

    geo = model_geometry(robot.model)
    can = reachable(robot.model, geo.shapes, geo.moving, obstacles, float(margin))
    near = tuple(ob for ob, c in zip(obstacles, can, strict=True) if c)
    if len(near) > MAX_OBSTACLES:
        raise InputError(f"{len(near)} obstacles lie within reach of the arm; at most "
                         f"{MAX_OBSTACLES} are accepted (each adds rows at every point of "
                         f"the motion; {len(obstacles) - len(near)} more lie out of reach "
                         "and would be left out)", key="obstacles")
    return near, tuple(ob for ob, c in zip(obstacles, can, strict=True) if not c)


@dataclass(frozen=True, eq=False)
class Problem:
    """A motion to plan.

    Attributes:
        robot: the arm (its model includes any payload).
        start: the start state (velocities None: at rest).
        goal: the goal (joint or tool target; a goal is reached at rest unless its
            velocities are given).
        via: points to pass on the way, at free times, in order.
        objective: what to minimise.
        duration: fixed duration [s] for minimum torque; an upper bound otherwise; None
            for none.
        limits: the limits in force; None (the default) derives them from the model's
            limits and ``scales``. Limits given directly are used as they are.
        method: 'collocation' or 'retime'.
        path: retime only: joint-space waypoints between start and goal, each shape (n,).
        collocation: transcription options.
        retime: TOPPRA options.
        output_rate: samples per second in the exported files [1/s].
        name: the problem's name (the scenario file's stem).
        source: the scenario file, or ''.
        obstacles: obstacles in the base frame, each a ``Sphere``, ``Box``, ``Capsule`` or
            ``HalfSpace`` of :mod:`planner.geometry` (a ``(center, radius)`` pair is
            taken as a sphere); every link avoids every one, and with any obstacle
            given (even every one out of reach) the non-adjacent links avoid each
            other too. Those that no link can come
            within ``clearance`` of are moved to ``far_obstacles`` on construction
            (:func:`planner.geometry.reach.reachable`); more than
            :data:`~planner.geometry.reach.MAX_OBSTACLES` within reach is an InputError.
        clearance: the margin [m] every link keeps from every obstacle (and from the
            other links), everywhere along the motion.
        scales: the fractions of the model's velocity, acceleration and effort limits
            planned under; None (the default) takes those the limits were derived
            with, else 1. It stays None for limits given directly.
        far_obstacles: the obstacles given that no link can reach (beyond the arm's
            reach plus the margin): they cannot matter and are left out of the planning,
            the check and the drawing; kept to be counted in reports.
        tool_limits: bounds on the tool's speed and tilt (``limits.tool_speed``,
            ``limits.tool_tilt``), none by default.
        constraints: constraints of this problem beyond the registered ones
            (:class:`planner.constraints.Constraint` instances, each with its own name):
            the extension point for a limit of a script's own.
    """

    robot: Robot
    start: JointTarget
    goal: Target
    via: tuple[Target, ...] = ()
    objective: Objective = field(default_factory=Objective)
    duration: float | None = option(None, kind=float, key="duration", positive=True,
                                    high=MAX_DURATION, optional=True)
    limits: Limits | None = None
    method: Method = option("collocation", key="method", choices=METHODS)
    path: tuple[np.ndarray, ...] = ()
    collocation: CollocationOptions = field(default_factory=CollocationOptions)
    retime: RetimeOptions = field(default_factory=RetimeOptions)
    output_rate: float = option(100.0, key="output.rate", positive=True, high=10000.0)
    name: str = "problem"
    source: str = ""
    obstacles: tuple[Obstacle, ...] = ()
    scales: LimitScales | None = None
    clearance: float = option(DEFAULT_CLEARANCE, key="clearance", nonnegative=True, high=1.0)
    tool_limits: ToolLimits = field(default_factory=ToolLimits)
    constraints: tuple = ()
    far_obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "constraints", tuple(self.constraints))
        given = tuple(Sphere(ob[0], ob[1]) if isinstance(ob, tuple) else ob
                      for ob in (*self.obstacles, *self.far_obstacles))
        near, far = _split_obstacles(self.robot, given, self.clearance)
        object.__setattr__(self, "obstacles", near)
        object.__setattr__(self, "far_obstacles", far)
        derived = self.limits is None or (self.limits.scales is not None
                                          and self.scales not in (None, self.limits.scales))
        if derived:  # none given, or derived with other scales (a replaced ``scales``)
            scales = self.scales or LimitScales()
            rates = None if self.limits is None else self.limits.rates  # kept when rescaled
            object.__setattr__(self, "limits", Limits.from_model(self.robot.model, scales,
                                                                 rates=rates))
        if self.scales is None:
            object.__setattr__(self, "scales", self.limits.scales)
