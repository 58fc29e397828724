"""A DH table made into a kinematic chain (planner.dh) gives the numbers of the DH formulas.

The reference is ``tests/dh_reference.py``, a frozen copy of the DH dynamics the planner
had before its model became a chain. Every shipped DH model, the test model, and a seeded
random DH chain (with a tool offset, a payload, armature and friction) must agree with it
to 1e-12 (relative to the quantity's size) in fk, the Jacobian, rnea and the mass matrix,
on seeded random states.
"""

from __future__ import annotations

from pathlib import Path

import dh_reference as ref
import numpy as np
import pytest
from random_chains import random_dh_table
from scipy.spatial.transform import Rotation

from planner import Payload, Robot, load_model
from planner.dh import dh_model, distal

ROOT = Path(__file__).resolve().parents[1]
FILES = {"chula2": ROOT / "models" / "chula2.yaml", "puma560": ROOT / "models" / "puma560.yaml",
         "elbow_friction": ROOT / "tests" / "models" / "elbow_friction.yaml"}
TOL = 1e-12
COUNT = 200


def _cases():
    out = {}
    for name, path in FILES.items():
        model = load_model(path)
        out[name] = (model, ref.DHTable(model.dh, model.tool_offset, model.payload,
                                        model.gravity))
    table = random_dh_table(5, friction=True)
    offset = np.eye(4)
    offset[:3, :3] = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    offset[:3, 3] = [0.02, -0.01, 0.05]
    payload = Payload(mass=1.0, position=(0.03, 0.01, 0.04))
    tool = tuple(map(tuple, offset))
    model = dh_model("random", table, tool_offset=tool, payload=payload,
                     gravity=(1.0, -2.0, -9.5))
    out["random"] = (model, ref.DHTable(tuple(table), tool, payload, (1.0, -2.0, -9.5)))
    return out


CASES = _cases()


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request):
    model, table = CASES[request.param]
    return Robot(model), ref.build_functions(table), table


def _states(robot: Robot, seed: int):
    rng = np.random.default_rng(seed)
    lo, hi = robot.model.lower(), robot.model.upper()
    q = rng.uniform(lo, hi, size=(COUNT, robot.n))
    qd = rng.uniform(-1, 1, size=q.shape) * robot.model.velocity_limits()
    qdd = rng.uniform(-10, 10, size=q.shape)
    return q, qd, qdd


def _close(ours, theirs, what):
    ours, theirs = np.asarray(ours, float), np.asarray(theirs, float)
    worst = float(np.max(np.abs(ours - theirs)))
    scale = max(1.0, float(np.max(np.abs(theirs))))
    assert worst <= TOL * scale, f"{what}: worst difference {worst:.3g} (scale {scale:.3g})"


def test_chain_matches_the_dh_formulas(pair):
    robot, old, _ = pair
    q, qd, qdd = _states(robot, 7)
    for k in range(COUNT):
        _close(robot.fk(q[k]), np.array(old.fk(q[k])), "fk")
        _close(robot.jacobian(q[k]), np.array(old.jacobian(q[k])), "jacobian")
        _close(robot.rnea(q[k], qd[k], qdd[k]), np.array(old.rnea(q[k], qd[k], qdd[k])).ravel(),
               "rnea")
        _close(robot.mass_matrix(q[k]), np.array(old.mass_matrix(q[k])), "mass matrix")


def test_dh_frames_are_chain_frames_times_the_distal_offset(pair):
    """DH frame i = chain frame i @ Tx(a_i) Rx(alpha_i): the chain's frames sit on the axes."""
    robot, old, table = pair
    q, _, _ = _states(robot, 8)
    for k in range(20):
        theirs = np.array(old.frames(q[k])).reshape(robot.n, 4, 4)
        ours = robot.frames(q[k]) @ np.array([distal(j) for j in table.joints])
        _close(ours, theirs, "frames")
