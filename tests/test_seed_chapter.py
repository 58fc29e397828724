r"""The seed chapter (chapter 2 of the Chula 2 thesis), checked equation by equation.

Every expression printed in the chapter is transcribed literally below as a small
function of the state (its LaTeX in the comment above it) and compared, on seeded random
states, with the model that the project derives from ``models/chula2.yaml``. Where a
printed expression disagrees with the derivation, an independent reference decides
which one is wrong: Pinocchio, built from the same model file, for link velocities,
accelerations, forces and moments (``test_model_matches_pinocchio``). The corrected
form is then checked against the model, and a ``test_printed_*_is_wrong`` test shows
that the printed form misses the reference, one error at a time. ``docs/seed-notes.md``
lists the findings.

Notation: ``R_0^i x`` in the chapter is the vector x expressed in frame i; ``b_{i-1}``
is the z axis of frame i-1; gravity enters as the base acceleration ``a_0 = [0, 0, g]``.
Arrays of the state are (5, N) (one row per joint), vectors (N, 3), matrices (N, 3, 3).
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from planner import load_robot
from planner.dh import distal
from planner.dynamics import (
    LinkInertia,
    backward_recursion_expr,
    forward_recursion_expr,
    joint_transform_expr,
)
from planner.model import inertia_matrix
from planner.pinocchio_model import to_pinocchio

MODEL = Path(__file__).resolve().parents[1] / "models" / "chula2.yaml"
N_STATES = 128
TOL = 1e-10  # agreement: the same closed form, round-off only (relative to the scale)
WRONG = 1e-6  # a printed form is wrong when its median error exceeds this [SI units]
LINKS = (1, 2, 3, 4, 5)
SOURCES = ("model", "pinocchio")
QUANTITIES = ("w", "dw", "v", "a", "v_c", "a_c", "f", "n")

robot = load_robot(MODEL)
model = robot.model
DH = model.dh  # the model file's DH table; the chapter's frames are its DH frames
J1, J2, J3, J4, J5 = DH
# The chapter's symbols, read from the model file (the chapter gives no numbers).
P = SimpleNamespace(l1=J1.a, l2=J2.a, l5=J5.a, D1=J1.d, D2=J2.d, d1=J1.d, d2=J2.d,
                    g=-model.gravity[2])
# Each link's mass properties in DH frame i, as the model file gives them (no payload).
LINK = [LinkInertia(j.mass, np.array(j.com, float), inertia_matrix(j.inertia)) for j in DH]
E = [distal(j) for j in DH]  # DH frame i in the chain's link frame i (planner.dh)


def _states() -> SimpleNamespace:
    rng = np.random.default_rng(20_02)
    vel, acc = model.velocity_limits(), model.acceleration_limits()
    q = rng.uniform(model.lower(), model.upper(), (N_STATES, model.n))
    qd = rng.uniform(-vel, vel, (N_STATES, model.n))
    qdd = rng.uniform(-acc, acc, (N_STATES, model.n))
    return SimpleNamespace(q=q.T, qd=qd.T, qdd=qdd.T)


S = _states()


def vec(x, y, z) -> np.ndarray:
    """Stack three entries (arrays of shape (N,) or scalars) into (N, 3)."""
    return np.stack(np.broadcast_arrays(x, y, z, np.zeros(N_STATES))[:3], axis=-1)


def mat(rows) -> np.ndarray:
    """A (N, 4, 4) array from four rows of four entries (arrays (N,) or scalars)."""
    flat = np.broadcast_arrays(*[e for r in rows for e in r], np.zeros(N_STATES))[:-1]
    return np.stack(flat, axis=-1).reshape(N_STATES, 4, 4)


def cross(a, b) -> np.ndarray:
    return np.cross(a, b)


def rot(R, x) -> np.ndarray:
    """R @ x for (N, 3, 3) R (or (3, 3)) and (N, 3) x."""
    return np.einsum("...ij,...j->...i", R, x)


def rot_t(R, x) -> np.ndarray:
    """R.T @ x for (N, 3, 3) R and (N, 3) x."""
    return np.einsum("...ji,...j->...i", R, x)


def assert_close(actual, desired, what: str = "") -> None:
    err = np.abs(np.asarray(actual) - np.asarray(desired)).max()
    scale = 1.0 + np.abs(desired).max()
    assert err <= TOL * scale, f"{what}: max error {err:.3e} (scale {scale:.3g})"


def assert_wrong(printed, reference, what: str) -> None:
    """The printed form misses the reference on most random states, by more than WRONG."""
    err = np.linalg.norm(np.asarray(printed) - reference, axis=-1).reshape(N_STATES, -1)
    median = np.median(err.max(axis=1))
    assert median > WRONG, f"{what}: the printed form agrees (median error {median:.2e})"


# ------------------------------------------------------------------------------------
# The model's quantities (planner.dynamics) and Pinocchio's, on the same states.


def model_quantities() -> dict[str, np.ndarray]:
    """w, dw, v, a, v_c, a_c, f, n, p: (N, 5, 3); R = {i-1}_R_i and R0 = 0_R_i: (N, 5, 3, 3),
    in the chapter's DH frames and conventions.

    The model computes in its link frames (on joint i's axis; moments about origin i):
    DH frame i is link frame i times ``E_i = Tx(a_i) Rx(alpha_i)``, and DH origin i-1 lies
    ``d_i (+ q_i)`` behind link origin i on joint i's axis, so the quantities are moved
    there with the rigid-body formulas.
    """
    q, qd, qdd = (ca.SX.sym(s, model.n) for s in ("q", "qd", "qdd"))
    kin = forward_recursion_expr(model, q, qd, qdd)
    forces = backward_recursion_expr(model, kin)
    outs = []
    for i, (k, (f, n)) in enumerate(zip(kin, forces, strict=True)):
        R_E, p_E = ca.DM(E[i][:3, :3]), ca.DM(E[i][:3, 3])
        d = DH[i].d + (0 if DH[i].is_revolute else q[i])
        r = -d * ca.DM([0.0, 0.0, 1.0])  # DH origin i-1 from link origin i, link frame i
        v = R_E.T @ (k.v + ca.cross(k.w, p_E))
        a = R_E.T @ (k.a + ca.cross(k.dw, p_E) + ca.cross(k.w, ca.cross(k.w, p_E)))
        n_prev = R_E.T @ (n - ca.cross(r, f))
        prev = ca.DM.eye(3) if i == 0 else ca.DM(E[i - 1][:3, :3])
        R = prev.T @ k.R @ R_E
        outs += [R_E.T @ k.w, R_E.T @ k.dw, v, a, R_E.T @ k.v_c, R_E.T @ k.a_c, R_E.T @ f,
                 n_prev, R_E.T @ (p_E - r), ca.reshape(R.T, 9, 1)]
    fn = ca.Function("kin", [q, qd, qdd], [ca.vertcat(*outs)]).map(N_STATES)
    out = np.array(fn(S.q, S.qd, S.qdd)).T.reshape(N_STATES, model.n, 36)
    names = (*QUANTITIES, "p")
    res = {name: out[:, :, 3 * j : 3 * j + 3] for j, name in enumerate(names)}
    res["R"] = out[:, :, 27:36].reshape(N_STATES, model.n, 3, 3)
    frames = np.array([robot.frames(q) for q in S.q.T])
    res["R0"] = frames[:, :, :3, :3] @ np.array([e[:3, :3] for e in E])
    return res


def pinocchio_quantities() -> dict[str, np.ndarray]:
    """The same quantities from Pinocchio, in the chapter's frames and conventions.

    An operational frame is placed at each DH frame i (``Tx(a_i) Rx(alpha_i)`` after
    joint i) and at each centre of mass. Gravity is added as ``R_0^i [0, 0, g]``.
    Pinocchio's joint wrench (about the joint frame's origin) is re-expressed in frame i
    about origin i-1, the convention of ``backward_recursion_expr``.
    """
    import pinocchio as pin

    pm, _ = to_pinocchio(model)
    dh_ids, com_ids = [], []
    for i, (joint, link) in enumerate(zip(DH, LINK, strict=True)):
        after = pin.SE3(pin.utils.rotate("x", joint.alpha), np.array([joint.a, 0.0, 0.0]))
        com = after * pin.SE3(np.eye(3), np.asarray(link.com, float))
        for ids, name, place in ((dh_ids, "dh", after), (com_ids, "com", com)):
            frame = pin.Frame(f"{name}{i + 1}", i + 1, 0, place, pin.FrameType.OP_FRAME)
            ids.append(pm.addFrame(frame))
    data = pm.createData()
    g_up = -np.asarray(model.gravity, float)
    res = {k: np.zeros((N_STATES, model.n, 3)) for k in (*QUANTITIES, "p")}
    res["R"] = np.zeros((N_STATES, model.n, 3, 3))
    res["R0"] = np.zeros((N_STATES, model.n, 3, 3))
    res["tau"] = np.zeros((N_STATES, model.n))
    local = pin.ReferenceFrame.LOCAL
    for s, (q, qd, qdd) in enumerate(zip(S.q.T, S.qd.T, S.qdd.T, strict=True)):
        res["tau"][s] = pin.rnea(pm, data, q, qd, qdd)
        joint_wrenches = [pin.Force(data.f[i + 1]) for i in range(model.n)]  # joint frames
        pin.forwardKinematics(pm, data, q, qd, qdd)  # (rnea leaves data.oMi untouched)
        pin.updateFramePlacements(pm, data)
        wrenches = [data.oMi[i + 1].act(f) for i, f in enumerate(joint_wrenches)]  # world
        prev = pin.SE3.Identity()  # frame i-1 in the world
        for i in range(model.n):
            dh = data.oMf[dh_ids[i]]
            # The centre-of-mass frame has frame i's orientation: both give frame-i vectors.
            for fid, (v, a) in ((com_ids[i], ("v_c", "a_c")), (dh_ids[i], ("v", "a"))):
                vel = pin.getFrameVelocity(pm, data, fid, local)
                acc = pin.getFrameClassicalAcceleration(pm, data, fid, local)
                res[v][s, i] = vel.linear
                res[a][s, i] = acc.linear + dh.rotation.T @ g_up
            res["w"][s, i] = vel.angular
            res["dw"][s, i] = acc.angular
            wrench = pin.SE3(dh.rotation, prev.translation).actInv(wrenches[i])
            res["f"][s, i], res["n"][s, i] = wrench.linear, wrench.angular
            res["p"][s, i] = dh.rotation.T @ (dh.translation - prev.translation)
            res["R"][s, i] = prev.rotation.T @ dh.rotation
            res["R0"][s, i] = dh.rotation
            prev = pin.SE3(dh)
    return res


QTY = {"model": model_quantities(), "pinocchio": pinocchio_quantities()}
REF = QTY["pinocchio"]


def link_data(src: str, i: int) -> SimpleNamespace:
    """Frame-i quantities of link i (1-based) from one source, with the chapter's names.

    ``f_prev, N_prev`` are f_{i-1,i}, N_{i-1,i}; ``f_next, N_next`` are f_{i,i+1},
    N_{i,i+1} expressed in frame i (zero beyond the last link); ``r_i_ci`` runs from
    origin i to the centre of mass, ``r_im1_ci`` from origin i-1 to it.
    """
    Q = QTY[src]
    j = i - 1
    if i < model.n:
        R_next = Q["R"][:, i]  # i_R_{i+1}
        f_next, N_next = rot(R_next, Q["f"][:, i]), rot(R_next, Q["n"][:, i])
    else:
        R_next = np.broadcast_to(np.eye(3), (N_STATES, 3, 3))  # tool frame = frame 5
        f_next = N_next = np.zeros((N_STATES, 3))
    r_c = np.broadcast_to(np.asarray(LINK[j].com, float), (N_STATES, 3))
    return SimpleNamespace(
        w=Q["w"][:, j], dw=Q["dw"][:, j], v=Q["v"][:, j], A=Q["a"][:, j],
        v_c=Q["v_c"][:, j], A_c=Q["a_c"][:, j], f_prev=Q["f"][:, j], N_prev=Q["n"][:, j],
        f_next=f_next, N_next=N_next, R_next=R_next, R0=Q["R0"][:, j],
        r_i_ci=r_c, r_im1_ci=Q["p"][:, j] + r_c, m=LINK[j].mass,
        I=np.asarray(LINK[j].inertia, float), b=Q["R"][:, j, 2, :],  # b_{i-1} in frame i
    )


# ------------------------------------------------------------------------------------
# The chapter's symbols. D_3 in Table 2.1 is the prismatic joint's variable d_3.

q1, q2, d3, q4, q5 = S.q
qd1, qd2, d3d, qd4, qd5 = S.qd
qdd1, qdd2, d3dd, qdd4, qdd5 = S.qdd
l1, l2, l5, D1, D2, d1, d2, g = P.l1, P.l2, P.l5, P.D1, P.D2, P.d1, P.d2, P.g
sin, cos = np.sin, np.cos
D3 = d3


# ------------------------------------------------------------------------------------
# Table 2.1: link, alpha_i [deg], a_i, d_i, theta_i. "q" marks the joint variable; a
# symbol (L_1, D_1, ...) is a length the chapter leaves free. The printed A_1^0 and A_2^1
# carry offsets D_1, D_2 where the table shows d = 0: the model follows the matrices.

TABLE_2_1 = [
    (1, 0, "L_1", "D_1", "q"),
    (2, 0, "L_2", "D_2", "q"),
    (3, 180, 0, "q", 0),
    (4, 90, 0, 0, "q"),
    (5, 0, "L_5", 0, "q"),
]


@pytest.mark.parametrize("row", TABLE_2_1, ids=[f"link{r[0]}" for r in TABLE_2_1])
def test_model_dh_row_matches_table_2_1(row):
    link, alpha_deg, a, d, theta = row
    joint = DH[link - 1]
    assert np.degrees(joint.alpha) == pytest.approx(alpha_deg, abs=1e-12)
    assert joint.type == ("prismatic" if d == "q" else "revolute")
    assert isinstance(a, str) or joint.a == a
    if d == "q":
        assert joint.d == 0.0  # D_3 is the whole joint variable: no constant offset
    elif not isinstance(d, str):
        assert joint.d == d
    assert joint.theta == (0 if theta == "q" else theta)


# ------------------------------------------------------------------------------------
# Homogeneous transforms between adjacent links.


def printed_A10():
    # A_1^0(q_1) = [\cos q_1, -\sin q_1, 0, l_1\cos q_1; \sin q_1, \cos q_1, 0, l_1\sin q_1;
    #               0, 0, 1, D_1; 0, 0, 0, 1]
    return mat([[cos(q1), -sin(q1), 0, l1 * cos(q1)], [sin(q1), cos(q1), 0, l1 * sin(q1)],
                [0, 0, 1, D1], [0, 0, 0, 1]])


def printed_A21():
    # A_2^1(q_2) = [\cos q_2, -\sin q_2, 0, l_2\cos q_2; \sin q_2, \cos q_2, 0, l_2\sin q_2;
    #               0, 0, 1, D_2; 0, 0, 0, 1]
    return mat([[cos(q2), -sin(q2), 0, l2 * cos(q2)], [sin(q2), cos(q2), 0, l2 * sin(q2)],
                [0, 0, 1, D2], [0, 0, 0, 1]])


def printed_A32():
    # A_3^2(d_3) = [1, 0, 0, 0; 0, -1, 0, 0; 0, 0, -1, D_3; 0, 0, 0, 1]
    return mat([[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, D3], [0, 0, 0, 1]])


def printed_A43():
    # A_4^3(q_4) = [\cos q_4, 0, \sin q_4, 0; \sin q_4, 0, -\cos q_4, 0; 0, 1, 0, 0; 0, 0, 0, 1]
    return mat([[cos(q4), 0, sin(q4), 0], [sin(q4), 0, -cos(q4), 0], [0, 1, 0, 0],
                [0, 0, 0, 1]])


def printed_A54():
    # A_5^4(q_5) = [\cos q_5, -\sin q_5, 0, l_5\cos q_5; \sin q_5, \cos q_5, 0, l_5\sin q_5;
    #               0, 0, 1, 0; 0, 0, 0, 1]
    return mat([[cos(q5), -sin(q5), 0, l5 * cos(q5)], [sin(q5), cos(q5), 0, l5 * sin(q5)],
                [0, 0, 1, 0], [0, 0, 0, 1]])


PRINTED_A = {"A_1^0": printed_A10, "A_2^1": printed_A21, "A_3^2": printed_A32,
             "A_4^3": printed_A43, "A_5^4": printed_A54}


@pytest.mark.parametrize("i, name", list(enumerate(PRINTED_A, start=1)), ids=list(PRINTED_A))
def test_printed_A_matches_dh_transform(i, name):
    qi = ca.SX.sym("q")
    # the model's A_i: DH frame i-1 to DH frame i through the chain's joint i
    before = np.eye(4) if i == 1 else np.linalg.inv(E[i - 2])
    A = ca.DM(before) @ joint_transform_expr(model.joints[i - 1], qi) @ ca.DM(E[i - 1])
    fn = ca.Function("A", [qi], [A]).map(N_STATES)
    derived = np.array(fn(S.q[i - 1][None, :])).reshape(4, N_STATES, 4).transpose(1, 0, 2)
    assert_close(PRINTED_A[name](), derived, name)


@pytest.mark.parametrize("name", list(PRINTED_A))
def test_printed_A_is_a_rigid_transform(name):
    """Independent of the model: orthonormal rotation, det +1, last row [0 0 0 1]."""
    A = PRINTED_A[name]()
    R = A[:, :3, :3]
    assert_close(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape), name)
    assert_close(np.linalg.det(R), np.ones(N_STATES), name)
    assert_close(A[:, 3], np.broadcast_to([0, 0, 0, 1], (N_STATES, 4)), name)


FK = robot.fk_batch(S.q.T)


def test_printed_A50_product_matches_fk():
    """A_5^0 = A_1^0 A_{21}^1 A_3^2 A_4^3 A_5^4, the typo A_{21}^1 read as A_2^1."""
    A = printed_A10() @ printed_A21() @ printed_A32() @ printed_A43() @ printed_A54()
    assert_close(A, FK, "A_5^0")


phi = q1 + q2 - q4
PRINTED_A50 = {
    "p11": ((0, 0), cos(phi) * cos(q5)),  # p_{11} = \cos(q_1+q_2-q_4)\cos q_5
    "p12": ((0, 1), -cos(phi) * sin(q5)),  # p_{12} = -\cos(q_1+q_2-q_4)\sin q_5
    "p13": ((0, 2), -sin(phi)),  # p_{13} = -\sin(q_1+q_2-q_4)
    # o_1 = \cos(q_1+q_2-q_4) l_5\cos q_5 + l_2\cos(q_1+q_2) + l_1\cos q_1
    "o1": ((0, 3), cos(phi) * l5 * cos(q5) + l2 * cos(q1 + q2) + l1 * cos(q1)),
    "p21": ((1, 0), sin(phi) * cos(q5)),  # p_{21} = \sin(q_1+q_2-q_4)\cos q_5
    "p22": ((1, 1), -sin(phi) * sin(q5)),  # p_{22} = -\sin(q_1+q_2-q_4)\sin q_5
    "p23": ((1, 2), cos(phi)),  # p_{23} = \cos(q_1+q_2-q_4)
    # o_2 = \sin(q_1+q_2-q_4) l_5\cos q_5 + l_2\sin(q_1+q_2) + l_1\sin q_1
    "o2": ((1, 3), sin(phi) * l5 * cos(q5) + l2 * sin(q1 + q2) + l1 * sin(q1)),
    "p31": ((2, 0), -sin(q5)),  # p_{31} = -\sin q_5
    "p32": ((2, 1), -cos(q5)),  # p_{32} = -\cos q_5
    "p33": ((2, 2), 0 * q5),  # p_{33} = 0
    "o3": ((2, 3), -l5 * sin(q5) + d3 + d1 + d2),  # o_3 = -l_5\sin q_5 + d_3 + d_1 + d_2
}


@pytest.mark.parametrize("name", list(PRINTED_A50))
def test_printed_A50_entry_matches_fk(name):
    (r, c), printed = PRINTED_A50[name]
    assert_close(printed, FK[:, r, c], name)


# ------------------------------------------------------------------------------------
# Jacobian of the tool frame in the base frame (J_A: angular rows, J_L: linear rows).

PRINTED_J = {
    "J_A1": vec(0, 0, 1),  # J_{A1} = [0, 0, 1]^T
    "J_A2": vec(0, 0, 1),  # J_{A2} = [0, 0, 1]^T
    "J_A3": vec(0, 0, 0),  # J_{A3} = 0
    "J_A4": vec(0, 0, -1),  # J_{A4} = [0, 0, -1]^T
    "J_A5": vec(-sin(phi), cos(phi), 0),  # J_{A5} = [-\sin(q_1+q_2-q_4), \cos(q_1+q_2-q_4), 0]
    # J_{L1} = [-(l_1\sin q_1 + l_2\sin(q_1+q_2) + l_5\sin(q_1+q_2-q_4)\cos q_5),
    #           (l_1\cos q_1 + l_2\cos(q_1+q_2) + l_5\cos(q_1+q_2-q_4)\cos q_5), 0]
    "J_L1": vec(-(l1 * sin(q1) + l2 * sin(q1 + q2) + l5 * sin(phi) * cos(q5)),
                (l1 * cos(q1) + l2 * cos(q1 + q2) + l5 * cos(phi) * cos(q5)), 0),
    # J_{L2} = [-(l_2\sin(q_1+q_2) + l_5\sin(q_1+q_2-q_4)\cos q_5),
    #           (l_2\cos(q_1+q_2) + l_5\cos(q_1+q_2-q_4)\cos q_5), 0]
    "J_L2": vec(-(l2 * sin(q1 + q2) + l5 * sin(phi) * cos(q5)),
                (l2 * cos(q1 + q2) + l5 * cos(phi) * cos(q5)), 0),
    "J_L3": vec(0, 0, 1),  # J_{L3} = [0, 0, 1]^T
    # J_{L4} = [l_5\sin(q_1+q_2-q_4)\cos q_5, -(l_5\cos(q_1+q_2-q_4)\cos q_5), 0]
    "J_L4": vec(l5 * sin(phi) * cos(q5), -(l5 * cos(phi) * cos(q5)), 0),
    # J_{L5} = [-(l_5\cos(q_1+q_2-q_4)\sin q_5), -(l_5\sin(q_1+q_2-q_4)\sin q_5), -l_5\cos q_5]
    "J_L5": vec(-(l5 * cos(phi) * sin(q5)), -(l5 * sin(phi) * sin(q5)), -l5 * cos(q5)),
}
JAC = np.array([robot.jacobian(q) for q in S.q.T])


@pytest.mark.parametrize("name", list(PRINTED_J))
def test_printed_jacobian_column_matches_model(name):
    col = int(name[-1]) - 1
    rows = slice(3, 6) if name[2] == "A" else slice(0, 3)
    assert_close(PRINTED_J[name], JAC[:, rows, col], name)


# ------------------------------------------------------------------------------------
# Kinematics of the links, each in its own frame i (the chapter's R_0^i x).

q12d, q12dd = qd1 + qd2, qdd1 + qdd2
W, Wd = qd4 - (qd1 + qd2), qdd4 - (qdd1 + qdd2)  # the chapter's recurring groups
PRINTED_KIN = {
    # angular velocity (R_0^1 w_1 is not printed)
    "w_2": vec(0, 0, qd1 + qd2),  # R_0^2 w_2 = [0, 0, \dot q_1 + \dot q_2]
    "w_3": vec(0, 0, -(qd1 + qd2)),  # R_0^3 w_3 = [0, 0, -(\dot q_1 + \dot q_2)]
    "w_4": vec(0, qd4 - (qd1 + qd2), 0),  # R_0^4 w_4 = [0, \dot q_4 - (\dot q_1+\dot q_2), 0]
    # R_0^5 w_5 = [(\dot q_4 - (\dot q_1+\dot q_2))\sin q_5,
    #              (\dot q_4 - (\dot q_1+\dot q_2))\cos q_5, \dot q_5]
    "w_5": vec((qd4 - (qd1 + qd2)) * sin(q5), (qd4 - (qd1 + qd2)) * cos(q5), qd5),
    # angular acceleration
    "dw_1": vec(0, 0, qdd1),  # R_0^1 \dot w_1 = [0, 0, \ddot q_1]
    "dw_2": vec(0, 0, qdd1 + qdd2),  # R_0^2 \dot w_2 = [0, 0, \ddot q_1 + \ddot q_2]
    "dw_3": vec(0, 0, -(qdd1 + qdd2)),  # R_0^3 \dot w_3 = [0, 0, -(\ddot q_1 + \ddot q_2)]
    # R_0^4 \dot w_4 = [0, \ddot q_4 - (\ddot q_1 + \ddot q_2), 0]
    "dw_4": vec(0, qdd4 - (qdd1 + qdd2), 0),
    # R_0^5 \dot w_5 = [(\dot q_4 - (\dot q_1+\dot q_2))\dot q_5\cos q_5
    #                       + (\ddot q_4 - (\ddot q_1+\ddot q_2))\sin q_5,
    #                   -(\dot q_4 - (\dot q_1+\dot q_2))\dot q_5\sin q_5
    #                       + (\ddot q_4 - (\ddot q_1+\ddot q_2))\cos q_5, \ddot q_5]
    "dw_5": vec(W * qd5 * cos(q5) + Wd * sin(q5), -W * qd5 * sin(q5) + Wd * cos(q5), qdd5),
    # linear velocity of the frame origin
    "v_1": vec(0, 0, l1 * qd1),  # R_0^1 v_1 = [0, 0, l_1\dot q_1]
    # R_0^2 v_2 = [l_1\dot q_1\sin q_2, l_1\dot q_1\cos q_2 + l_2(\dot q_1+\dot q_2), 0]
    "v_2": vec(l1 * qd1 * sin(q2), l1 * qd1 * cos(q2) + l2 * (qd1 + qd2), 0),
    # R_0^3 v_3 = [l_1\dot q_1\sin q_2, -(l_1\dot q_1\cos q_2 + l_2(\dot q_1+\dot q_2)),
    #              -\dot d_3]
    "v_3": vec(l1 * qd1 * sin(q2), -(l1 * qd1 * cos(q2) + l2 * (qd1 + qd2)), -d3d),
    # R_0^4 v_4 = [l_1\dot q_1\sin(q_2-q_4) - l_2(\dot q_1+\dot q_2)\sin q_4, -\dot d_3,
    #              l_1\dot q_1\cos(q_2-q_4) + l_2(\dot q_1+\dot q_2)\cos q_4]
    "v_4": vec(l1 * qd1 * sin(q2 - q4) - l2 * (qd1 + qd2) * sin(q4), -d3d,
               l1 * qd1 * cos(q2 - q4) + l2 * (qd1 + qd2) * cos(q4)),
    # R_0^5 v_5 = [\{l_1\dot q_1\sin(q_2-q_4) - l_2(\dot q_1+\dot q_2)\sin q_4\}\cos q_5
    #                  - \dot d_3\sin q_5,
    #              \{l_1\dot q_1\sin(q_2-q_4) + l_2(\dot q_1+\dot q_2)\sin q_4\}\sin q_5
    #                  - \dot d_3\cos q_5 + l_5\dot q_5,
    #              l_1\dot q_1\cos(q_2-q_4) + l_2(\dot q_1+\dot q_2)\cos q_4
    #                  + l_5\cos q_5 (q_1+q_2-q_4)]
    "v_5": vec((l1 * qd1 * sin(q2 - q4) - l2 * (qd1 + qd2) * sin(q4)) * cos(q5) - d3d * sin(q5),
               (l1 * qd1 * sin(q2 - q4) + l2 * (qd1 + qd2) * sin(q4)) * sin(q5)
               - d3d * cos(q5) + l5 * qd5,
               l1 * qd1 * cos(q2 - q4) + l2 * (qd1 + qd2) * cos(q4)
               + l5 * cos(q5) * (q1 + q2 - q4)),
    # linear acceleration of the frame origin (gravity as base acceleration)
    "a_1": vec(-l1 * qd1**2, l1 * qdd1, g),  # R_0^1 a_1 = [-l_1\dot q_1^2, l_1\ddot q_1, g]
    # R_0^2 a_2 = [-l_2(\dot q_1+\dot q_2)^2 - l_1(\dot q_1^2\cos q_2 - \ddot q_1\sin q_2),
    #              l_2(\ddot q_1+\ddot q_2) + l_1(\dot q_1^2\sin q_2 + \ddot q_1\cos q_2), g]
    "a_2": vec(-l2 * q12d**2 - l1 * (qd1**2 * cos(q2) - qdd1 * sin(q2)),
               l2 * q12dd + l1 * (qd1**2 * sin(q2) + qdd1 * cos(q2)), g),
    # R_0^3 a_3 = [-l_2(\dot q_1+\dot q_2)^2 - l_1(\dot q_1^2\cos q_2 - \ddot q_1\sin q_2),
    #              -l_2(\ddot q_1+\ddot q_2) - l_1(\dot q_1^2\sin q_2 + \ddot q_1\cos q_2),
    #              -(g + \ddot d_3)]
    "a_3": vec(-l2 * q12d**2 - l1 * (qd1**2 * cos(q2) - qdd1 * sin(q2)),
               -l2 * q12dd - l1 * (qd1**2 * sin(q2) + qdd1 * cos(q2)), -(g + d3dd)),
    # R_0^4 a_4 = [-l_2(\dot q_1+\dot q_2)^2\cos q_4 - l_2(\ddot q_1+\ddot q_2)\sin q_4
    #                  + l_1(-\dot q_1^2\cos(q_2-q_4) + \ddot q_1\sin(q_2-q_4)),
    #              -(g + \ddot d_3),
    #              -l_2(\dot q_1+\dot q_2)^2\sin q_4 + l_2(\ddot q_1+\ddot q_2)\cos q_4
    #                  + l_1(\dot q_1^2\sin(q_2-q_4) + \ddot q_1\cos(q_2-q_4))]
    "a_4": vec(-l2 * q12d**2 * cos(q4) - l2 * q12dd * sin(q4)
               + l1 * (-qd1**2 * cos(q2 - q4) + qdd1 * sin(q2 - q4)),
               -(g + d3dd),
               -l2 * q12d**2 * sin(q4) + l2 * q12dd * cos(q4)
               + l1 * (qd1**2 * sin(q2 - q4) + qdd1 * cos(q2 - q4))),
}


def a5_terms(centripetal_sign: float, a4_into_frame_5: bool) -> np.ndarray:
    r"""The chapter's R_0^5 a_5, as printed with (+1, False):

    R_0^5 a_5 = [0, l_5\ddot q_5, l_5\{\cos q_5(\ddot q_1+\ddot q_2-\ddot q_4)
                     - \dot q_5\sin q_5(\dot q_1+\dot q_2-\dot q_4)\}]
              + [l_5(\omega_{y5}^2+\omega_{z5}^2), l_5\omega_{x5}\omega_{y5},
                 l_5\omega_{x5}\omega_{z5}] + R_0^4 a_4

    with w_5 and a_4 the chapter's own R_0^5 w_5 and R_0^4 a_4. ``centripetal_sign``
    multiplies the first entry of the second vector; ``a4_into_frame_5`` rotates
    R_0^4 a_4 into frame 5 (R_4^5, the transposed rotation of the printed A_5^4).
    """
    wx, wy, wz = PRINTED_KIN["w_5"].T
    tangential = vec(0, l5 * qdd5,
                     l5 * (cos(q5) * (qdd1 + qdd2 - qdd4) - qd5 * sin(q5) * (qd1 + qd2 - qd4)))
    centripetal = vec(centripetal_sign * l5 * (wy**2 + wz**2), l5 * wx * wy, l5 * wx * wz)
    a4 = PRINTED_KIN["a_4"]
    if a4_into_frame_5:
        a4 = rot_t(printed_A54()[:, :3, :3], a4)
    return tangential + centripetal + a4


PRINTED_KIN["a_5"] = a5_terms(+1.0, a4_into_frame_5=False)

# The corrected forms, where the printed one disagrees with the derivation (and w_1,
# which the chapter does not print). docs/seed-notes.md explains each.
CORRECTED_KIN = {
    "w_1": vec(0, 0, qd1),  # R_0^1 w_1 = [0, 0, \dot q_1]
    "v_1": vec(0, l1 * qd1, 0),  # R_0^1 v_1 = [0, l_1\dot q_1, 0]
    "v_5": vec((l1 * qd1 * sin(q2 - q4) - l2 * (qd1 + qd2) * sin(q4)) * cos(q5) - d3d * sin(q5),
               -(l1 * qd1 * sin(q2 - q4) - l2 * (qd1 + qd2) * sin(q4)) * sin(q5)
               - d3d * cos(q5) + l5 * qd5,
               l1 * qd1 * cos(q2 - q4) + l2 * (qd1 + qd2) * cos(q4)
               + l5 * cos(q5) * (qd1 + qd2 - qd4)),
    "a_5": a5_terms(-1.0, a4_into_frame_5=True),
}


def _kin_key(name: str) -> tuple[str, int]:
    quantity, link = name.split("_")
    return quantity, int(link) - 1


@pytest.mark.parametrize("name", [k for k in PRINTED_KIN if k not in CORRECTED_KIN])
def test_printed_link_kinematics_matches_model(name):
    quantity, j = _kin_key(name)
    assert_close(PRINTED_KIN[name], QTY["model"][quantity][:, j], name)


@pytest.mark.parametrize("name", list(CORRECTED_KIN))
def test_corrected_link_kinematics_matches_model(name):
    quantity, j = _kin_key(name)
    assert_close(CORRECTED_KIN[name], QTY["model"][quantity][:, j], name)


@pytest.mark.parametrize("link", LINKS)
@pytest.mark.parametrize("quantity", QUANTITIES)
def test_model_matches_pinocchio(quantity, link):
    """The independent reference: the model's per-link quantities equal Pinocchio's."""
    assert_close(QTY["model"][quantity][:, link - 1], REF[quantity][:, link - 1], quantity)


def test_model_rnea_matches_pinocchio():
    assert_close(robot.rnea_batch(S.q.T, S.qd.T, S.qdd.T), REF["tau"], "tau")


def test_printed_v1_puts_l1_qd1_in_z_instead_of_y():
    """R_0^1 v_1 = [0, 0, l_1 qd_1]: w_1 x p_1 = [0, 0, qd_1] x [l_1, 0, D_1] lies along y."""
    assert_wrong(PRINTED_KIN["v_1"], REF["v"][:, 0], "v_1")


def test_printed_v5_y_sign_inside_braces_is_wrong():
    """R_0^5 v_5, y entry: the brace must be minus the x entry's brace, -{l_1 qd_1
    sin(q_2-q_4) - l_2 (qd_1+qd_2) sin q_4} sin q_5; printed, the l_1 term has the
    wrong sign."""
    assert_wrong(PRINTED_KIN["v_5"][:, 1:2], REF["v"][:, 4, 1:2], "v_5 y")


def test_printed_v5_z_missing_dots_is_wrong():
    """R_0^5 v_5, z entry: l_5 cos q_5 (q_1+q_2-q_4) must be a velocity, with dots."""
    assert_wrong(PRINTED_KIN["v_5"][:, 2:3], REF["v"][:, 4, 2:3], "v_5 z")


def test_printed_a5_centripetal_sign_is_wrong():
    """R_0^5 a_5: w_5 x (w_5 x p_5) has x entry -l_5 (w_y5^2 + w_z5^2), not +.

    Only this error is left in: R_0^4 a_4 is rotated into frame 5.
    """
    assert_wrong(a5_terms(+1.0, a4_into_frame_5=True), REF["a"][:, 4], "a_5 sign")


def test_printed_a5_adds_a4_in_frame_4_is_wrong():
    """R_0^5 a_5 adds R_0^4 a_4 (frame 4) to frame-5 vectors; it needs R_4^5 first.

    Only this error is left in: the centripetal sign is corrected.
    """
    assert_wrong(a5_terms(-1.0, a4_into_frame_5=False), REF["a"][:, 4], "a_5 frame")


# ------------------------------------------------------------------------------------
# From frame origin to centre of mass; L is one link's data (see link_data).


def printed_v_c(L):
    # {}^i v_{ci} = {}^i v_i + {}^i w_i \times {}^i r_{ci}
    return L.v + cross(L.w, L.r_i_ci)


def printed_A_c(L):
    # {}^i A_{ci} = {}^i A_i + {}^i w_i \times {}^i r_{ci}
    #               + {}^i \dot w_i \times ({}^i w_i \times r_{ci})
    return L.A + cross(L.w, L.r_i_ci) + cross(L.dw, cross(L.w, L.r_i_ci))


def corrected_A_c(L):
    # {}^i A_{ci} = {}^i A_i + {}^i \dot w_i \times {}^i r_{ci}
    #               + {}^i w_i \times ({}^i w_i \times {}^i r_{ci})
    return L.A + cross(L.dw, L.r_i_ci) + cross(L.w, cross(L.w, L.r_i_ci))


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("link", LINKS)
def test_printed_centroidal_velocity_holds(link, source):
    L = link_data(source, link)
    assert_close(printed_v_c(L), L.v_c, f"v_c{link}")


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("link", LINKS)
def test_corrected_centroidal_acceleration_holds(link, source):
    L = link_data(source, link)
    assert_close(corrected_A_c(L), L.A_c, f"A_c{link}")


# Links 3 and 4 cannot show the error with the nominal model: r_c4 = 0, and on link 3
# w_3, dw_3 and r_c3 all lie along z_3, so both forms reduce to A_i there.
@pytest.mark.parametrize("link", (1, 2, 5))
def test_printed_centroidal_acceleration_swaps_w_and_dw_is_wrong(link):
    """The printed A_ci has w x r + dw x (w x r) where dw x r + w x (w x r) belongs."""
    L = link_data("pinocchio", link)
    assert_wrong(printed_A_c(L), L.A_c, f"A_c{link}")


# ------------------------------------------------------------------------------------
# Newton-Euler balances of link i, in frame i. Printed:
#   linear:  R_i^{i+1} [f_{i-1,i} - f_{i,i+1} + m g] = m_i {}^i A_{ci}
#   angular: R_i^0 N_{i-1,i} - N_{i,i+1} + r_{i,ci} \times f_{i,i+1}
#            - r_{i-1,ci} \times f_{i-1,i} = I_i w_i + w_i \times (I_i w_i)
# R_i^{i+1} maps frame-i vectors to frame i+1, R_i^0 frame-i vectors to the base.


def linear_balance(L, *, rotate: bool, gravity=None):
    """(left, right) of the linear balance; gravity: the vector g of ``m g`` in the base."""
    left = L.f_prev - L.f_next
    if gravity is not None:
        left = left + L.m * rot_t(L.R0, np.broadcast_to(gravity, (N_STATES, 3)))
    if rotate:
        left = rot_t(L.R_next, left)
    return left, L.m * L.A_c


def angular_balance(L, *, rotate: bool, dw_on_rhs: bool):
    """(left, right) of the angular balance."""
    N_prev = rot(L.R0, L.N_prev) if rotate else L.N_prev
    left = (N_prev - L.N_next + cross(L.r_i_ci, L.f_next) - cross(L.r_im1_ci, L.f_prev))
    Iw = rot(L.I, L.w)
    right = rot(L.I, L.dw if dw_on_rhs else L.w) + cross(L.w, Iw)
    return left, right


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("link", LINKS)
def test_corrected_linear_balance_holds(link, source):
    """f_{i-1,i} - f_{i,i+1} = m_i A_ci, all in frame i, gravity only in A_ci."""
    left, right = linear_balance(link_data(source, link), rotate=False)
    assert_close(left, right, f"linear {link}")


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("link", LINKS)
def test_corrected_angular_balance_holds(link, source):
    """N_{i-1,i} - N_{i,i+1} + r_{i,ci} x f_{i,i+1} - r_{i-1,ci} x f_{i-1,i}
    = I_i dw_i + w_i x (I_i w_i), all in frame i."""
    left, right = angular_balance(link_data(source, link), rotate=False, dw_on_rhs=True)
    assert_close(left, right, f"angular {link}")


@pytest.mark.parametrize("reading", ("gravity_vector", "base_acceleration"))
@pytest.mark.parametrize("link", LINKS)
def test_printed_linear_balance_counts_gravity_twice_is_wrong(link, reading):
    """+ m g in the balance, while A_ci already holds g (R_0^1 a_1 has g in z).

    Either reading of g (the gravity vector, or the base acceleration [0, 0, g]) fails;
    only this error is left in (no rotation).
    """
    g_base = np.asarray(model.gravity, float) * (1 if reading == "gravity_vector" else -1)
    left, right = linear_balance(link_data("pinocchio", link), rotate=False, gravity=g_base)
    assert_wrong(left, right, f"linear {link}")


@pytest.mark.parametrize("link", (1, 2, 3, 4))  # R_5^6 is the identity: tool = frame 5
def test_printed_linear_balance_rotation_into_frame_i_plus_1_is_wrong(link):
    """R_i^{i+1} [...] puts the left side in frame i+1, the right side is in frame i.

    Only this error is left in (no m g).
    """
    left, right = linear_balance(link_data("pinocchio", link), rotate=True)
    assert_wrong(left, right, f"linear {link}")


@pytest.mark.parametrize("link", LINKS)
def test_printed_angular_balance_I_w_instead_of_I_dw_is_wrong(link):
    """The right side needs I_i dw_i (rate of angular momentum), printed I_i w_i."""
    left, right = angular_balance(link_data("pinocchio", link), rotate=False, dw_on_rhs=False)
    assert_wrong(left, right, f"angular {link}")


@pytest.mark.parametrize("link", LINKS)
def test_printed_angular_balance_R_i0_on_N_is_wrong(link):
    """R_i^0 N_{i-1,i} is N_{i-1,i} in the base frame, added to frame-i vectors."""
    left, right = angular_balance(link_data("pinocchio", link), rotate=True, dw_on_rhs=True)
    assert_wrong(left, right, f"angular {link}")


# ------------------------------------------------------------------------------------
# Projection on the joint axis:
#   prismatic: \tau_i = [R_0^i b_{i-1}]^T [R_0^i f_{i-1,i}]
#   revolute:  \tau_i = [R_0^i b_{i-1}]^T [R_0^i N_{i-1,i}]


def printed_tau(L, joint) -> np.ndarray:
    moment_or_force = L.N_prev if joint.is_revolute else L.f_prev
    return np.einsum("nk,nk->n", L.b, moment_or_force)


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("link", LINKS)
def test_printed_tau_projection_matches_pinocchio_rnea(link, source):
    """The projection of the source's forces equals Pinocchio's rnea (no friction or
    armature in the model, so tau is the projection alone)."""
    joint = model.joints[link - 1]
    assert joint.armature == joint.viscous == joint.coulomb == 0.0
    tau = printed_tau(link_data(source, link), joint)
    assert_close(tau, REF["tau"][:, link - 1], f"tau_{link}")
