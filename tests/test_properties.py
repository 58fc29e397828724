"""Property-based test of ``planner plan``: random valid and invalid scenarios on a few
small arms (and a few broken models).

- exit 0: the certificate passes on an independent recomputation from the exported CSV:
  every position within its range exactly; efforts equal to Pinocchio's inverse dynamics
  of the rows plus the model's smooth friction; velocity, acceleration and effort usage
  within the stated tolerance;
- exit 2 or 3: one line on stderr, no traceback, nothing written.

A few dozen examples on meshes of 4 to 8 intervals, with a per-example deadline.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from planner.check import TOLERANCE
from planner.cli import main
from planner.io import load_robot

JOINT = """\
  - name: {name}
    type: {type}
    dh: {{a: {a}, alpha: {alpha}, d: {d}}}
    limits: {{position: [{lo}, {hi}], velocity: {vel}, acceleration: {acc}, effort: {eff}}}
    link: {{mass: {mass}, com: [{com}, 0, 0], inertia: [{i1}, {i2}, {i2}, 0, 0, 0]}}
    friction: {{viscous: {visc}, coulomb: {coul}}}
"""

ARMS = {
    # two revolute joints, a pitch over a yaw
    "rr": [dict(name="j1", type="revolute", a=0.0, alpha="pi/2", d=0.2, lo=-2.0, hi=2.0,
                vel=2.0, acc=15.0, eff=20.0, mass=1.0, com=0.0, i1=0.01, i2=0.01,
                visc=0.05, coul=0.2),
           dict(name="j2", type="revolute", a=0.3, alpha=0, d=0.0, lo=-1.5, hi=1.5,
                vel=3.0, acc=20.0, eff=15.0, mass=0.8, com=-0.15, i1=0.001, i2=0.01,
                visc=0.0, coul=0.3)],
    # a yaw and a slide
    "rp": [dict(name="j1", type="revolute", a=0.1, alpha=0, d=0.1, lo=-2.5, hi=2.5,
                vel=2.0, acc=10.0, eff=20.0, mass=1.0, com=-0.05, i1=0.01, i2=0.01,
                visc=0.1, coul=0.5),
           dict(name="s2", type="prismatic", a=0.0, alpha=0, d=0.0, lo=0.0, hi=0.3,
                vel=0.5, acc=4.0, eff=60.0, mass=0.5, com=0.0, i1=0.002, i2=0.002,
                visc=1.0, coul=2.0)],
}


def model_text(arm: str, broken: str | None = None) -> str:
    joints = [dict(j) for j in ARMS[arm]]
    if broken == "point_masses":  # zero-length links, point masses: singular
        for j in joints:
            j.update(a=0.0, d=0.0, com=0.0, i1=0.0, i2=0.0)
    if broken == "inverted_range":
        joints[1].update(lo=joints[1]["hi"], hi=joints[1]["lo"])
    if broken == "negative_effort":
        joints[0].update(eff=-1.0)
    return f"name: {arm}\njoints:\n" + "".join(JOINT.format(**j) for j in joints)


@st.composite
def cases(draw):
    arm = draw(st.sampled_from(sorted(ARMS)))
    joints = ARMS[arm]
    lo = np.array([j["lo"] for j in joints])
    hi = np.array([j["hi"] for j in joints])

    def point():
        return [round(draw(st.floats(float(a), float(b))), 4) for a, b in zip(lo, hi,
                                                                              strict=True)]

    start, goal = point(), point()
    objective = draw(st.sampled_from(["minimum_time", "minimum_torque"]))
    lines = [f"robot: {arm}.yaml", f"objective: {objective}",
             f"start: {{positions: {start}}}", f"goal: {{positions: {goal}}}",
             f"collocation: {{intervals: {draw(st.integers(4, 8))}}}",
             f"limits: {{velocity_scale: {draw(st.sampled_from([0.5, 1.0]))}, "
             f"effort_scale: {draw(st.sampled_from([0.05, 0.5, 1.0]))}}}",
             "output: {rate: 50}"]
    if objective == "minimum_torque":
        lines.append(f"duration: {draw(st.sampled_from([0.3, 1.5, 3.0]))}")
    broken_model = None
    fault = draw(st.sampled_from([None, None, None, "goal_out_of_range", "wrong_length",
                                  "unknown_key", "bad_scale", "model"]))
    if fault == "goal_out_of_range":
        lines[3] = f"goal: {{positions: {[float(hi[0]) + 0.1, goal[1]]}}}"
    elif fault == "wrong_length":
        lines[3] = f"goal: {{positions: {goal + [0.0]}}}"
    elif fault == "unknown_key":
        lines.append("colocation: {intervals: 5}")
    elif fault == "bad_scale":
        lines[5] = "limits: {velocity_scale: -1}"
    elif fault == "model":
        broken_model = draw(st.sampled_from(["point_masses", "inverted_range",
                                             "negative_effort"]))
    return arm, broken_model, "\n".join(lines) + "\n", fault


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(open(path)))
    return rows[0], np.array(rows[1:], float)


def independent_certificate(folder: Path, model_path: Path) -> None:
    """Recompute the certificate of an exported plan from its CSV alone."""
    import pinocchio as pin

    from planner.pinocchio_model import to_pinocchio

    robot = load_robot(model_path)
    model = robot.model
    names, data = read_csv(folder / "trajectory.csv")
    cols = {k: [names.index(f"{k}_{j.name}") for j in model.joints]
            for k in ("pos", "vel", "acc", "effort")}
    q, qd, qdd, tau = (data[:, cols[k]] for k in ("pos", "vel", "acc", "effort"))
    lo = np.array([j.limits.lower for j in model.joints])
    hi = np.array([j.limits.upper for j in model.joints])
    assert np.all(q >= lo) and np.all(q <= hi), "a position leaves its range"
    pm, _ = to_pinocchio(model)
    pd = pm.createData()
    rigid = np.array([pin.rnea(pm, pd, a, b, c).copy() for a, b, c in zip(q, qd, qdd,
                                                                          strict=True)])
    visc = np.array([j.viscous for j in model.joints])
    coul = np.array([j.coulomb for j in model.joints])
    width = np.array([j.coulomb_width for j in model.joints])
    expected = rigid + visc * qd + coul * np.tanh(qd / width)
    np.testing.assert_allclose(tau, expected, atol=1e-6 * max(1.0, np.abs(expected).max()))
    import json

    meta = json.loads((folder / "trajectory.json").read_text())["meta"]
    limits = meta["limits"]
    for k, key in ((qd, "velocity"), (qdd, "acceleration"), (expected, "effort")):
        bound = np.array([limits[j.name][key] or np.inf for j in model.joints], float)
        usage = np.max(np.abs(k) / bound)
        assert usage <= 1.0 + TOLERANCE, f"{key} usage {usage} on the exported rows"
    assert meta["verification"]["passed"] is True
    assert set(meta["verification"]["checks"].values()) <= {"pass"}


@pytest.fixture(scope="module", autouse=True)
def no_compile():
    """Evaluate the kernels in CasADi's VM: each random arm would otherwise compile."""
    old = os.environ.get("PLANNER_NO_COMPILE")
    os.environ["PLANNER_NO_COMPILE"] = "1"
    yield
    if old is None:
        os.environ.pop("PLANNER_NO_COMPILE")
    else:
        os.environ["PLANNER_NO_COMPILE"] = old


