"""A frozen copy of the planner's Denavit-Hartenberg dynamics as it was before the model
became a kinematic chain (commit 57da29c, planner/dynamics.py): the reference that every
DH model must still match (tests/test_dh.py). Do not edit it to follow the planner.

It works on a ``DHTable`` (the DH rows with their links in DH frame i, the tool offset in
DH frame n, the payload in the tool frame, gravity).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from planner.dh import DHJoint as Joint
from planner.model import Payload, inertia_matrix


@dataclass(frozen=True)
class DHTable:
    """What the frozen formulas read of a DH model."""

    joints: tuple
    tool_offset: tuple = tuple(tuple(r) for r in np.eye(4))
    payload: Payload = Payload()
    gravity: tuple = (0.0, 0.0, -9.81)

    @property
    def n(self) -> int:
        return len(self.joints)


RobotModel = DHTable

Z0 = ca.DM([0.0, 0.0, 1.0])


def dh_transform_expr(joint: Joint, q: ca.SX) -> ca.SX:
    """``parent_T_child`` of one standard-DH joint, (4, 4) SX.

    Args:
        joint: the joint's DH constants.
        q: joint variable [rad or m] (SX scalar).
    """
    theta = joint.theta + (q if joint.is_revolute else 0)
    d = joint.d + (0 if joint.is_revolute else q)
    ct, st = ca.cos(theta), ca.sin(theta)
    ca_, sa = np.cos(joint.alpha), np.sin(joint.alpha)
    # Round the constant trigonometry of alpha so that 90 and 180 degrees give exact 0/1.
    ca_, sa = _clean(ca_), _clean(sa)
    T = ca.SX.zeros(4, 4)
    T[0, 0], T[0, 1], T[0, 2], T[0, 3] = ct, -st * ca_, st * sa, joint.a * ct
    T[1, 0], T[1, 1], T[1, 2], T[1, 3] = st, ct * ca_, -ct * sa, joint.a * st
    T[2, 1], T[2, 2], T[2, 3] = sa, ca_, d
    T[3, 3] = 1.0
    return T


def _clean(x: float) -> float:
    return float(np.round(x)) if abs(x - np.round(x)) < 1e-15 else float(x)


def link_transforms_expr(model: RobotModel, q: ca.SX) -> list[ca.SX]:
    """``base_T_i`` for i = 1..n, each (4, 4) SX."""
    T = ca.SX.eye(4)
    out = []
    for i, joint in enumerate(model.joints):
        T = T @ dh_transform_expr(joint, q[i])
        out.append(T)
    return out


def tool_transform_expr(model: RobotModel, q: ca.SX) -> ca.SX:
    """``base_T_tool``, (4, 4) SX."""
    return link_transforms_expr(model, q)[-1] @ ca.DM(np.array(model.tool_offset))


def jacobian_expr(model: RobotModel, q: ca.SX) -> ca.SX:
    """Geometric Jacobian of the tool frame in the base frame, (6, n) SX.

    Rows 0-2 map qd to the tool origin's linear velocity [m/s], rows 3-5 to the tool's
    angular velocity [rad/s]. Column i is built from the axis ``z_{i-1}`` and origin
    ``o_{i-1}`` of frame i-1: ``[z x (o_tool - o), z]`` (revolute) or ``[z, 0]``
    (prismatic).
    """
    frames = [ca.SX.eye(4)] + link_transforms_expr(model, q)
    o_tool = tool_transform_expr(model, q)[:3, 3]
    cols = []
    for i, joint in enumerate(model.joints):
        z = frames[i][:3, 2]
        o = frames[i][:3, 3]
        if joint.is_revolute:
            cols.append(ca.vertcat(ca.cross(z, o_tool - o), z))
        else:
            cols.append(ca.vertcat(z, ca.SX.zeros(3)))
    return ca.horzcat(*cols)


@dataclass(frozen=True)
class LinkInertia:
    """Mass properties of one link in its own frame: mass [kg], com [m], inertia (3, 3)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def link_inertias(model: RobotModel) -> list[LinkInertia]:
    """Each link's mass properties, the payload lumped into the last link."""
    links = [LinkInertia(j.mass, np.array(j.com, float), inertia_matrix(j.inertia))
             for j in model.joints]
    p = model.payload
    if p.mass > 0:
        last = links[-1]
        tool = np.array(model.tool_offset)
        r_p = tool[:3, :3] @ np.array(p.position) + tool[:3, 3]
        m = last.mass + p.mass
        c = (last.mass * last.com + p.mass * r_p) / m

        def shift(mass: float, r: np.ndarray) -> np.ndarray:
            return mass * (float(r @ r) * np.eye(3) - np.outer(r, r))

        inertia = last.inertia + shift(last.mass, last.com - c) + shift(p.mass, r_p - c)
        links[-1] = LinkInertia(m, c, inertia)
    return links


