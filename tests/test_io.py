"""Exported files of a hand-made result: formats, agreement, and all-or-nothing writing.

The trajectory is one global quintic rest-to-rest blend, so its positions, velocities and
accelerations have a closed form to compare against; efforts are checked against
Pinocchio's rnea.
"""

from __future__ import annotations

import csv
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from planner.errors import InputError, NoSolutionError
from planner.export import OUTPUT_FILES, read_trajectory_json, time_from_start, write_outputs
from planner.limits import KINDS
from planner.pinocchio_model import to_pinocchio
from planner.problem import JointTarget, Problem
from planner.result import PlanResult
from planner.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
Q0 = np.array([0.1, 0.2, -0.02, 0.0, 0.3])
Q1 = np.array([1.2, -0.8, -0.15, 0.9, 0.6])
T = 1.234  # not a multiple of 1/rate: the last interval is shorter


def blend(t):
    """Closed-form rest-to-rest quintic: q, qd, qdd at times t (N,) -> (N, 5) each."""
    s = np.asarray(t)[:, None] / T
    h = 10 * s**3 - 15 * s**4 + 6 * s**5
    hd = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    hdd = (60 * s - 180 * s**2 + 120 * s**3) / T**2
    return Q0 + h * (Q1 - Q0), hd * (Q1 - Q0), hdd * (Q1 - Q0)


def make_result(robot, *, success=True) -> PlanResult:
    knots = np.linspace(0.0, T, 7)
    traj = Trajectory.from_quintic(robot, knots, *blend(knots))
    problem = Problem(robot, JointTarget(Q0), JointTarget(Q1), output_rate=50.0, name="hand",
                      source=str(ROOT / "scenarios" / "reference.yaml"))
    status = "solved" if success else "solver_failed"
    return PlanResult(success=success, status=status, message="a quintic blend",
                      problem=problem, method="collocation", trajectory=traj, objective=T,
                      iterations=7, build_time=0.01, solve_time=0.02, scheme="quintic",
                      intervals=6, verification={"max_defect": 1e-10},
                      baseline={"method": "toppra_straight_line", "duration": 2.0,
                                "ratio": T / 2.0}, log="IPOPT says hello\n")


@pytest.fixture(scope="module")
def written(chula2, tmp_path_factory):
    result = make_result(chula2)
    out = tmp_path_factory.mktemp("io") / "run" / "hand"
    files = write_outputs(result, out, animation=False)
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    return result, out, files, rows


def test_files_written(written):
    _, out, files, _ = written
    names = {f.name for f in files}
    assert names == set(OUTPUT_FILES) - {"animation.html"}
    assert sorted(p.name for p in out.parent.iterdir()) == ["hand"]  # no staging left
    assert (out / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "ipopt.log").read_text() == "IPOPT says hello\n"


def test_csv_columns_times_and_values(written, chula2):
    _, _, _, rows = written
    names = chula2.joint_names
    assert rows[0] == ["t"] + [f"{p}_{j}" for p in ("pos", "vel", "acc", "effort")
                               for j in names]
    data = np.array(rows[1:], float)
    t = data[:, 0]
    expected_t = np.append(np.arange(0, 62) / 50.0, T)  # 0, 0.02, ..., 1.22, then 1.234
    np.testing.assert_allclose(t, expected_t, atol=1e-12)
    q, qd, qdd = blend(t)
    n = len(names)
    np.testing.assert_allclose(data[:, 1:1 + n], q, atol=1e-9)
    np.testing.assert_allclose(data[:, 1 + n:1 + 2 * n], qd, atol=1e-8)
    np.testing.assert_allclose(data[:, 1 + 2 * n:1 + 3 * n], qdd, atol=1e-7)


def test_csv_effort_is_pinocchio_rnea(written, chula2):
    import pinocchio as pin

    data = np.array(written[3][1:], float)
    n = chula2.n
    pm, _ = to_pinocchio(chula2.model)
    pd = pm.createData()
    for row in data[::5]:
        q, qd, qdd, tau = (row[1 + k * n:1 + (k + 1) * n] for k in range(4))
        np.testing.assert_allclose(tau, pin.rnea(pm, pd, q, qd, qdd), atol=1e-9)


