"""The ``planner`` command: words, output folders, messages, progress line.

Runs go through :func:`planner.cli.main` in this process; the retimed scenario is used
where a real plan is needed, since it solves in well under a second.
"""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

import pytest

from planner.cli import build_parser, main
from planner.progress import Progress, format_line

ROOT = Path(__file__).resolve().parents[1]
RETIME = ROOT / "scenarios" / "retime.yaml"
CHULA2 = ROOT / "models" / "chula2.yaml"
UNREACHABLE = ROOT / "tests" / "bad_inputs" / "scenario_unreachable.yaml"


def test_the_contract_words_are_there():
    words = build_parser()._subparsers._group_actions[0].choices
    assert {"plan", "check", "info"} <= set(words)


def test_plan_writes_the_files_and_says_where(tmp_path, capsys):
    out = tmp_path / "a" / "retime"
    assert main(["plan", str(RETIME), "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    assert {"trajectory.csv", "trajectory.json", "trajectory.npz", "report.png", "report.txt",
            "ipopt.log"} <= set(names)
    assert f"wrote {len(names)} files to {out}/: " + ", ".join(names) in stdout
    assert (out / "report.txt").read_text().strip() in stdout  # the printed summary
    assert sorted(p.name for p in out.parent.iterdir()) == ["retime"]  # no staging left


def test_default_output_folder_is_out_slash_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", str(RETIME), "--no-animation", "--quiet", "--rate", "20"]) == 0
    assert capsys.readouterr().out == ""  # --quiet
    rows = (tmp_path / "out" / "retime" / "trajectory.csv").read_text().splitlines()
    doc = json.loads((tmp_path / "out" / "retime" / "trajectory.json").read_text())
    duration = doc["meta"]["duration"]
    assert doc["meta"]["output_rate"] == 20
    assert len(rows) == 1 + int(duration * 20 - 1e-9) + 1 + 1  # header, 0..k/20 < T, T
    assert not (tmp_path / "out" / "retime" / "animation.html").exists()


def test_failure_keeps_the_earlier_result(tmp_path, capsys):
    out = tmp_path / "same"
    assert main(["plan", str(RETIME), "--out", str(out), "--no-animation", "-q"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["plan", str(UNREACHABLE), "--out", str(out)]) == 3
    assert "planner: no solution: goal: tool_position" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same"]


def test_animation_is_written(tmp_path, capsys):
    out = tmp_path / "anim"
    assert main(["plan", str(RETIME), "--out", str(out), "-q", "--gridpoints", "60"]) == 0
    page = (out / "animation.html").read_text(encoding="utf-8")
    assert page.lstrip().lower().startswith("<!doctype html")


def test_check_tells_models_from_scenarios(capsys):
    assert main(["check", str(CHULA2), str(RETIME)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith(f"ok: {CHULA2}: model 'chula2' with 5 joints (q1 revolute")
    assert lines[1].startswith(f"ok: {RETIME}: scenario 'retime' for robot chula2")


def test_check_refuses_a_load_the_quill_cannot_carry(capsys):
    """The vertical quill's mean force from rest to rest is the weight it carries: no
    solve is needed to tell that 12 N cannot move 18.64 N."""
    weak = ROOT / "tests" / "bad_inputs" / "scenario_weak_limits.yaml"
    assert main(["check", str(weak)]) == 3
    err = capsys.readouterr().err
    assert "needs a mean force of 18.64 N on d3" in err and "effort limit is 12 N" in err


def test_check_warns_when_gravity_beats_a_revolute_limit(tmp_path, capsys):
    """For a revolute joint gravity at the start is a hint, not a sure failure: the arm
    may move where gravity needs less."""
    scenario = tmp_path / "weak.yaml"
    scenario.write_text(f"robot: {ROOT / 'models' / 'puma560.yaml'}\n"
                        "limits: {effort_scale: 0.05}\n"
                        "start: {positions: [0, 0, 0, 0, 0, 0]}\n"
                        "goal: {positions: [0.5, 0, 0, 0, 0, 0]}\n")
    assert main(["check", str(scenario)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and " N m on q2 but its effort limit is " in err


def test_check_rejects_other_yaml(tmp_path, capsys):
    other = tmp_path / "other.yaml"
    other.write_text("just: a mapping\n")
    assert main(["check", str(other)]) == 2
    assert "is neither a robot model" in capsys.readouterr().err


def test_info_prints_the_tables(capsys):
    assert main(["info", str(CHULA2)]) == 0
    text = capsys.readouterr().out
    for name in ("q1", "q2", "d3", "q4", "q5"):
        assert f"\n{name} " in text


def test_debug_shows_the_traceback(capsys):
    bad = ROOT / "tests" / "bad_inputs" / "scenario_nan.yaml"
    assert main(["--debug", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "must be a finite number" in err


def test_option_overrides_are_checked(tmp_path, capsys):
    assert main(["plan", str(RETIME), "--out", str(tmp_path / "x"), "--rate", "0"]) == 2
    assert "--rate: must be greater than zero, got 0" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# -- progress line ----------------------------------------------------------------------

class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


INFO = {"iteration": 12, "objective": 0.6213, "inf_pr": 3.2e-7, "inf_du": 1.5e-9,
        "elapsed": 0.42}


def test_progress_line_on_a_terminal():
    term = FakeTerminal()
    progress = Progress(term, min_interval=0.0)
    assert progress.live
    progress(INFO)
    progress({**INFO, "iteration": 13})
    text = term.getvalue()
    assert text.count("\r") == 2
    assert "iter   12  objective 0.6213  inf_pr 3.20e-07  inf_du 1.50e-09  " in text
    assert text.rstrip().endswith(" s")  # elapsed time, from the progress's own clock
    progress.finish()
    assert term.getvalue().endswith("\r")
    assert progress.summary().startswith("iter   13")


def test_progress_counts_on_through_re_solves():
    term = FakeTerminal()
    progress = Progress(term, min_interval=0.0)
    for it in (0, 1, 2, 0, 1):
        progress({**INFO, "iteration": it})
    assert progress.last["iteration"] == 4
    assert "iter    4" in term.getvalue() and "0.42 s" not in term.getvalue()


def test_progress_is_silent_off_a_terminal_or_when_quiet():
    for stream, quiet in ((io.StringIO(), False), (FakeTerminal(), True)):
        progress = Progress(stream, quiet=quiet, min_interval=0.0)
        progress(INFO)
        progress.finish()
        assert stream.getvalue() == "" and progress.calls == 1


def test_format_line_tolerates_missing_fields():
    assert format_line({"iteration": 3}, 1.0) == "iter    3  1.00 s"
    assert format_line({}) == ""


@pytest.mark.parametrize(("scenario", "option"), [
    (ROOT / "scenarios" / "reference.yaml", ["--gridpoints", "60"]),
    (RETIME, ["--intervals", "20"]),
    (RETIME, ["--scheme", "trapezoidal"]),
])
def test_options_of_another_method_are_errors(scenario, option, tmp_path, capsys):
    assert main(["plan", str(scenario), "--out", str(tmp_path / "x"), *option]) == 2
    err = capsys.readouterr().err.strip()
    other = "retime" if option[0] == "--gridpoints" else "collocation"
    assert err.startswith(f"planner: error: {option[0]}: applies to method {other} only")
    assert len(err.splitlines()) == 1 and list(tmp_path.iterdir()) == []


def test_check_reports_every_file(tmp_path, capsys):
    """A wrong file does not stop the check: every file gets its line, and the status
    is 2 when any file is wrong (3 when the worst is a sure failure)."""
    missing = tmp_path / "missing.yaml"
    bad = ROOT / "tests" / "bad_inputs" / "scenario_unknown_key.yaml"
    heavy = ROOT / "tests" / "bad_inputs" / "scenario_payload_too_heavy.yaml"
    assert main(["check", str(CHULA2), str(bad), str(missing), str(RETIME)]) == 2
    captured = capsys.readouterr()
    assert [line.split(":")[0] for line in captured.out.splitlines()] == ["ok", "ok"]
    errors = captured.err.strip().splitlines()
    assert len(errors) == 2
    assert str(bad) in errors[0] and f"{missing}: file not found" in errors[1]
    assert main(["check", str(CHULA2), str(heavy)]) == 3
    assert main(["check", str(heavy), str(missing)]) == 2


def test_compiling_is_shown_with_its_running_time(chula2, tmp_path, monkeypatch):
    """The kernel compiler tells its listeners when it starts and ends; the progress
    line shows the sentence with a running time until then."""
    import dataclasses

    from planner.collocation.nlp import compiled

    seen = []
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("PLANNER_NO_COMPILE", raising=False)

    def compile_fails(model, scheme, target):
        seen.append("compiler ran")
        raise OSError("no compiler in this test")

    monkeypatch.setattr(compiled, "_compile", compile_fails)
    monkeypatch.setattr(compiled, "COMPILE_LISTENERS", [seen.append])
    model = dataclasses.replace(chula2.model, name="listened")
    path, note = compiled.library(model, "trapezoidal")
    compiled.library.cache.clear()
    assert path is None and "compiling failed" in note
    assert seen == ["compiling the kernels of listened (trapezoidal), once per model",
                    "compiler ran", ""]

    term = FakeTerminal()
    progress = Progress(term, min_interval=0.0)
    progress.note(seen[0])
    for _ in range(1000):  # the line is drawn by a thread: wait for its first drawing
        if term.getvalue():
            break
        time.sleep(0.01)
    progress.note("")
    assert term.getvalue().startswith(f"\r{seen[0]}: 0 s")
    progress.finish()
    assert term.getvalue().endswith("\r")


@pytest.mark.parametrize("written, meant", [
    ("centre: [0.5, 0.3, 0.4], radius: 0.1", "center"),
    ("center: [0.5, 0.3, 0.4], raduis: 0.1", "radius"),
    ("center: [0.5, 0.3, 0.4], radius: 0.1, normall: [0, 0, 1]", "normal"),  # another kind's
])
def test_a_misspelt_obstacle_key_gets_a_did_you_mean(written, meant, tmp_path, capsys):
    path = tmp_path / "obstacle.yaml"
    path.write_text(f"robot: {CHULA2}\n"
                    "start: {positions: [0, 0, 0, 0, 0]}\n"
                    "goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}\n"
                    "obstacles:\n"
                    f"  - {{{written}}}\n")
    wrong = {"center": "centre", "radius": "raduis", "normal": "normall"}[meant]
    column = written.index(wrong) + 6  # 1-based, after '  - {'
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        f"planner: error: {path}:5:{column}: obstacles[0].{wrong}: unknown key for a sphere; "
        f"did you mean '{meant}'? (allowed: center, radius, name)"]
