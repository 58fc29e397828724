r"""Denavit-Hartenberg tables as one way to produce the kinematic chain of
:mod:`planner.model`.

A standard (distal) DH joint ``i`` with constants ``a, alpha, d, theta`` gives

.. math::
    {}^{i-1}A_i = R_z(\theta + q) T_z(d) T_x(a) R_x(\alpha)   \quad\text{(revolute)}, \qquad
    R_z(\theta) T_z(d + q) T_x(a) R_x(\alpha)                 \quad\text{(prismatic)},

and link ``i``'s mass properties are given in DH frame ``i``, at the link's distal end.
Because ``R_z`` and ``T_z`` commute, ``A_i = R_z(\theta) T_z(d) M(q) E_i`` with
``E_i = T_x(a_i) R_x(\alpha_i)`` and ``M`` the motion about (along) z. So the chain's
frame ``i`` is placed at DH frame ``i-1`` times ``R_z(\theta_i) T_z(d_i)`` (on joint i's
axis), with

- ``origin_i = E_{i-1} R_z(\theta_i) T_z(d_i)`` (``E_0`` the identity), ``axis_i = z``;
- link ``i``'s centre of mass ``E_i c`` and inertia ``R_x(\alpha_i) I R_x(\alpha_i)^T``;
- ``flange = E_n``: DH frame ``n``, in which the tool is given; a collision shape of
  link ``i`` given in DH frame ``i`` is moved by ``E_i``.

Every quantity (fk, Jacobian, efforts, mass matrix) is the DH chain's to rounding
(``tests/test_dh.py`` compares with a frozen copy of the DH formulas).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.model import (
    COULOMB_WIDTH,
    Joint,
    JointLimits,
    LinkShape,
    RobotModel,
    inertia_matrix,
)

DH_JOINT_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True)
class DHJoint:
    """One row of a standard DH table, with its link.

    Attributes:
        name: joint name.
        type: 'revolute' or 'prismatic'.
        a, alpha, d, theta: DH constants [m, rad, m, rad]; the joint variable adds to
            theta (revolute) or d (prismatic).
        limits: the joint's limits.
        mass: link mass [kg].
        com: centre of mass in DH frame i [m], shape (3,).
        inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass, in DH frame i
            [kg m^2].
        viscous, coulomb, armature, coulomb_width: as :class:`planner.model.Joint`.
    """

    name: str
    type: str
    a: float
    alpha: float
    d: float
    theta: float
    limits: JointLimits
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    viscous: float = 0.0
    coulomb: float = 0.0
    armature: float = 0.0
    coulomb_width: float = COULOMB_WIDTH

    @property
    def is_revolute(self) -> bool:
        return self.type == "revolute"


def _clean(x: float) -> float:
    """Round a constant's trigonometry so that 90 and 180 degrees give exact 0 and 1."""
    return float(np.round(x)) if abs(x - np.round(x)) < 1e-15 else float(x)


def rot_x(angle: float) -> np.ndarray:
    """(4, 4) rotation about x, with exact zeros and ones at multiples of 90 degrees."""
    c, s = _clean(np.cos(angle)), _clean(np.sin(angle))
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def rot_z(angle: float) -> np.ndarray:
    """(4, 4) rotation about z, with exact zeros and ones at multiples of 90 degrees."""
    c, s = _clean(np.cos(angle)), _clean(np.sin(angle))
    T = np.eye(4)
    T[0:2, 0:2] = [[c, -s], [s, c]]
    return T


def translation(x: float, y: float, z: float) -> np.ndarray:
    """(4, 4) translation [m]."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def distal(joint: DHJoint) -> np.ndarray:
    """``E = Tx(a) Rx(alpha)``: DH frame i in the chain's frame i, (4, 4)."""
    return translation(joint.a, 0.0, 0.0) @ rot_x(joint.alpha)


def _nested(T: np.ndarray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(x) for x in row) for row in T)


def chain_joints(table: tuple[DHJoint, ...] | list[DHJoint]
                 ) -> tuple[tuple[Joint, ...], np.ndarray]:
    """The chain's joints of a DH table, and the flange ``E_n`` (4, 4)."""
    joints = []
    before = np.eye(4)  # E_{i-1}
    for dh in table:
        E = distal(dh)
        R = E[:3, :3]
        com = E[:3, :3] @ np.array(dh.com, float) + E[:3, 3]
        I = R @ inertia_matrix(dh.inertia) @ R.T  # noqa: E741 (the inertia tensor)
        joints.append(Joint(
            name=dh.name, type=dh.type, limits=dh.limits, mass=dh.mass,
            com=tuple(float(x) for x in com),
            inertia=(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]),
            origin=_nested(before @ rot_z(dh.theta) @ translation(0.0, 0.0, dh.d)),
            axis=(0.0, 0.0, 1.0),
            viscous=dh.viscous, coulomb=dh.coulomb, armature=dh.armature,
            coulomb_width=dh.coulomb_width,
        ))
        before = E
    return tuple(joints), before


def chain_shape(shape: LinkShape, table: tuple[DHJoint, ...] | list[DHJoint]) -> LinkShape:
    """A collision shape given in DH frame ``shape.link``, moved into the chain's frame."""
    E = distal(table[shape.link - 1])

    def move(p):
        return tuple(float(x) for x in E[:3, :3] @ np.array(p, float) + E[:3, 3])

    return replace(shape, a=move(shape.a), b=move(shape.b))


def dh_model(name: str, table, **fields) -> RobotModel:
    """A :class:`~planner.model.RobotModel` of a DH table.

    Args:
        name: robot name.
        table: the :class:`DHJoint` rows from base to tool.
        fields: any other :class:`RobotModel` field (``tool_offset`` in DH frame n,
            ``payload``, ``gravity``, ``collision`` with shapes in DH frames, ...).
    """
    table = tuple(table)
    joints, flange = chain_joints(table)
    collision = fields.pop("collision", None)
    if collision is not None:
        fields["collision"] = replace(
            collision, shapes=tuple(chain_shape(s, table) for s in collision.shapes))
    return RobotModel(name=name, joints=joints, flange=_nested(flange), dh=table, **fields)


__all__ = ["DHJoint", "DH_JOINT_TYPES", "chain_joints", "chain_shape", "dh_model", "distal"]
