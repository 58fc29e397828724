"""Pinocchio as the oracle of a URDF arm: its tool frame's placement and Jacobian, its
rnea (with the model's friction added in closed form: Pinocchio has none) and its mass
matrix, against the planner's on the same states (for tests/test_urdf.py and
tests/test_export_urdf.py)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def friction(robot, qd: np.ndarray) -> np.ndarray:
    """The model's viscous and smooth Coulomb friction at ``qd`` (N, n) [N m or N]."""
    j = robot.model.joints
    return (np.array([x.viscous for x in j]) * qd
            + np.array([x.coulomb for x in j])
            * np.tanh(qd / np.array([x.coulomb_width for x in j])))


def relative(ours, theirs) -> float:
    """The largest difference, relative to the larger of 1 and the reference's size."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    return float(np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))


def symmetric(upper: np.ndarray) -> np.ndarray:
    """The full matrix of crba's upper triangle."""
    upper = np.triu(upper)
    return upper + np.triu(upper, 1).T


def worst_differences(robot, pm, frame: str, q, qd, qdd) -> dict[str, float]:
    """{fk, jacobian, rnea, mass matrix}: the worst relative difference of the planner's
    ``robot`` from Pinocchio's model ``pm`` (its frame ``frame`` as the tool) on the
    states (each (N, n))."""
    data = pm.createData()
    fid = pm.getFrameId(frame)
    fk, J, tau, M = [], [], [], []
    for qk, qdk, qddk in zip(q, qd, qdd, strict=True):
        pin.forwardKinematics(pm, data, qk)
        fk.append(pin.updateFramePlacement(pm, data, fid).homogeneous.copy())
        J.append(pin.computeFrameJacobian(pm, data, qk, fid,
                                          pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).copy())
        tau.append(pin.rnea(pm, data, qk, qdk, qddk).copy())
        M.append(symmetric(pin.crba(pm, data, qk)))
    return {
        "fk": relative(robot.fk_batch(q), fk),
        "jacobian": relative([robot.jacobian(qk) for qk in q], J),
        "rnea": relative(robot.rnea_batch(q, qd, qdd), np.array(tau) + friction(robot, qd)),
        "mass matrix": relative([robot.mass_matrix(qk) for qk in q], M),
    }