@dataclass(frozen=True)
class LinkKinematics:
    """Per-link quantities of the forward recursion, each (3, 1) SX in frame i.

    Attributes:
        w: angular velocity [rad/s].
        dw: angular acceleration [rad/s^2].
        v: linear velocity of the frame origin [m/s].
        a: linear acceleration of the frame origin, gravity included as -g [m/s^2].
        a_c: linear acceleration of the centre of mass [m/s^2].
        v_c: linear velocity of the centre of mass [m/s].
        R: ``{i-1}_R_i``, (3, 3) SX.
        p: origin of frame i seen from origin i-1, in frame i [m].
    """

    w: ca.SX
    dw: ca.SX
    v: ca.SX
    a: ca.SX
    v_c: ca.SX
    a_c: ca.SX
    R: ca.SX
    p: ca.SX


def forward_recursion_expr(
    model: RobotModel, q: ca.SX, qd: ca.SX, qdd: ca.SX, gravity: bool = True
) -> list[LinkKinematics]:
    """The outward recursion of the Newton-Euler method (velocities and accelerations).

    Args:
        model: the robot.
        q, qd, qdd: joint positions, velocities, accelerations, (n, 1) SX.
        gravity: include gravity as the base acceleration ``-g``.
    """
    w = ca.SX.zeros(3)
    dw = ca.SX.zeros(3)
    v = ca.SX.zeros(3)
    a = -ca.DM(model.gravity) if gravity else ca.SX.zeros(3)
    out = []
    for i, (joint, inertia) in enumerate(zip(model.joints, link_inertias(model), strict=True)):
        T = dh_transform_expr(joint, q[i])
        R = T[:3, :3]  # {i-1}_R_i
        Rt = R.T  # i_R_{i-1}
        p = Rt @ T[:3, 3]  # origin i from origin i-1, in frame i
        if joint.is_revolute:
            w_new = Rt @ (w + Z0 * qd[i])
            dw_new = Rt @ (dw + Z0 * qdd[i] + ca.cross(w, Z0 * qd[i]))
            v_new = Rt @ v + ca.cross(w_new, p)
            a_new = Rt @ a + ca.cross(dw_new, p) + ca.cross(w_new, ca.cross(w_new, p))
        else:
            w_new = Rt @ w
            dw_new = Rt @ dw
            v_new = Rt @ (v + Z0 * qd[i]) + ca.cross(w_new, p)
            a_new = (
                Rt @ (a + Z0 * qdd[i])
                + ca.cross(dw_new, p)
                + 2 * ca.cross(w_new, Rt @ (Z0 * qd[i]))
                + ca.cross(w_new, ca.cross(w_new, p))
            )
        rc = ca.DM(inertia.com)
        v_c = v_new + ca.cross(w_new, rc)
        a_c = a_new + ca.cross(dw_new, rc) + ca.cross(w_new, ca.cross(w_new, rc))
        out.append(LinkKinematics(w_new, dw_new, v_new, a_new, v_c, a_c, R, p))
        w, dw, v, a = w_new, dw_new, v_new, a_new
    return out


