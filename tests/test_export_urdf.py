"""``planner export-urdf``: the written URDF, loaded by Pinocchio's own URDF reader, has
the model's dynamics to 1e-12; loaded back by the planner, it is the same model.

The models: Chula 2 and the PUMA 560 (DH tables), the friction arm of the tests, and
Chula 2 with a payload and a turned, offset tool. Pinocchio does not read armature from a
URDF (there is no tag for it), so its ``model.armature`` is set from the model here; the
round trip through the planner compares with the model without armature. Friction is
not part of Pinocchio's rnea: the model's friction term is added to it, as in
tests/test_urdf.py.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_oracle import relative, symmetric, worst_differences

import planner
from planner.cli import main
from planner.errors import InputError
from planner.io.urdf_writer import TOOL_LINK, unrepresented, write_urdf
from planner.model import Payload, rpy_matrix

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"
PUMA = ROOT / "models" / "puma560.yaml"
FRICTION = ROOT / "tests" / "models" / "elbow_friction.yaml"
COUNT = 200
TOL = 1e-12


def _tooled_chula2() -> planner.Robot:
    """Chula 2 carrying a payload, with a tool turned and offset from the flange."""
    model = planner.load_robot(CHULA2).model
    tool = np.eye(4)
    tool[:3, :3] = rpy_matrix(0.3, -0.7, 1.1)
    tool[:3, 3] = [0.02, -0.01, 0.05]
    return planner.Robot(replace(model, payload=Payload(0.7, (0.01, 0.02, 0.03)),
                                 tool_offset=tuple(tuple(r) for r in tool)))


@pytest.fixture(scope="module")
def arms() -> dict[str, planner.Robot]:
    return {"chula2": planner.load_robot(CHULA2), "puma560": planner.load_robot(PUMA),
            "friction": planner.load_robot(FRICTION), "tooled": _tooled_chula2()}


def _states(robot: planner.Robot, seed: int):
    rng = np.random.default_rng(seed)
    lo, hi = robot.model.sampling_range()
    q = rng.uniform(lo, hi, size=(COUNT, robot.n))
    qd = rng.uniform(-1, 1, size=q.shape) * robot.model.velocity_limits()
    qdd = rng.uniform(-10, 10, size=q.shape)
    return q, qd, qdd


@pytest.mark.parametrize("which", ["chula2", "puma560", "friction", "tooled"])
def test_pinocchio_reads_the_models_dynamics(which, arms, tmp_path):
    robot = arms[which]
    path = write_urdf(robot.model, tmp_path / f"{which}.urdf")
    pm = pin.buildModelFromUrdf(str(path))
    assert tuple(pm.names[1:]) == robot.joint_names
    # (URDF has no gravity tag: Pinocchio's default is the models')
    assert np.array_equal(pm.gravity.linear, np.array(robot.model.gravity))
    pm.armature = np.array([j.armature for j in robot.model.joints])  # not in URDF
    q, qd, qdd = _states(robot, 11)
    worst = worst_differences(robot, pm, TOOL_LINK, q, qd, qdd)
    assert max(worst.values()) <= TOL, worst
    if which == "puma560":  # the armature matters here: without it Pinocchio differs
        pm.armature = np.zeros(robot.n)
        assert relative(robot.mass_matrix(q[0]),
                        symmetric(pin.crba(pm, pm.createData(), q[0]))) > 1e-3


@pytest.mark.parametrize("which", ["chula2", "puma560", "friction", "tooled"])
def test_the_planner_reads_it_back_as_the_same_model(which, arms, tmp_path):
    """Wrapped with ``tip: tool`` (the chain ends at the tool link; without it the tool
    frame would be link n's, the URDF rule), the URDF is the model without its armature."""
    robot = arms[which]
    model = replace(robot.model, joints=tuple(replace(j, armature=0.0)
                                              for j in robot.model.joints))
    original = planner.Robot(model)
    urdf = write_urdf(robot.model, tmp_path / "arm.urdf")
    wrapper = tmp_path / "arm.yaml"
    wrapper.write_text(f"urdf: arm.urdf\ntip: {TOOL_LINK}\n")
    back = planner.load_robot(wrapper)
    assert back.joint_names == original.joint_names
    for a, b in zip(back.model.joints, model.joints, strict=True):
        assert (a.type, a.viscous, a.coulomb) == (b.type, b.viscous, b.coulomb)
        assert (a.limits.lower, a.limits.upper, a.limits.velocity, a.limits.effort) == (
            b.limits.lower, b.limits.upper, b.limits.velocity, b.limits.effort)
    q, qd, qdd = _states(robot, 5)
    worst = {
        "fk": relative(back.fk_batch(q), original.fk_batch(q)),
        "frames": relative([back.frames(qk) for qk in q], [original.frames(qk) for qk in q]),
        "jacobian": relative([back.jacobian(qk) for qk in q],
                              [original.jacobian(qk) for qk in q]),
        "rnea": relative(back.rnea_batch(q, qd, qdd), original.rnea_batch(q, qd, qdd)),
        "mass matrix": relative([back.mass_matrix(qk) for qk in q],
                                 [original.mass_matrix(qk) for qk in q]),
    }
    assert max(worst.values()) <= TOL, worst
    plain = planner.load_robot(urdf)  # as it is: the tool frame is link n's
    np.testing.assert_allclose(plain.fk(q[0]), original.frames(q[0])[-1], rtol=0, atol=TOL)


def test_the_file_says_what_urdf_cannot_hold(arms, tmp_path):
    puma = arms["puma560"].model
    lost = unrepresented(puma)
    assert lost[0] == "armature (q1, q2, q3, q4, q5, q6)"
    assert lost[1].startswith("acceleration limits")
    text = write_urdf(puma, tmp_path / "p.urdf").read_text()
    assert "armature (q1, q2, q3, q4, q5, q6)" in text
    root = ET.parse(tmp_path / "p.urdf").getroot()
    q2 = root.find("joint[@name='q2']")
    assert q2.find("limit").attrib == {"lower": "-0.7853982", "upper": "3.9269908",
                                       "velocity": "1.51", "effort": "186.4"}
    leaves = {el.get("name") for el in root.iter("link")} - {
        el.find("parent").get("link") for el in root.iter("joint")}
    assert leaves == {TOOL_LINK}


def test_cli_writes_the_file_and_prints_its_path(tmp_path, capsys):
    out = tmp_path / "sub" / "chula2.urdf"
    assert main(["export-urdf", str(CHULA2), "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert printed.out.strip() == str(out)
    assert "acceleration limits" in printed.err  # the note of what is left out
    assert pin.buildModelFromUrdf(str(out)).nq == 5
    assert [p.name for p in out.parent.iterdir()] == ["chula2.urdf"]


def test_cli_bad_input_is_exit_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "arm.urdf"
    out.write_text("earlier")
    assert main(["export-urdf", str(tmp_path / "missing.yaml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.yaml" in err[0] and "not found" in err[0]
    assert out.read_text() == "earlier"
    assert main(["export-urdf", str(CHULA2), "--out", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_a_failed_write_leaves_the_earlier_file(tmp_path, monkeypatch):
    out = tmp_path / "arm.urdf"
    out.write_text("earlier")

    def broken(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("planner.io.files.os.replace", broken)
    with pytest.raises(InputError, match="No space left"):
        write_urdf(planner.load_robot(CHULA2).model, out)
    assert out.read_text() == "earlier"
    assert [p.name for p in tmp_path.iterdir()] == ["arm.urdf"]
