"""A Pinocchio model built from a planner model: the independent oracle of the tests.

Pinocchio (the pip package ``pin``) is a development dependency; this module imports it
only when called.
"""

from __future__ import annotations

import numpy as np

from planner.dynamics import link_inertias
from planner.model import RobotModel


def to_pinocchio(model: RobotModel):
    """Build a ``pinocchio.Model`` of the same chain, inertias and gravity.

    Each joint becomes a Pinocchio joint placed at its ``origin`` in its parent, about
    (or along) its axis (``RX``.. ``PZ`` for a coordinate axis, the unaligned joints
    otherwise); link i's inertia, already in the joint's frame, is appended to it. The
    payload is lumped into the last link, armature goes to ``model.armature``. Friction
    is not represented.

    Returns:
        (pin_model, tool_frame_id): the model and the id of an operational frame at
        the tool.
    """
    import pinocchio as pin

    pm = pin.Model()
    pm.name = model.name
    pm.gravity.linear = np.array(model.gravity, float)
    parent = 0
    for joint, inertia in zip(model.joints, link_inertias(model), strict=True):
        origin = joint.origin_matrix
        placement = pin.SE3(origin[:3, :3], origin[:3, 3])
        jid = pm.addJoint(parent, _joint_model(pin, joint), placement, joint.name)
        pm.appendBodyToJoint(jid, pin.Inertia(inertia.mass, inertia.com, inertia.inertia),
                             pin.SE3.Identity())
        parent = jid
    pm.armature = np.array([j.armature for j in model.joints], float)
    tool = model.n_T_tool
    frame_id = pm.addFrame(pin.Frame("tool", parent, 0, pin.SE3(tool[:3, :3], tool[:3, 3]),
                                     pin.FrameType.OP_FRAME))
    return pm, frame_id


def _joint_model(pin, joint):
    """The Pinocchio joint model of ``joint``'s type and axis."""
    axis = np.array(joint.axis, float)
    aligned = {(1, 0, 0): "X", (0, 1, 0): "Y", (0, 0, 1): "Z"}.get(tuple(axis))
    if joint.is_revolute:
        if aligned:
            return getattr(pin, f"JointModelR{aligned}")()
        return pin.JointModelRevoluteUnaligned(axis)
    if aligned:
        return getattr(pin, f"JointModelP{aligned}")()
    return pin.JointModelPrismaticUnaligned(axis)
