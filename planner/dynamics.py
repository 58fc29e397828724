r"""Symbolic kinematics and recursive Newton-Euler dynamics of a kinematic chain, in
CasADi SX.

The chain is :mod:`planner.model`'s: ``{i-1}_T_i = origin_i M_i(q_i)`` with joint i's
axis ``s_i`` fixed in frame i and through its origin. The inverse dynamics follows the
form of the seed chapter: link ``i``'s angular velocity ``w_i``, angular acceleration
``dw_i`` and frame-origin linear acceleration ``a_i`` are propagated outwards, each
expressed in the link's own frame ``i``; gravity enters as an upward acceleration of the
base, ``a_0 = -g``; then the centroidal acceleration

.. math:: a_{ci} = a_i + \dot\omega_i \times r_{ci} + \omega_i \times (\omega_i \times r_{ci})

and the backward recursion of the force ``f_i`` and moment ``n_i`` that link ``i-1``
exerts on link ``i`` about the origin of frame ``i`` (the formulas are in
:func:`backward_recursion_expr`), and the projection on the joint axis:
``tau_i = s_i . n_i`` (revolute) or ``s_i . f_i`` (prismatic).

Functions whose name ends in ``_expr`` return CasADi expressions; :func:`build_functions`
wraps them once per model into ``casadi.Function`` objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from planner.model import Joint, RobotModel


def _axis_rotation(axis: np.ndarray, q: ca.SX) -> ca.SX:
    """Rotation by ``q`` about the unit ``axis``, (3, 3) SX: the elementary rotation for
    an axis along a coordinate axis (exact zeros and ones), else Rodrigues' formula."""
    c, s = ca.cos(q), ca.sin(q)
    R = ca.SX.eye(3)
    k = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[k]) - 1.0) < 1e-15 and np.count_nonzero(axis) == 1:
        s = s if axis[k] > 0 else -s
        i, j = (k + 1) % 3, (k + 2) % 3
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R
    x, y, z = (float(v) for v in axis)
    K = ca.SX.zeros(3, 3)
    K[0, 1], K[0, 2], K[1, 0], K[1, 2], K[2, 0], K[2, 1] = -z, y, z, -x, -y, x
    return c * R + s * K + (1 - c) * ca.DM(np.outer(axis, axis))


def joint_transform_expr(joint: Joint, q: ca.SX) -> ca.SX:
    """``{i-1}_T_i = origin M(q)`` of one joint, (4, 4) SX.

    Args:
        joint: the joint's placement, axis and type.
        q: joint variable [rad or m] (SX scalar).
    """
    origin = ca.DM(joint.origin_matrix)
    axis = np.array(joint.axis, float)
    M = ca.SX.eye(4)
    if joint.is_revolute:
        M[:3, :3] = _axis_rotation(axis, q)
    else:
        M[:3, 3] = ca.DM(axis) * q
    return origin @ M


def link_transforms_expr(model: RobotModel, q: ca.SX) -> list[ca.SX]:
    """``base_T_i`` for i = 1..n (the link frames), each (4, 4) SX."""
    T = ca.SX.eye(4)
    out = []
    for i, joint in enumerate(model.joints):
        T = T @ joint_transform_expr(joint, q[i])
        out.append(T)
    return out


def tool_transform_expr(model: RobotModel, q: ca.SX) -> ca.SX:
    """``base_T_tool = base_T_n flange tool_offset``, (4, 4) SX."""
    return link_transforms_expr(model, q)[-1] @ ca.DM(model.n_T_tool)


def jacobian_expr(model: RobotModel, q: ca.SX) -> ca.SX:
    """Geometric Jacobian of the tool frame in the base frame, (6, n) SX.

    Rows 0-2 map qd to the tool origin's linear velocity [m/s], rows 3-5 to the tool's
    angular velocity [rad/s]. Column i is built from joint i's axis ``u`` and the origin
    ``o`` of frame i (on the axis), both in the base frame: ``[u x (o_tool - o), u]``
    (revolute) or ``[u, 0]`` (prismatic).
    """
    frames = link_transforms_expr(model, q)
    o_tool = tool_transform_expr(model, q)[:3, 3]
    cols = []
    for i, joint in enumerate(model.joints):
        u = frames[i][:3, :3] @ ca.DM(joint.axis)
        o = frames[i][:3, 3]
        if joint.is_revolute:
            cols.append(ca.vertcat(ca.cross(u, o_tool - o), u))
        else:
            cols.append(ca.vertcat(u, ca.SX.zeros(3)))
    return ca.horzcat(*cols)


