"""Shared cases and independent references of the retiming tests (not a test module)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from planner.limits import Limits
from planner.pinocchio_model import to_pinocchio
from planner.retime.path import build_path, make_gridpoints
from planner.robot import Robot

Q_START = np.zeros(5)
Q_GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])


def limits_with(limits: Limits, **arrays) -> Limits:
    """A copy of ``limits`` with some arrays replaced."""
    fields = {k: getattr(limits, k) for k in ("lower", "upper", "velocity", "acceleration",
                                               "effort")}
    fields.update({k: np.asarray(v, float) for k, v in arrays.items()})
    return Limits(**fields)


def random_waypoints(limits: Limits, count: int, seed: int) -> np.ndarray:
    """Seeded waypoints well inside the ranges (so the spline stays in range)."""
    rng = np.random.default_rng(seed)
    mid, half = (limits.upper + limits.lower) / 2, (limits.upper - limits.lower) / 2
    return mid + half * rng.uniform(-0.35, 0.35, size=(count, limits.n))


def oracle(robot: Robot):
    pm, _ = to_pinocchio(robot.model)
    return pm, pm.createData()


def pin_rnea(robot: Robot, q, qd, qdd) -> np.ndarray:
    """Pinocchio's rnea plus the closed-form friction ``V qd + Fc tanh(qd / w)`` (the
    model's smooth sign, width w), (N, n)."""
    pm, data = oracle(robot)
    tau = np.array([pin.rnea(pm, data, a, b, c).copy() for a, b, c in zip(q, qd, qdd,
                                                                           strict=True)])
    viscous = np.array([j.viscous for j in robot.model.joints])
    coulomb = np.array([j.coulomb for j in robot.model.joints])
    width = np.array([j.coulomb_width for j in robot.model.joints])
    return tau + viscous * qd + coulomb * np.tanh(qd / width)


def toppra_reference(robot: Robot, waypoints, limits: Limits, count: int) -> float:
    """Minimum time by toppra's own constraints with Pinocchio's rnea (and toppra's dry
    friction ``fs_coef`` set to the model's Coulomb friction), on the project's spline and
    gridpoints."""
    import toppra
    import toppra.algorithm
    import toppra.constraint as tc

    path, _ = build_path(waypoints, limits, robot.joint_names)
    s = make_gridpoints(path, count)
    pm, data = oracle(robot)
    interp = tc.DiscretizationType.Interpolation
    both = np.column_stack
    coulomb = np.array([j.coulomb for j in robot.model.joints])
    constraints = [
        tc.JointVelocityConstraint(both([-limits.velocity, limits.velocity])),
        tc.JointAccelerationConstraint(both([-limits.acceleration, limits.acceleration]),
                                       discretization_scheme=interp),
        tc.JointTorqueConstraint(lambda q, v, a: pin.rnea(pm, data, q, v, a).copy(),
                                 both([-limits.effort, limits.effort]), coulomb,
                                 discretization_scheme=interp)]
    ref = toppra.algorithm.TOPPRA(constraints, toppra.SplineInterpolator(path.knots,
                                                                         path.waypoints),
                                  gridpoints=s, solver_wrapper="seidel")
    _, sd, _ = ref.compute_parameterization(0.0, 0.0)
    return float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:])))