def test_json_agrees_with_csv_and_carries_meta(written, chula2):
    result, out, _, rows = written
    doc = json.loads((out / "trajectory.json").read_text())
    data = np.array(rows[1:], float)
    n = chula2.n
    assert doc["joint_names"] == list(chula2.joint_names)
    assert len(doc["points"]) == data.shape[0]
    for point, row in zip(doc["points"], data, strict=True):
        tfs = point["time_from_start"]
        assert set(tfs) == {"sec", "nanosec"} and 0 <= tfs["nanosec"] < 10**9
        assert abs(tfs["sec"] + tfs["nanosec"] * 1e-9 - row[0]) < 1e-9
        for k, field in enumerate(("positions", "velocities", "accelerations", "effort")):
            assert point[field] == row[1 + k * n:1 + (k + 1) * n].tolist()  # exact
    meta = doc["meta"]
    model_file = (out / meta["robot"]["file"]).resolve()
    assert model_file == (ROOT / "models" / "chula2.yaml").resolve()
    assert meta["robot"]["sha256"] == hashlib.sha256(model_file.read_bytes()).hexdigest()
    assert meta["robot"]["name"] == "chula2"
    assert (out / meta["scenario"]).resolve() == (ROOT / "scenarios" / "reference.yaml")
    assert meta["objective"] == {"kind": "minimum_time", "value": T, "time_weight": 1.0,
                                 "torque_weight": 0.0}
    assert meta["duration"] == pytest.approx(T)
    assert meta["solver"] == {"status": "solved", "iterations": 7, "solve_time": 0.02,
                              "build_time": 0.01}
    assert meta["collocation"] == {"scheme": "quintic", "intervals": 6, "nodes": 7,
                                   "solver": "ipopt"}
    assert meta["method"] == "collocation" and meta["baseline"]["ratio"] == T / 2.0
    assert meta["verification"] == {"max_defect": 1e-10}
    # worst usage per joint, checked against the CSV rows and the model's limits
    m = chula2.model
    usage = meta["limit_usage"]
    vel = np.abs(data[:, 1 + n:1 + 2 * n]).max(axis=0) / m.velocity_limits()
    for j, name in enumerate(chula2.joint_names):
        assert set(usage[name]) == set(KINDS) | {"worst", "worst_kind"}
        assert usage[name]["velocity"] == pytest.approx(vel[j], rel=2e-3)
        assert usage[name]["worst"] == max(usage[name][k] for k in KINDS)
        assert usage[name][usage[name]["worst_kind"]] == usage[name]["worst"]


def test_reader_and_npz_agree_with_csv(written):
    _, out, _, rows = written
    data = np.array(rows[1:], float)
    doc = read_trajectory_json(out / "trajectory.json")
    np.testing.assert_allclose(doc["t"], data[:, 0], atol=1e-9)
    npz = np.load(out / "trajectory.npz")
    np.testing.assert_array_equal(npz["t"], data[:, 0])
    np.testing.assert_array_equal(npz["q"], doc["positions"])
    np.testing.assert_array_equal(npz["tau"], doc["effort"])
    assert list(npz["joint_names"]) == list(doc["joint_names"])


def test_report_text(written):
    result, out, _, _ = written
    text = (out / "report.txt").read_text()
    assert "duration 1.234 s" in text
    assert "TOPPRA straight-line baseline 2 s, planned / baseline = 0.6170" in text
    assert "max_defect: 1e-10" in text
    for name in result.problem.robot.joint_names:
        assert f"\n  {name} " in text


@pytest.mark.parametrize("t, sec, nanosec", [(0.0, 0, 0), (1.5, 1, 500_000_000),
                                              (2.9999999999, 3, 0), (0.01, 0, 10_000_000)])
def test_time_from_start(t, sec, nanosec):
    assert time_from_start(t) == {"sec": sec, "nanosec": nanosec}


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_failed_write_keeps_the_earlier_result(chula2, tmp_path, monkeypatch):
    out = tmp_path / "keep"
    write_outputs(make_result(chula2), out, animation=False)
    before = snapshot(out)

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("planner.report.write_figure", broken)
    with pytest.raises(OSError):
        write_outputs(make_result(chula2), out, animation=False, rate=10)
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep"]