@dataclass(frozen=True)
class LinkInertia:
    """Mass properties of one link in its own frame: mass [kg], com [m], inertia (3, 3)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def link_inertias(model: RobotModel) -> list[LinkInertia]:
    """Each link's mass properties, the payload lumped into the last link."""
    links = [LinkInertia(j.mass, np.array(j.com, float), j.inertia_matrix) for j in model.joints]
    p = model.payload
    if p.mass > 0:
        last = links[-1]
        tool = model.n_T_tool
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
        v_c: linear velocity of the centre of mass [m/s].
        a_c: linear acceleration of the centre of mass [m/s^2].
        R: ``{i-1}_R_i``, (3, 3) SX.
        p: origin of frame i seen from origin i-1, in frame i-1 [m].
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
    r"""The outward recursion of the Newton-Euler method (velocities and accelerations).

    With ``R = {i-1}_R_i``, ``p`` the origin of frame i in frame i-1 and ``s`` joint
    i's axis in frame i:

    .. math::
        \omega_i &= R^T \omega_{i-1} + s \dot q_i \;\text{(revolute)} \\
        \dot\omega_i &= R^T \dot\omega_{i-1} + s \ddot q_i
                        + (R^T \omega_{i-1}) \times s \dot q_i \\
        a_i &= R^T (a_{i-1} + \dot\omega_{i-1} \times p
                    + \omega_{i-1} \times (\omega_{i-1} \times p))
               \;[+\, s \ddot q_i + 2 \omega_i \times s \dot q_i \;\text{(prismatic)}]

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
        T = joint_transform_expr(joint, q[i])
        R = T[:3, :3]  # {i-1}_R_i
        Rt = R.T  # i_R_{i-1}
        p = T[:3, 3]  # origin i from origin i-1, in frame i-1
        s = ca.DM(joint.axis)
        w_in = Rt @ w
        v_in = Rt @ (v + ca.cross(w, p))
        a_in = Rt @ (a + ca.cross(dw, p) + ca.cross(w, ca.cross(w, p)))
        if joint.is_revolute:
            w_new = w_in + s * qd[i]
            dw_new = Rt @ dw + s * qdd[i] + ca.cross(w_in, s * qd[i])
            v_new, a_new = v_in, a_in
        else:
            w_new = w_in
            dw_new = Rt @ dw
            v_new = v_in + s * qd[i]
            a_new = a_in + s * qdd[i] + 2 * ca.cross(w_new, s * qd[i])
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
    moment [N m] about the origin of frame i that link i-1 exerts on link i:

    .. math::
        f_i &= {}^iR_{i+1} f_{i+1} + m_i a_{ci} \\
        n_i &= {}^iR_{i+1} n_{i+1} + p_{i+1} \times ({}^iR_{i+1} f_{i+1})
               + r_{ci} \times m_i a_{ci}
               + I_i \dot\omega_i + \omega_i \times I_i \omega_i

    where ``p_{i+1}`` runs from origin i to origin i+1 (in frame i) and ``r_ci`` from
    origin i to the centre of mass, and ``f_{n+1} = n_{n+1} = 0`` (no load beyond the
    payload, which is lumped into the last link).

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
    p_next = ca.SX.zeros(3)  # origin i+1 in frame i
    out: list[tuple[ca.SX, ca.SX]] = [None] * model.n  # type: ignore[list-item]
    for i in reversed(range(model.n)):
        k, link = kin[i], links[i]
        F = link.mass * k.a_c
        I_c = ca.DM(link.inertia)  # about the centre of mass, frame i
        N = I_c @ k.dw + ca.cross(k.w, I_c @ k.w)
        f_out = R_next @ f_next
        f_i = f_out + F
        n_i = R_next @ n_next + ca.cross(p_next, f_out) + ca.cross(ca.DM(link.com), F) + N
        out[i] = (f_i, n_i)
        f_next, n_next, R_next, p_next = f_i, n_i, k.R, k.p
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
    projection on the joint axis ``s_i`` (in frame i): ``tau_i = s_i . n_i`` (revolute)
    or ``s_i . f_i`` (prismatic), plus the armature, viscous and Coulomb friction
    terms.

    Args:
        model: the robot.
        q, qd, qdd: joint positions, velocities, accelerations, (n, 1) SX.
        gravity: include gravity.
        friction: include viscous and Coulomb friction.
    """
    kin = forward_recursion_expr(model, q, qd, qdd, gravity=gravity)
    forces = backward_recursion_expr(model, kin)
    tau = []
    for i, (joint, (f_i, n_i)) in enumerate(zip(model.joints, forces, strict=True)):
        s = ca.DM(joint.axis)
        t = ca.dot(s, n_i) if joint.is_revolute else ca.dot(s, f_i)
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
