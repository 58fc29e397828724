"""``planner plan`` output switches and phase timings: ``--no-report``, ``meta.timings``
and the wall-time line of ``report.txt``, and the child process that draws the figure
and the animation (its failure leaves the earlier result untouched)."""

from __future__ import annotations

import json
from pathlib import Path

from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "scenarios" / "reference.yaml"
PHASES = ["load", "build", "solve", "baseline", "write"]
SMALL = ["--intervals", "16", "--rate", "20", "-q"]


def test_no_report_writes_only_the_trajectory_files(tmp_path):
    out = tmp_path / "bare"
    assert main(["plan", str(REFERENCE), "--out", str(out), "--no-report",
                 "--no-animation"] + SMALL) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "ipopt.log", "trajectory.csv", "trajectory.json", "trajectory.npz"]


def test_phase_timings_are_in_meta_and_in_the_report(tmp_path):
    out = tmp_path / "all"
    assert main(["plan", str(REFERENCE), "--out", str(out)] + SMALL) == 0
    names = {p.name for p in out.iterdir()}
    assert {"report.png", "report.txt", "animation.html"} <= names
    assert (out / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "plannerAnimation" in (out / "animation.html").read_text()
    meta = json.loads((out / "trajectory.json").read_text())["meta"]
    timings = meta["timings"]
    assert list(timings) == PHASES
    assert all(isinstance(timings[k], float) and timings[k] >= 0 for k in PHASES)
    assert meta["baseline"]["time"] == timings["baseline"]
    assert timings["solve"] == meta["solver"]["solve_time"]
    line = next(ln for ln in (out / "report.txt").read_text().splitlines()
                if ln.strip().startswith("wall time:"))
    assert all(f"{k} " in line for k in PHASES)


def test_a_failed_drawing_keeps_the_earlier_result(tmp_path, monkeypatch, capsys):
    out = tmp_path / "keep"
    assert main(["plan", str(REFERENCE), "--out", str(out), "--no-animation"] + SMALL) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):  # runs in the drawing child, which inherits the patch
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("planner.report.write_figure", broken)
    assert main(["plan", str(REFERENCE), "--out", str(out)] + SMALL) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep"]
