"""An optimal-control trajectory planner for serial robot arms (DH tables or URDF files).

Typical use::

    import planner
    problem = planner.load_scenario("scenarios/reference.yaml")
    result = planner.plan(problem)
    planner.write_outputs(result, "out/reference")
"""

from planner.dh import DHJoint
from planner.errors import InputError, NoSolutionError, PlannerError
from planner.export import write_outputs
from planner.io import load_model, load_robot, load_scenario, read_trajectory_json
from planner.limits import Limits, LimitScales
from planner.model import Joint, JointLimits, Payload, RobotModel
from planner.planning import plan
from planner.problem import (
    CollocationOptions,
    JointTarget,
    Objective,
    Problem,
    RetimeOptions,
    ToolTarget,
)
from planner.result import PlanResult, Status
from planner.robot import Robot
from planner.sweeps import SweepResult, read_sweep, sweep
from planner.trajectory import LimitUsage, Samples, Trajectory

__version__ = "0.1.0"

__all__ = [
    "CollocationOptions",
    "DHJoint",
    "InputError",
    "Joint",
    "JointLimits",
    "JointTarget",
    "LimitScales",
    "LimitUsage",
    "Limits",
    "NoSolutionError",
    "Objective",
    "Payload",
    "PlanResult",
    "PlannerError",
    "Problem",
    "RetimeOptions",
    "Robot",
    "RobotModel",
    "Samples",
    "Status",
    "SweepResult",
    "ToolTarget",
    "Trajectory",
    "load_model",
    "load_robot",
    "load_scenario",
    "plan",
    "read_sweep",
    "read_trajectory_json",
    "sweep",
    "write_outputs",
]