def backward_recursion_expr(
    model: RobotModel, kin: list[LinkKinematics]
) -> list[tuple[ca.SX, ca.SX]]:
    r"""The inward recursion of the Newton-Euler method (forces and moments).

    For i = n..1, everything in frame i, ``f_i`` and ``n_i`` are the force [N] and the
    moment [N m] about the origin of frame i-1 that link i-1 exerts on link i:

    .. math::
        f_i &= {}^iR_{i+1} f_{i+1} + m_i a_{ci} \\
        n_i &= {}^iR_{i+1} n_{i+1} + p_i \times ({}^iR_{i+1} f_{i+1})
               + (p_i + r_{ci}) \times m_i a_{ci}
               + I_i \dot\omega_i + \omega_i \times I_i \omega_i

    where ``p_i`` runs from origin i-1 to origin i and ``r_ci`` from origin i to the
    centre of mass, and ``f_{n+1} = n_{n+1} = 0`` (no load beyond the payload, which is
    lumped into the last link).

    Args:
        model: the robot.
        kin: the output of :func:`forward_recursion_expr` for the same model.

    Returns:
        ``[(f_1, n_1), ..., (f_n, n_n)]``, each a (3, 1) SX in frame i.
    """
    links = link_inertias(model)
    f_next = ca.SX.zeros(3)
    n_next = ca.SX.zeros(3)
    R_next = ca.SX.eye(3)  # i_R_{i+1}
    out: list[tuple[ca.SX, ca.SX]] = [None] * model.n  # type: ignore[list-item]
    for i in reversed(range(model.n)):
        k, link = kin[i], links[i]
        F = link.mass * k.a_c
        I_c = ca.DM(link.inertia)  # about the centre of mass, frame i
        N = I_c @ k.dw + ca.cross(k.w, I_c @ k.w)
        f_out = R_next @ f_next
        f_i = f_out + F
        n_i = (
            R_next @ n_next
            + ca.cross(k.p, f_out)
            + ca.cross(k.p + ca.DM(link.com), F)
            + N
        )
        out[i] = (f_i, n_i)
        f_next, n_next, R_next = f_i, n_i, k.R
    return out


def coulomb_term(joint, qd):
    r"""The Coulomb friction effort of ``joint`` at velocity ``qd`` [N m or N]:
    ``coulomb * tanh(qd / coulomb_width)``, a smooth stand-in for ``coulomb * sign(qd)``
    (zero at rest, within 1 % of the full friction beyond 2.65 widths). Works on CasADi
    expressions and on numpy arrays."""
    if not joint.coulomb:
        return 0.0 * qd
    x = qd / joint.coulomb_width
    return joint.coulomb * (ca.tanh(x) if isinstance(x, (ca.SX, ca.MX, ca.DM)) else np.tanh(x))


def rnea_expr(
    model: RobotModel,
    q: ca.SX,
    qd: ca.SX,
    qdd: ca.SX,
    *,
    gravity: bool = True,
    friction: bool = True,
) -> ca.SX:
    r"""Joint efforts [N m or N] from the recursive Newton-Euler equations, (n, 1) SX.

    :func:`forward_recursion_expr`, then :func:`backward_recursion_expr`, then the
    projection on the joint axis ``b_{i-1} = {}^iR_{i-1} z_0`` (expressed in frame i):
    ``tau_i = b_{i-1} . n_i`` (revolute) or ``b_{i-1} . f_i`` (prismatic), plus the
    armature, viscous and Coulomb friction terms.

    Args:
        model: the robot.
        q, qd, qdd: joint positions, velocities, accelerations, (n, 1) SX.
        gravity: include gravity.
        friction: include viscous and Coulomb friction.
    """
    kin = forward_recursion_expr(model, q, qd, qdd, gravity=gravity)
    forces = backward_recursion_expr(model, kin)
    tau = []
    for i, (joint, k, (f_i, n_i)) in enumerate(zip(model.joints, kin, forces, strict=True)):
        b = k.R.T @ Z0  # axis z_{i-1} in frame i
        t = ca.dot(b, n_i) if joint.is_revolute else ca.dot(b, f_i)
        t = t + joint.armature * qdd[i]
        if friction:
            t = t + joint.viscous * qd[i] + coulomb_term(joint, qd[i])
        tau.append(t)
    return ca.vertcat(*tau)


@dataclass(frozen=True)
class DynamicsFunctions:
    """The casadi.Functions of one model, built once.

    Attributes:
        fk: q -> base_T_tool (4, 4).
        frames: q -> base_T_i stacked vertically, (4 n, 4).
        jacobian: q -> geometric Jacobian (6, n).
        rnea: (q, qd, qdd) -> tau (n,).
        mass_matrix: q -> M (n, n).
        gravity: q -> g(q) = rnea(q, 0, 0) (n,).
        bias: (q, qd) -> rnea(q, qd, 0) (n,).
        forward_dynamics: (q, qd, tau) -> qdd (n,).
        energy: (q, qd) -> (kinetic, potential) [J].
    """

    fk: ca.Function
    frames: ca.Function
    jacobian: ca.Function
    rnea: ca.Function
    mass_matrix: ca.Function
    gravity: ca.Function
    bias: ca.Function
    forward_dynamics: ca.Function
    energy: ca.Function