@settings(max_examples=24, deadline=timedelta(seconds=40), derandomize=True,
          suppress_health_check=[HealthCheck.too_slow], database=None)
@given(cases())
def test_plan_exit_status_matches_an_independent_certificate(case):
    arm, broken_model, scenario, fault = case
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        model_path = tmp / f"{arm}.yaml"
        model_path.write_text(model_text(arm, broken_model))
        (tmp / "s.yaml").write_text(scenario)
        out = tmp / "out"
        err, std = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
            status = main(["plan", str(tmp / "s.yaml"), "--out", str(out), "--quiet"]) \
                if "--quiet" in _plan_flags() else main(["plan", str(tmp / "s.yaml"),
                                                          "--out", str(out)])
        text = err.getvalue()
        event(f"exit {status}")
        assert "Traceback" not in text + std.getvalue()
        if fault is not None:
            assert status == 2, (fault, text)
        assert status in (0, 2, 3), text
        if status == 0:
            independent_certificate(out, model_path)
        else:
            lines = [line for line in text.splitlines() if line.strip()]
            assert len(lines) == 1, text
            assert not out.exists() or not any(out.iterdir())


def _plan_flags() -> str:
    with contextlib.redirect_stdout(io.StringIO()) as buf, contextlib.suppress(SystemExit):
        main(["plan", "--help"])
    return buf.getvalue()
