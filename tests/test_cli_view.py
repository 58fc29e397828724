"""``planner view``: an exported trajectory.json back to an animation; wrong input exits 2."""

from __future__ import annotations

import base64
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
import umsgpack

from planner.cli import main
from planner.io.trajectory_files import trajectory_document
from planner.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]


def export(tmp_path: Path, robot, *, meta_extra=None, float_times=False, order=None) -> Path:
    """A trajectory.json as ``planner plan`` writes it, in tmp_path/run/."""
    q0, q1 = np.zeros(robot.n), 0.3 * robot.model.upper()
    traj = Trajectory.from_quintic(robot, [0.0, 1.5], [q0, q1], np.zeros((2, robot.n)),
                                   np.zeros((2, robot.n)))
    folder = tmp_path / "run"
    folder.mkdir(exist_ok=True)
    meta = {"robot": {"name": robot.name,
                      "file": os.path.relpath(robot.model.source, folder),
                      "sha256": robot.model.file_hash}, "name": "exported"}
    meta.update(meta_extra or {})
    doc = trajectory_document(traj.sample_uniform(100), robot.joint_names, meta)
    if float_times:
        for p in doc["points"]:
            p["time_from_start"] = p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"][
                "nanosec"]
    if order is not None:
        doc["joint_names"] = [doc["joint_names"][k] for k in order]
        for p in doc["points"]:
            for field in ("positions", "velocities", "accelerations", "effort"):
                p[field] = [p[field][k] for k in order]
    path = folder / "trajectory.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def page_commands(html: Path) -> list[dict]:
    data = re.search(r'<script id="planner-data" type="application/json">(.*?)</script>',
                     html.read_text(encoding="utf-8"), re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(data)["commands"]]


def first_tool_key(commands: list[dict]) -> np.ndarray:
    anim = next(c for c in commands if c["type"] == "set_animation")
    last = anim["animations"][-1]["clip"]["tracks"][0]
    return np.frombuffer(last["values"].data, "<f4")[:3]


@pytest.mark.parametrize("float_times", [False, True])
def test_view_rebuilds_the_robot_and_writes_the_page_beside_the_json(tmp_path, chula2,
                                                                     float_times, capsys):
    path = export(tmp_path, chula2, float_times=float_times)
    assert main(["view", str(path)]) == 0
    html = path.parent / "animation.html"
    assert "wrote" in capsys.readouterr().out
    commands = page_commands(html)
    start = json.loads(path.read_text())["points"][0]["positions"]
    assert np.allclose(first_tool_key(commands), chula2.frames(start)[-1][:3, 3], atol=1e-6)


def test_view_puts_columns_in_the_model_order(tmp_path, chula2):
    order = [4, 2, 0, 3, 1]
    path = export(tmp_path, chula2, order=order)
    out = tmp_path / "elsewhere" / "anim.html"
    assert main(["view", str(path), "--out", str(out)]) == 0
    doc = json.loads(path.read_text())
    start = np.empty(chula2.n)
    start[order] = doc["points"][0]["positions"]
    assert np.allclose(first_tool_key(page_commands(out)), chula2.frames(start)[-1][:3, 3],
                       atol=1e-6)


def test_view_draws_the_scenario_named_in_meta(tmp_path, chula2):
    scenario = ROOT / "scenarios" / "reference.yaml"
    path = export(tmp_path, chula2, meta_extra={
        "scenario": os.path.relpath(scenario, tmp_path / "run"),
        "obstacles": [{"center": [0.3, 0.1, 0.2], "radius": 0.05}]})
    assert main(["view", str(path)]) == 0
    paths = {c["path"] for c in page_commands(path.parent / "animation.html")}
    assert "/meshcat/problem/goal/point" in paths


def test_view_draws_meta_obstacles_without_a_scenario(tmp_path, chula2):
    path = export(tmp_path, chula2, meta_extra={
        "obstacles": [{"center": [0.3, 0.1, 0.2], "radius": 0.05}]})
    assert main(["view", str(path)]) == 0
    paths = {c["path"] for c in page_commands(path.parent / "animation.html")}
    assert "/meshcat/problem/obstacle_1" in paths


def test_model_option_overrides_meta(tmp_path, chula2, robots, capsys):
    path = export(tmp_path, chula2, meta_extra={"robot": {"file": "missing.yaml",
                                                          "sha256": chula2.model.file_hash}})
    assert main(["view", str(path)]) == 2
    assert "missing.yaml" in capsys.readouterr().err
    assert main(["view", str(path), "--model", chula2.model.source]) == 0
    assert "sha256" not in capsys.readouterr().err
    edit(path, lambda d: d["meta"]["robot"].__setitem__("sha256", "0" * 64))
    assert main(["view", str(path), "--model", chula2.model.source]) == 0
    assert "sha256 differs" in capsys.readouterr().err
    assert main(["view", str(path), "--model", robots["puma560"].model.source]) == 2
    assert "do not match" in capsys.readouterr().err


def edit(path: Path, change) -> Path:
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("case, needle", [
    ("missing", "file not found"),
    ("not_json", "is not valid JSON"),
    ("no_points", "points"),
    ("no_robot", "--model"),
    ("renamed_joint", "do not match"),
    ("short_row", "positions"),
    ("time_backwards", "must increase"),
    ("huge_integer", "malformed point"),
    ("obstacles_not_a_list", None),
])
def test_wrong_input_is_exit_status_2_with_a_message(tmp_path, chula2, capsys, case, needle):
    path = export(tmp_path, chula2)
    if case == "missing":
        path = tmp_path / "nowhere.json"
    elif case == "not_json":
        path.write_text('{"joint_names": [')
    elif case == "no_points":
        edit(path, lambda d: d.pop("points"))
    elif case == "no_robot":
        edit(path, lambda d: d["meta"].pop("robot"))
    elif case == "renamed_joint":
        edit(path, lambda d: d["joint_names"].__setitem__(0, "z1"))
    elif case == "short_row":
        edit(path, lambda d: d["points"][3]["positions"].pop())
    elif case == "time_backwards":
        edit(path, lambda d: d["points"][5].__setitem__("time_from_start", {"sec": 0,
                                                                             "nanosec": 0}))
    elif case == "huge_integer":
        edit(path, lambda d: d["points"][2]["positions"].__setitem__(0, 10**400))
    elif case == "obstacles_not_a_list":  # drawn from meta when no scenario loads
        edit(path, lambda d: d["meta"].update(scenario="", obstacles=5))
        assert main(["view", str(path)]) == 0
        return
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planner: error:") and needle in err and "Traceback" not in err
    assert not (path.parent / "animation.html").exists()


@pytest.mark.parametrize("fps", ["0", "-5", "nan"])
def test_a_frame_rate_that_is_not_positive_is_exit_status_2(tmp_path, chula2, capsys, fps):
    path = export(tmp_path, chula2)
    assert main(["view", str(path), "--fps", fps]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [
        f"planner: error: --fps: must be a positive number of frames per second, got {fps}"]
    assert not (path.parent / "animation.html").exists()


def test_view_will_not_overwrite_its_input(tmp_path, chula2, capsys):
    path = export(tmp_path, chula2)
    before = path.read_bytes()
    assert main(["view", str(path), "--out", str(path)]) == 2
    assert "overwrite" in capsys.readouterr().err
    assert path.read_bytes() == before


def test_a_frame_count_beyond_the_cap_is_exit_status_2(tmp_path, chula2, capsys):
    path = export(tmp_path, chula2)
    assert main(["view", str(path), "--fps", "1e9"]) == 2
    assert "frames" in capsys.readouterr().err
    assert not (path.parent / "animation.html").exists()
