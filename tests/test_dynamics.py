"""The dynamics against an independent oracle (Pinocchio) and against physical invariants.

Each arm of ``ARMS`` (the shipped models, a seeded random DH chain whose prismatic
joints are not parallel to the rotations before them and whose inertias have products
of inertia, and a seeded random chain with random placements and axes, not a DH table)
is checked as it is and in variants built in code: a tool offset
with a payload, added rotor inertia (armature), and viscous plus Coulomb friction. The
oracle is a Pinocchio model of the same chain; the payload is added to it as a point
mass at the tool frame (not by the project's own lumping), and friction, which
Pinocchio does not model, is added in closed form,
``viscous qd + coulomb tanh(qd / coulomb_width)`` (the model's smooth sign).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from random_chains import random_dh_table
from scipy.spatial.transform import Rotation

from planner import Joint, JointLimits, Payload, Robot, RobotModel
from planner.dh import dh_model
from planner.pinocchio_model import to_pinocchio

ARMS = ("chula2", "puma560", "random", "chain")
VARIANTS = ("nominal", "payload", "armature", "friction")
N_ORACLE = 1000  # random states per oracle comparison
ORACLE_TOL = 1e-9  # |ours - Pinocchio|, in the quantity's SI unit


def _random_inertia(rng: np.random.Generator) -> tuple[float, tuple]:
    """A random mass [kg] and the inertia of a rotated box of it, as six numbers."""
    mass = rng.uniform(0.5, 3.0)
    box = rng.uniform(0.05, 0.4, size=3)  # edge lengths [m]
    principal = mass / 12 * (np.sum(box**2) - box**2)
    R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
    inertia = R @ np.diag(principal) @ R.T
    return mass, (inertia[0, 0], inertia[1, 1], inertia[2, 2],
                  inertia[0, 1], inertia[0, 2], inertia[1, 2])


def _random_chain(seed: int, types: str = "RPRRPR") -> RobotModel:
    """A seeded random DH chain with physical inertias (boxes, rotated) and tilted gravity."""
    joints = random_dh_table(seed, types)
    rng = np.random.default_rng(seed + 1000)  # the gravity's direction
    gravity = rng.normal(size=3)
    return dh_model("random", joints, gravity=tuple(9.81 * gravity / np.linalg.norm(gravity)))


def _random_placed_chain(seed: int, types: str = "RPRCRPR") -> RobotModel:
    """A seeded random chain of placements and axes (no DH table): random origins, axes
    along a coordinate axis or not, a continuous joint, tilted gravity."""
    rng = np.random.default_rng(seed)
    joints = []
    for i, kind in enumerate(types):
        origin = np.eye(4)
        origin[:3, :3] = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        origin[:3, 3] = rng.uniform(-0.3, 0.3, size=3)
        axis = rng.normal(size=3) if i % 2 else np.eye(3)[i % 3] * rng.choice([-1.0, 1.0])
        mass, inertia = _random_inertia(rng)
        rotary = kind in "RC"
        lim = (JointLimits(-np.inf, np.inf, 3.0, None, 50.0) if kind == "C" else
               JointLimits(-np.pi, np.pi, 3.0, 20.0, 50.0) if rotary else
               JointLimits(-0.3, 0.3, 0.5, 5.0, 100.0))
        joints.append(Joint(
            name=f"j{i + 1}", type={"R": "revolute", "C": "continuous", "P": "prismatic"}[kind],
            limits=lim, mass=mass, com=tuple(rng.uniform(-0.1, 0.1, size=3)), inertia=inertia,
            origin=tuple(map(tuple, origin)), axis=tuple(axis / np.linalg.norm(axis)),
        ))
    gravity = rng.normal(size=3)
    return RobotModel(name="chain", joints=tuple(joints),
                      gravity=tuple(9.81 * gravity / np.linalg.norm(gravity)))


def _variant(model: RobotModel, kind: str) -> RobotModel:
    """The model as shipped, or with one feature added (inputs, not expected results)."""
    joints = model.joints
    if kind == "nominal":
        return model
    if kind == "payload":
        offset = np.eye(4)
        offset[:3, :3] = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
        offset[:3, 3] = [0.02, -0.01, 0.05]
        return replace(model, tool_offset=tuple(map(tuple, offset)),
                       payload=Payload(mass=1.0, position=(0.03, 0.01, 0.04)))
    if kind == "armature":
        joints = [replace(j, armature=j.armature + 0.02 * (i + 1)) for i, j in enumerate(joints)]
    elif kind == "friction":
        joints = [replace(j, viscous=0.3 + 0.1 * i, coulomb=0.2 + 0.05 * i)
                  for i, j in enumerate(joints)]
    else:
        raise ValueError(kind)
    return replace(model, joints=tuple(joints))


@pytest.fixture(scope="module")
def arm(robots):
    """``arm(name, variant) -> Robot``, each built once."""
    cache: dict[tuple[str, str], Robot] = {}

    def get(name: str, variant: str = "nominal") -> Robot:
        if (name, variant) not in cache:
            if name in robots and variant == "nominal":
                cache[name, variant] = robots[name]
            else:
                base = (_random_chain(11) if name == "random" else
                        _random_placed_chain(12) if name == "chain" else robots[name].model)
                cache[name, variant] = Robot(_variant(base, variant))
        return cache[name, variant]

    return get


def _oracle(model: RobotModel):
    """(pinocchio model, data, tool frame id) of ``model``, payload as a point mass."""
    pm, frame_id = to_pinocchio(replace(model, payload=Payload()))
    pm.armature = np.array([j.armature for j in model.joints], float)
    payload = model.payload
    if payload.mass > 0:
        frame = pm.frames[frame_id]
        com = frame.placement.act(np.array(payload.position, float))
        pm.appendBodyToJoint(frame.parentJoint, pin.Inertia(payload.mass, com, np.zeros((3, 3))),
                             pin.SE3.Identity())
    return pm, pm.createData(), frame_id


def _friction(model: RobotModel, qd: np.ndarray) -> np.ndarray:
    """Closed-form friction efforts, shape like ``qd`` (N, n)."""
    viscous = np.array([j.viscous for j in model.joints])
    coulomb = np.array([j.coulomb for j in model.joints])
    width = np.array([j.coulomb_width for j in model.joints])
    return viscous * qd + coulomb * np.tanh(qd / width)


def _states(model: RobotModel, count: int, seed: int):
    """Seeded random (q, qd, qdd), each (count, n), within the position range."""
    rng = np.random.default_rng(seed)
    n = model.n
    acc = model.acceleration_limits()
    acc = np.where(np.isfinite(acc), acc, 10.0)
    lower = np.where(np.isfinite(model.lower()), model.lower(), -2 * np.pi)
    upper = np.where(np.isfinite(model.upper()), model.upper(), 2 * np.pi)
    q = rng.uniform(lower, upper, size=(count, n))
    qd = rng.uniform(-1.0, 1.0, size=(count, n)) * model.velocity_limits()
    qdd = rng.uniform(-1.0, 1.0, size=(count, n)) * acc
    return q, qd, qdd


def _mapped(function, *args: np.ndarray) -> np.ndarray:
    """Evaluate a casadi.Function with an (rows, cols) output on N states: (N, rows, cols)."""
    count = args[0].shape[0]
    out = np.array(function.map(count)(*(a.T for a in args)))
    rows, cols = out.shape[0], out.shape[1] // count
    return out.reshape(rows, count, cols).transpose(1, 0, 2)


def _seed(*words: str) -> int:
    return sum((k + 1) * ord(c) for k, c in enumerate("/".join(words)))


# -- against Pinocchio -------------------------------------------------------------------

@pytest.mark.parametrize("variant", ("nominal", "payload"))
@pytest.mark.parametrize("name", ARMS)
def test_fk_matches_pinocchio(arm, name, variant):
    robot = arm(name, variant)
    pm, data, fid = _oracle(robot.model)
    q, _, _ = _states(robot.model, N_ORACLE, _seed("fk", name, variant))
    ours = robot.fk_batch(q)
    theirs = np.empty_like(ours)
    for k in range(N_ORACLE):
        pin.framesForwardKinematics(pm, data, q[k])
        theirs[k] = data.oMf[fid].homogeneous
    worst = np.max(np.abs(ours - theirs))
    assert worst <= ORACLE_TOL, f"worst |fk - pinocchio| = {worst:.3g}"


@pytest.mark.parametrize("variant", ("nominal", "payload"))
@pytest.mark.parametrize("name", ARMS)
def test_jacobian_matches_pinocchio(arm, name, variant):
    robot = arm(name, variant)
    pm, data, fid = _oracle(robot.model)
    q, _, _ = _states(robot.model, N_ORACLE, _seed("jac", name, variant))
    ours = _mapped(robot.functions.jacobian, q)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED  # tool origin velocity, base axes
    theirs = np.array([pin.computeFrameJacobian(pm, data, qk, fid, frame) for qk in q])
    worst = np.max(np.abs(ours - theirs))
    assert worst <= ORACLE_TOL, f"worst |J - pinocchio| = {worst:.3g}"


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ARMS)
def test_rnea_matches_pinocchio(arm, name, variant):
    robot = arm(name, variant)
    pm, data, _ = _oracle(robot.model)
    q, qd, qdd = _states(robot.model, N_ORACLE, _seed("rnea", name, variant))
    theirs = np.array([pin.rnea(pm, data, q[k], qd[k], qdd[k]) for k in range(N_ORACLE)])
    theirs += _friction(robot.model, qd)
    worst = np.max(np.abs(robot.rnea_batch(q, qd, qdd) - theirs))
    assert worst <= ORACLE_TOL, f"worst |rnea - pinocchio| = {worst:.3g}"
    for k in range(5):  # the single-state interface too
        np.testing.assert_allclose(robot.rnea(q[k], qd[k], qdd[k]), theirs[k],
                                   rtol=0, atol=ORACLE_TOL)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ARMS)
def test_mass_matrix_matches_pinocchio(arm, name, variant):
    robot = arm(name, variant)
    pm, data, _ = _oracle(robot.model)
    q, _, _ = _states(robot.model, N_ORACLE, _seed("crba", name, variant))
    theirs = []
    for qk in q:
        upper = np.triu(pin.crba(pm, data, qk))  # crba fills the upper triangle
        theirs.append(upper + np.triu(upper, 1).T)
    ours = _mapped(robot.functions.mass_matrix, q)
    worst = np.max(np.abs(ours - np.array(theirs)))
    assert worst <= ORACLE_TOL, f"worst |M - pinocchio| = {worst:.3g}"


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ARMS)
def test_forward_dynamics_matches_pinocchio_aba(arm, name, variant):
    robot = arm(name, variant)
    pm, data, _ = _oracle(robot.model)
    q, qd, _ = _states(robot.model, 200, _seed("aba", name, variant))
    rng = np.random.default_rng(_seed("tau", name, variant))
    tau = rng.uniform(-1.0, 1.0, size=q.shape) * robot.model.effort_limits()
    free = tau - _friction(robot.model, qd)  # what is left to accelerate the links
    theirs = np.array([pin.aba(pm, data, q[k], qd[k], free[k]) for k in range(len(q))])
    ours = _mapped(robot.functions.forward_dynamics, q, qd, tau)[:, :, 0]
    scale = 1.0 + np.max(np.abs(theirs))
    worst = np.max(np.abs(ours - theirs))
    assert worst <= ORACLE_TOL * scale, f"worst |qdd - aba| = {worst:.3g} (scale {scale:.3g})"


# -- physical properties -----------------------------------------------------------------

@pytest.mark.parametrize("variant", ("nominal", "payload", "armature"))
@pytest.mark.parametrize("name", ARMS)
def test_mass_matrix_symmetric_positive_definite(arm, name, variant):
    """M built column by column from rnea (no symmetrisation) is symmetric and M(q) > 0."""
    robot = arm(name, variant)
    n = robot.n
    q, _, _ = _states(robot.model, 50, _seed("spd", name, variant))
    for qk in q:
        g = robot.rnea(qk, np.zeros(n), np.zeros(n))
        columns = np.column_stack([robot.rnea(qk, np.zeros(n), e) - g for e in np.eye(n)])
        scale = np.max(np.abs(columns))
        assert np.max(np.abs(columns - columns.T)) <= 1e-12 * scale
        eig = np.linalg.eigvalsh(robot.mass_matrix(qk))
        assert eig[0] > 0, f"M(q) not positive definite at q = {qk}: eigenvalues {eig}"


@pytest.mark.parametrize("variant", ("nominal", "payload"))
@pytest.mark.parametrize("name", ARMS)
def test_gravity_is_gradient_of_potential_energy(arm, name, variant):
    robot = arm(name, variant)
    n, step = robot.n, 1e-6
    q, _, _ = _states(robot.model, 30, _seed("grav", name, variant))
    for qk in q:
        grad = np.empty(n)
        for i, e in enumerate(np.eye(n) * step):
            grad[i] = (robot.energy(qk + e, np.zeros(n))[1]
                       - robot.energy(qk - e, np.zeros(n))[1]) / (2 * step)
        tau = robot.rnea(qk, np.zeros(n), np.zeros(n))
        tol = 1e-6 * max(1.0, np.max(np.abs(grad)))
        np.testing.assert_allclose(tau, grad, rtol=0, atol=tol)
        np.testing.assert_allclose(robot.gravity(qk), grad, rtol=0, atol=tol)


def _sine_motion(model: RobotModel, t: np.ndarray, rng: np.random.Generator):
    """q(t) = mid + sum_k A_k sin(w_k t + phi_k) and its two derivatives, each (T, n)."""
    lo = np.where(np.isfinite(model.lower()), model.lower(), -np.pi)
    hi = np.where(np.isfinite(model.upper()), model.upper(), np.pi)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    amp = rng.uniform(0.05, 0.3, size=(3, model.n)) * half
    w = rng.uniform(0.5, 3.0, size=(3, model.n))
    phi = rng.uniform(0.0, 2 * np.pi, size=(3, model.n))
    arg = w[None] * t[:, None, None] + phi[None]  # (T, 3, n)
    q = mid + np.sum(amp * np.sin(arg), axis=1)
    qd = np.sum(amp * w * np.cos(arg), axis=1)
    qdd = -np.sum(amp * w**2 * np.sin(arg), axis=1)
    return q, qd, qdd


@pytest.mark.parametrize("variant", ("nominal", "payload", "armature"))
@pytest.mark.parametrize("name", ARMS)
def test_power_balance(arm, name, variant):
    """tau . qd = d(K + P)/dt along random smooth motions (no friction)."""
    robot = arm(name, variant)
    rng = np.random.default_rng(_seed("power", name, variant))
    h = 1e-4  # time step of the central difference [s]
    t = np.linspace(0.0, 3.0, 120)
    energy = robot.functions.energy.map(3 * len(t))
    for _ in range(3):
        q, qd, qdd = _sine_motion(robot.model, np.concatenate([t, t - h, t + h]), rng)
        kinetic, potential = (np.array(x).ravel() for x in energy(q.T, qd.T))
        total = (kinetic + potential).reshape(3, len(t))
        dE_dt = (total[2] - total[1]) / (2 * h)
        power = np.sum(robot.rnea_batch(q[: len(t)], qd[: len(t)], qdd[: len(t)])
                       * qd[: len(t)], axis=1)
        scale = np.max(np.abs(power))
        worst = np.max(np.abs(dE_dt - power))
        assert worst <= 1e-6 * scale, f"power balance off by {worst:.3g} W (scale {scale:.3g})"


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ARMS)
def test_forward_dynamics_inverts_rnea(arm, name, variant):
    robot = arm(name, variant)
    q, qd, qdd = _states(robot.model, 200, _seed("fd", name, variant))
    tau = robot.rnea_batch(q, qd, qdd)
    back = _mapped(robot.functions.forward_dynamics, q, qd, tau)[:, :, 0]
    worst = np.max(np.abs(back - qdd))
    assert worst <= 1e-9 * (1.0 + np.max(np.abs(qdd))), f"worst |fd(rnea) - qdd| = {worst:.3g}"


@pytest.mark.parametrize("variant", ("nominal", "payload"))
@pytest.mark.parametrize("name", ARMS)
def test_jacobian_is_derivative_of_fk(arm, name, variant):
    """Linear rows: d(position)/dq; angular rows: vee(dR/dq_i R^T); central differences."""
    robot = arm(name, variant)
    step = 1e-6
    q, _, _ = _states(robot.model, 30, _seed("jfd", name, variant))
    for qk in q:
        R = robot.fk(qk)[:3, :3]
        fd = np.empty((6, robot.n))
        for i, e in enumerate(np.eye(robot.n) * step):
            T_plus, T_minus = robot.fk(qk + e), robot.fk(qk - e)
            fd[:3, i] = (T_plus[:3, 3] - T_minus[:3, 3]) / (2 * step)
            W = (T_plus[:3, :3] - T_minus[:3, :3]) / (2 * step) @ R.T  # skew(omega_i)
            fd[3:, i] = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
        np.testing.assert_allclose(robot.jacobian(qk), fd, rtol=0, atol=1e-6)