def energy_expr(model: RobotModel, q: ca.SX, qd: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Kinetic and potential energy [J] (rotor inertia counted in the kinetic energy)."""
    kin = forward_recursion_expr(model, q, qd, ca.SX.zeros(model.n), gravity=False)
    frames = link_transforms_expr(model, q)
    g = ca.DM(model.gravity)
    kinetic = 0
    potential = 0
    for k, link, T, joint, i in zip(
        kin, link_inertias(model), frames, model.joints, range(model.n), strict=True
    ):
        I_c = ca.DM(link.inertia)
        kinetic += 0.5 * link.mass * ca.dot(k.v_c, k.v_c) + 0.5 * ca.dot(k.w, I_c @ k.w)
        kinetic += 0.5 * joint.armature * qd[i] ** 2
        c_base = T[:3, :3] @ ca.DM(link.com) + T[:3, 3]
        potential -= link.mass * ca.dot(g, c_base)
    return kinetic, potential


def build_functions(model: RobotModel) -> DynamicsFunctions:
    """Build every casadi.Function of ``model`` (symbolic work done once)."""
    n = model.n
    q = ca.SX.sym("q", n)
    qd = ca.SX.sym("qd", n)
    qdd = ca.SX.sym("qdd", n)
    tau = ca.SX.sym("tau", n)

    frames = link_transforms_expr(model, q)
    T_tool = tool_transform_expr(model, q)
    J = jacobian_expr(model, q)
    rnea = rnea_expr(model, q, qd, qdd)
    # The mass matrix is the qdd-Jacobian of rnea (which is affine in qdd).
    M = ca.jacobian(rnea_expr(model, q, qd, qdd, gravity=False, friction=False), qdd)
    M = ca.substitute(M, qd, ca.SX.zeros(n))
    M = 0.5 * (M + M.T)
    g = ca.substitute(rnea_expr(model, q, qd, qdd, friction=False), ca.vertcat(qd, qdd),
                      ca.SX.zeros(2 * n))
    h = ca.substitute(rnea, qdd, ca.SX.zeros(n))
    qdd_fd = ca.solve(M, tau - h)
    kinetic, potential = energy_expr(model, q, qd)

    return DynamicsFunctions(
        fk=ca.Function("fk", [q], [T_tool], ["q"], ["base_T_tool"]),
        frames=ca.Function("frames", [q], [ca.vertcat(*frames)], ["q"], ["base_T_i"]),
        jacobian=ca.Function("jacobian", [q], [J], ["q"], ["J"]),
        rnea=ca.Function("rnea", [q, qd, qdd], [rnea], ["q", "qd", "qdd"], ["tau"]),
        mass_matrix=ca.Function("mass_matrix", [q], [M], ["q"], ["M"]),
        gravity=ca.Function("gravity", [q], [g], ["q"], ["g"]),
        bias=ca.Function("bias", [q, qd], [h], ["q", "qd"], ["h"]),
        forward_dynamics=ca.Function(
            "forward_dynamics", [q, qd, tau], [qdd_fd], ["q", "qd", "tau"], ["qdd"]
        ),
        energy=ca.Function("energy", [q, qd], [kinetic, potential], ["q", "qd"],
                           ["kinetic", "potential"]),
    )


def dh_frames_numpy(rows, q) -> list[np.ndarray]:
    """DH frames base_T_i for i = 0..n of DH rows at q, plain numpy."""
    T = np.eye(4)
    out = [T]
    for j, qi in zip(rows, q, strict=True):
        theta = j.theta + (qi if j.is_revolute else 0.0)
        d = j.d + (0.0 if j.is_revolute else qi)
        ct, st, ca_, sa = np.cos(theta), np.sin(theta), np.cos(j.alpha), np.sin(j.alpha)
        A = np.array([[ct, -st * ca_, st * sa, j.a * ct], [st, ct * ca_, -ct * sa, j.a * st],
                      [0, sa, ca_, d], [0, 0, 0, 1.0]])
        T = T @ A
        out.append(T)
    return out


def link_frames_numpy(rows, q) -> list[np.ndarray]:
    """The chain's link frames for i = 0..n of DH rows at q: DH frame i times the inverse
    of its distal offset Tx(a_i) Rx(alpha_i), i.e. on joint i's axis (planner.dh)."""
    out = [np.eye(4)]
    for T, j in zip(dh_frames_numpy(rows, q)[1:], rows, strict=True):
        c, s = np.cos(j.alpha), np.sin(j.alpha)
        E = np.array([[1, 0, 0, j.a], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])
        out.append(T @ np.linalg.inv(E))
    return out
