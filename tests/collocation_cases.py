"""Shared problems and independent references for the collocation tests.

The references do not use the planner's own dynamics: inverse dynamics and tool poses
come from Pinocchio (built from the same model by ``planner.pinocchio_model``), limit
usage is recomputed here from the samples.
"""

from __future__ import annotations

import numpy as np

from planner.limits import Limits
from planner.problem import SCHEMES as SCHEMES  # re-exported for the tests
from planner.problem import CollocationOptions, JointTarget, Objective, Problem
from planner.robot import Robot
from planner.trajectory import Trajectory

Q_START = np.zeros(5)
Q_GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])
# name -> (objective, fixed duration or None)
OBJECTIVES = {
    "minimum_time": (Objective.minimum_time(), None),
    "minimum_torque": (Objective.minimum_torque(), 0.9),
    "weighted": (Objective(1.0, 0.2), None),
}


def reference_problem(robot: Robot, scheme: str, intervals: int,
                      objective: str = "minimum_time", **changes) -> Problem:
    """The reference motion (Q_START to Q_GOAL at rest) with the given objective, on the
    given mesh as it is (accuracy 1: these cases test the schemes on fixed small meshes;
    mesh refinement has its own tests in test_certificate.py)."""
    obj, duration = OBJECTIVES[objective]
    kw = dict(objective=obj, duration=duration,
              collocation=CollocationOptions(scheme=scheme, intervals=intervals, accuracy=1.0))
    kw.update(changes)
    return Problem(robot, JointTarget(Q_START), JointTarget(Q_GOAL), **kw)


class PinocchioOracle:
    """Inverse dynamics and tool positions of a model, computed by Pinocchio."""

    def __init__(self, robot: Robot) -> None:
        import pinocchio as pin

        from planner.pinocchio_model import to_pinocchio

        self.pin = pin
        self.model, self.tool = to_pinocchio(robot.model)
        self.data = self.model.createData()

    def rnea(self, q, qd, qdd) -> np.ndarray:
        """Efforts, shape (m, n), for states of shape (m, n)."""
        return np.array([self.pin.rnea(self.model, self.data, a, b, c).copy()
                         for a, b, c in zip(q, qd, qdd, strict=True)])

    def tool_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)) of the tool frame at q."""
        self.pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))
        placement = self.data.oMf[self.tool]
        return placement.translation.copy(), placement.rotation.copy()


def dense_usage(traj: Trajectory, limits: Limits, oracle: PinocchioOracle,
                per_interval: int = 20) -> dict[str, float]:
    """Worst usage of each kind of limit at ``per_interval`` samples per interval, with
    the efforts from Pinocchio."""
    nodes = traj.node_times
    s = np.linspace(0.0, 1.0, per_interval + 1)
    t = np.unique((nodes[:-1, None] + np.diff(nodes)[:, None] * s[None, :]).ravel())
    q, qd, qdd = traj.q_poly(t), traj.qd_poly(t), traj.qdd_poly(t)
    tau = oracle.rnea(q, qd, qdd)
    mid, half = 0.5 * (limits.upper + limits.lower), 0.5 * (limits.upper - limits.lower)
    acc = np.where(np.isfinite(limits.acceleration), limits.acceleration, np.inf)
    return {
        "position": float(np.max(np.abs(q - mid) / half)),
        "velocity": float(np.max(np.abs(qd) / limits.velocity)),
        "acceleration": float(np.max(np.abs(qdd) / acc)),
        "effort": float(np.max(np.abs(tau) / limits.effort)),
    }