def test_rewrite_replaces_and_foreign_files_stay(chula2, tmp_path):
    out = tmp_path / "mixed"
    out.mkdir()
    (out / "notes.md").write_text("mine")
    (out / "animation.html").write_text("stale")
    write_outputs(make_result(chula2), out, animation=False, rate=10)
    assert (out / "notes.md").read_text() == "mine"
    assert not (out / "animation.html").exists()  # not part of this result
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 1 + 13 + 1  # header, 0..1.2 every 0.1 s, and T
    write_outputs(make_result(chula2), out, animation=False, rate=20)
    assert len((out / "trajectory.csv").read_text().splitlines()) == 1 + 25 + 1


def test_rewriting_the_working_folder_keeps_it(chula2, tmp_path, monkeypatch):
    out = tmp_path / "here"
    write_outputs(make_result(chula2), out, animation=False, rate=10)
    monkeypatch.chdir(out)
    inode = out.stat().st_ino
    write_outputs(make_result(chula2), ".", animation=False, rate=20)
    assert out.stat().st_ino == inode and Path.cwd().exists()
    assert len((out / "trajectory.csv").read_text().splitlines()) == 1 + 25 + 1


def test_unusable_folders_and_failed_results_write_nothing(chula2, tmp_path):
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    for target, pattern in ((blocker, "exists and is not a folder"),
                            (blocker / "sub" / "out", "is a file, not a folder")):
        with pytest.raises(InputError, match=pattern):
            write_outputs(make_result(chula2), target, animation=False)
    with pytest.raises(NoSolutionError, match="a quintic blend"):
        write_outputs(make_result(chula2, success=False), tmp_path / "nope", animation=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]
    assert blocker.read_text() == "x"


def test_reader_rejects_what_is_not_a_trajectory(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="is not a trajectory JSON file"):
        read_trajectory_json(bad)
    bad.write_text('{"joint_names": ["a"], "points": [{"positions": [1]}]}')
    with pytest.raises(InputError, match="malformed points"):
        read_trajectory_json(bad)
    with pytest.raises(InputError, match="file not found"):
        read_trajectory_json(tmp_path / "missing.json")


def test_a_symlinked_output_folder_stays_a_link(chula2, tmp_path):
    """Writing twice through a symlink fills its target and keeps the link."""
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real)
    for _ in range(2):
        write_outputs(make_result(chula2), link, animation=False)
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert (real / "trajectory.csv").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


def test_meta_holds_the_limits_and_scales_planned_under(written, chula2):
    """A problem built in code with the default scales: the model's limits, per joint."""
    _, out, _, _ = written
    meta = json.loads((out / "trajectory.json").read_text())["meta"]
    assert meta["scales"] == {"velocity_scale": 1.0, "acceleration_scale": 1.0,
                              "effort_scale": 1.0}
    m = chula2.model
    assert list(meta["limits"]) == list(chula2.joint_names)
    for joint in m.joints:
        assert meta["limits"][joint.name] == {
            "lower": joint.limits.lower, "upper": joint.limits.upper,
            "velocity": joint.limits.velocity, "acceleration": joint.limits.acceleration,
            "effort": joint.limits.effort}


CORE_EXCEPTIONS = {
    # plan() also accepts a scenario path, for notebooks: it loads it lazily
    "planning.py": {"planner.io.scenario"},
    # planner.model.load_model and planner.robot.load_robot, kept for older scripts
    "model.py": {"planner.io.model_file"},
    "robot.py": {"planner.io.model_file"},
    # `python -m planner`: the command line's entry point, not part of the core
    "__main__.py": {"planner.cli"},
}


def test_the_core_does_not_import_the_file_layer():
    """Imports flow one way: planner.io, planner.export, cli, viz and sweeps sit on the
    core."""
    import ast

    package = ROOT / "planner"
    outer = ("planner.io", "planner.export", "planner.cli", "planner.viz", "planner.scenario",
             "planner.report", "planner.sweeps")
    core = [p for p in package.rglob("*.py")
            if p.relative_to(package).parts[0] not in ("io", "export", "cli", "viz", "sweeps")
            and p.name not in ("__init__.py", "scenario.py", "report.py")
            or p.relative_to(package).parts[0] in ("collocation", "retime")]
    assert len(core) > 30
    for path in core:
        rel = str(path.relative_to(package))
        imported = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                imported.add(node.module)
            elif isinstance(node, ast.Import):
                imported.update(a.name for a in node.names)
        wrong = {m for m in imported if m.startswith(outer)} - CORE_EXCEPTIONS.get(rel, set())
        assert not wrong, f"{rel} imports {sorted(wrong)}"
