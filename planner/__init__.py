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
from planner.trajectory import LimitUsage, Samples, Trajectory

__version__ = "0.1.0"

# imported on first use: a sweep brings process pools (multiprocessing,
# concurrent.futures) that a plan does not need
_LAZY = {"SweepResult": "planner.sweeps", "read_sweep": "planner.sweeps",
         "sweep": "planner.sweeps"}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'planner' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))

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
