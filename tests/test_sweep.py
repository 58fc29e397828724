"""Sweeps on local worker processes: the file, the table, agreement with
``planner.plan``, failures and lost workers as rows, resuming, the CLI.

Every case uses a trapezoidal mesh of 10 intervals; results are checked against
``planner.plan`` of the same case written out as its own scenario file (an independent
path through the reader and the solver in this process).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import json
import multiprocessing
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from sweep_cases import (
    CHULA2,
    COLUMNS_AFTER,
    GOALS,
    ROOT,
    crash_on_case_one,
    reference,
    report_reuse,
    write_base,
    write_sweep,
)

import planner
from planner.cli import main
from planner.errors import InputError
from planner.sweeps import CaseTask, Counts, SweepInterrupted, read_sweep, run_case
from planner.sweeps.figure import picture_kind
from planner.sweeps.progress import SweepProgress, format_bar
from planner.sweeps.table import read_table


@pytest.fixture(scope="module")
def pool():
    """Two worker processes shared by the tests of this file (their NLPs stay built)."""
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        yield ex


def _rows(path: Path) -> tuple[list[str], list[dict]]:
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        return header, [dict(zip(header, r, strict=True)) for r in reader]


# -- the file ------------------------------------------------------------------------

def test_cases_are_in_product_order_with_the_last_key_fastest(tmp_path):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"goal.positions": list(GOALS),
                                  "payload.mass": [0.0, 0.5, 1.0]})
    sw = read_sweep(path)
    cases = sw.cases()
    assert [c.index for c in cases] == list(range(6))
    expected = [(g, m) for g in GOALS for m in (0.0, 0.5, 1.0)]
    assert [(c.values["goal.positions"], c.values["payload.mass"]) for c in cases] == \
        [(list(g), m) for g, m in expected]
    # the values are written into the base scenario's mapping, creating 'payload'
    assert cases[4].data["payload"]["mass"] == 0.5
    assert list(cases[4].data["goal"]["positions"]) == GOALS[1]
    assert cases[4].data["collocation"]["intervals"] == 10  # the rest is the base's
    assert cases[4].value_texts() == ["[1.0,-0.5,-0.1,0.5,0.2]", "0.5"]


def test_zip_pairs_the_values(tmp_path):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"goal.positions": list(GOALS),
                                  "limits.effort_scale": [1.0, 0.8]}, mode="zip")
    cases = read_sweep(path).cases()
    assert [(c.values["goal.positions"], c.values["limits.effort_scale"]) for c in cases] \
        == [(GOALS[0], 1.0), (GOALS[1], 0.8)]


def test_a_sweep_that_names_itself_or_another_sweep_is_told_so(tmp_path, capsys):
    """A sweep file is not a scenario: naming itself (or another sweep file) as the base
    is said in those words by planner sweep and planner check, not as an unknown key."""
    write_base(tmp_path)
    selfish = write_sweep(tmp_path, {"payload.mass": [0.0, 0.5]}, name="selfish",
                          scenario="selfish.yaml")
    chained = write_sweep(tmp_path, {"payload.mass": [0.0]}, name="chained",
                          scenario="selfish.yaml")
    told = {selfish: "scenario: names this sweep file itself; a sweep file is not a scenario",
            chained: "scenario: 'selfish.yaml' is a sweep file, not a scenario"}
    for path, what in told.items():
        for argv in (["sweep", str(path), "--out", str(tmp_path / "out")],
                     ["check", str(path)]):
            assert main(argv) == 2
            lines = capsys.readouterr().err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"planner: error: {path}:1:"), lines
            assert what in lines[0] and "unknown key" not in lines[0], lines[0]
            assert "name the base scenario file" in lines[0]
    assert not (tmp_path / "out").exists()
    good = write_sweep(tmp_path, {"payload.mass": [0.0, 0.5]})
    assert main(["check", str(good)]) == 0
    assert capsys.readouterr().out.strip() == (
        f"ok: {good}: sweep 'grid' of the scenario {tmp_path / 'base.yaml'}: 2 cases "
        "(product of payload.mass)")


@pytest.mark.parametrize("vary, mode, expect", [
    ({"payload.mass": [0.0, 1.0], "limits.effort_scale": [1.0]}, "zip", "mode: mode zip"),
    ({"payload.mass": []}, None, "vary.payload.mass: must list at least one value"),
    ({"payload..mass": [1.0]}, None, "is not a dotted scenario key"),
    ({"payload.mass": 1.0}, None, "vary.payload.mass: must be a list"),
])
def test_wrong_sweep_files_name_the_file_line_and_key(tmp_path, vary, mode, expect):
    write_base(tmp_path)
    path = write_sweep(tmp_path, vary, mode=mode)
    with pytest.raises(InputError) as err:
        read_sweep(path)
    assert str(path) in err.value.message and expect in err.value.message
    assert err.value.line is not None


def test_a_wrong_case_is_reported_before_anything_runs(tmp_path, capsys):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"goal.positions": list(GOALS),
                                  "payload.mass": [0.0, -1.0]})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    # the sweep file, the line of the bad value, the case and the key
    assert f"{path}:" in err and "vary.payload.mass" in err
    assert "case 1 (payload.mass = -1.0)" in err and "must not be negative" in err
    assert "Traceback" not in err and not (out / "results.csv").exists()


def test_a_key_through_a_value_is_reported(tmp_path, capsys):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"objective.time": [1.0]})
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "vary.objective.time" in err and "not a mapping" in err


def test_an_error_of_the_base_scenario_names_it(tmp_path, capsys):
    write_base(tmp_path, collocation={"scheme": "trapezoid", "intervals": 10})
    path = write_sweep(tmp_path, {"payload.mass": [0.0]})
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "base.yaml" in err and "collocation.scheme" in err and "case 0" in err


def test_a_wrong_option_for_every_case_is_reported(tmp_path, capsys):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"payload.mass": [0.0]})
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--intervals", "1"]) == 2
    err = capsys.readouterr().err
    assert "collocation.intervals: must be an integer from 2" in err
    assert "(set for every case)" in err


# -- running -------------------------------------------------------------------------

def test_results_equal_those_of_plan(tmp_path, pool):
    base = write_base(tmp_path)
    vary = {"goal.positions": list(GOALS), "limits.effort_scale": [1.0, 0.7]}
    path = write_sweep(tmp_path, vary)
    result = planner.sweep(path, tmp_path / "out", executor=pool)
    header, rows = _rows(result.table)
    assert header == ["case", "goal.positions", "limits.effort_scale", *COLUMNS_AFTER]
    assert [r["case"] for r in rows] == ["0", "1", "2", "3"]
    combos = [(g, s) for g in GOALS for s in (1.0, 0.7)]
    for row, (goal, scale) in zip(rows, combos, strict=True):
        assert json.loads(row["goal.positions"]) == goal
        assert json.loads(row["limits.effort_scale"]) == scale
        ref = reference(base, {"goal.positions": goal, "limits.effort_scale": scale},
                        tmp_path)
        assert row["success"] == ("true" if ref.success else "false")
        assert row["status"] == str(ref.status)
        assert ref.success
        assert float(row["duration"]) == pytest.approx(ref.duration, rel=1e-7)
        model_effort = [j.limits.effort for j in ref.problem.robot.model.joints]
        assert float(row["effort_integral"]) == pytest.approx(
            ref.trajectory.effort_integral(model_effort), rel=1e-6)
        assert float(row["worst_usage"]) == pytest.approx(ref.limit_usage.worst, abs=1e-6)
        assert float(row["solve_time"]) > 0
    # a lower effort limit cannot make the minimum time shorter
    d = {(r["goal.positions"], r["limits.effort_scale"]): float(r["duration"]) for r in rows}
    for g in GOALS:
        gj = json.dumps(g, separators=(",", ":"))
        assert d[(gj, "0.7")] >= d[(gj, "1.0")] * (1 - 1e-6)
    png = (tmp_path / "out" / "sweep.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_failing_case_is_a_row_and_the_sweep_still_ends_well(tmp_path, pool):
    write_base(tmp_path)
    # 0.45 m out of reach: fails; the others plan
    vary = {"goal": [{"positions": GOALS[1]}, {"tool_position": [2.0, 0.0, 0.3]},
                     {"positions": GOALS[0]}]}
    path = write_sweep(tmp_path, vary)
    result = planner.sweep(path, tmp_path / "out", executor=pool)
    _, rows = _rows(result.table)
    assert [r["success"] for r in rows] == ["true", "false", "true"]
    assert rows[1]["status"] == "unreachable" and "out of reach" in rows[1]["message"]
    assert rows[1]["duration"] == "" and rows[1]["worst_usage"] == ""
    assert result.failed == 1


def test_a_lost_worker_is_that_cases_row(tmp_path):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0, 0.9, 0.8]})
    result = planner.sweep(path, tmp_path / "out", workers=2, task=crash_on_case_one,
                           figure=False)
    _, rows = _rows(result.table)
    assert [(r["success"], r["status"]) for r in rows] == [
        ("true", "solved"), ("false", "worker_lost"), ("true", "solved")]
    assert "died" in rows[1]["message"]


def test_a_worker_lives_for_the_sweep_and_reuses_its_nlp(tmp_path, pool):
    # a mesh no other test uses: a structure no worker has built yet
    write_base(tmp_path, collocation={"scheme": "trapezoidal", "intervals": 11})
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0, 0.9, 0.8, 0.7]})
    result = planner.sweep(path, tmp_path / "out", executor=pool, task=report_reuse,
                           figure=False)
    rows = {int(r["case"]): r for r in _rows(result.table)[1]}
    assert all(r["success"] == "true" for r in rows.values())
    by_process: dict[str, list[str]] = {}
    for i in result.ran:  # a process plans its cases one after the other, in this order
        pid, built = rows[i]["message"].split()
        by_process.setdefault(pid, []).append(built)
    assert len(by_process) <= 2 and max(len(v) for v in by_process.values()) >= 2
    # each process built the NLP for its first case and reused it for its next ones
    for built in by_process.values():
        assert built == ["built_before=False"] + ["built_before=True"] * (len(built) - 1)


def test_an_interrupted_sweep_resumes_with_the_missing_cases_only(tmp_path, pool):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"goal.positions": list(GOALS),
                                  "limits.velocity_scale": [1.0, 0.9, 0.8]})
    out = tmp_path / "out"

    def stop_after_two(c: Counts) -> None:
        if c.done >= 2:
            raise KeyboardInterrupt  # as Ctrl-C would, in the middle of the sweep

    with pytest.raises(SweepInterrupted) as stop:
        planner.sweep(path, out, executor=pool, in_flight=1, progress=stop_after_two)
    assert stop.value.counts.done == 2
    header, first = read_table(out / "results.csv")
    assert len(first) == 2  # a complete table of what was finished
    done = {r["case"] for r in first}

    result = planner.sweep(path, out, executor=pool)
    assert sorted(result.ran) == sorted(set(range(6)) - done)
    assert result.resumed == 2
    _, rows = read_table(out / "results.csv")
    assert [r["case"] for r in rows] == list(range(6))
    kept = {r["case"]: r for r in rows}
    for r in first:
        assert kept[r["case"]] == r  # rows of the first run are kept as they were

    again = planner.sweep(path, out, executor=pool)
    assert again.ran == [] and again.resumed == 6


def test_a_sweep_of_duration_has_a_column_of_its_own_and_resumes(tmp_path, pool):
    """``duration`` is a scenario key and a result column: the varied key's column is
    ``vary.duration`` (its name in the sweep file), the result keeps ``duration``; an
    interrupted sweep of it resumes from its table through ``planner sweep``."""
    write_base(tmp_path, objective="minimum_torque", duration=1.5)
    path = write_sweep(tmp_path, {"duration": [1.2, 1.5, 1.8]})
    out = tmp_path / "out"

    def stop_after_one(c: Counts) -> None:
        if c.done >= 1:
            raise KeyboardInterrupt  # as Ctrl-C would, in the middle of the sweep

    with pytest.raises(SweepInterrupted):
        planner.sweep(path, out, executor=pool, in_flight=1, progress=stop_after_one)
    header, first = _rows(out / "results.csv")
    assert header == ["case", "vary.duration", *COLUMNS_AFTER]
    assert len(first) == 1

    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-m", "planner.cli", "sweep", str(path), "--out",
                          str(out), "--workers", "1"], capture_output=True, text=True,
                         timeout=600, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "3 of 3 cases" in run.stdout and "1 from an earlier run" in run.stdout, run.stdout
    header, rows = _rows(out / "results.csv")
    assert header == ["case", "vary.duration", *COLUMNS_AFTER]
    assert rows[0] == first[0]  # kept as it was
    assert [r["vary.duration"] for r in rows] == ["1.2", "1.5", "1.8"]
    for r in rows:
        assert r["success"] == "true", r["message"]
        assert float(r["duration"]) == pytest.approx(float(r["vary.duration"]), abs=1e-9)
    _, parsed = read_table(out / "results.csv")  # the reader of the table's own columns
    assert [r["duration"] for r in parsed] == pytest.approx([1.2, 1.5, 1.8], abs=1e-9)
    assert (out / "sweep.png").is_file()


def test_a_folder_of_another_sweep_is_refused(tmp_path, pool):
    base = write_base(tmp_path)
    path = write_sweep(tmp_path, {"payload.mass": [0.0]})
    planner.sweep(path, tmp_path / "out", executor=pool, figure=False)
    base.write_text(base.read_text().replace("rate: 50", "rate: 40"))
    with pytest.raises(InputError, match="another sweep"):
        planner.sweep(path, tmp_path / "out", executor=pool)


def test_keep_writes_each_cases_files(tmp_path, pool):
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.effort_scale": [1.0, 0.8]})
    out = tmp_path / "out"
    planner.sweep(path, out, executor=pool, keep=True, figure=False)
    _, rows = _rows(out / "results.csv")
    for row in rows:
        folder = out / "cases" / row["case"]
        with open(folder / "trajectory.csv", newline="") as f:
            samples = list(csv.reader(f))
        assert samples[0][:2] == ["t", "pos_q1"]
        assert float(samples[-1][0]) == pytest.approx(float(row["duration"]), rel=1e-9)
        doc = json.loads((folder / "trajectory.json").read_text())
        assert doc["meta"]["duration"] == pytest.approx(float(row["duration"]), rel=1e-12)


def test_a_worker_needs_only_the_data_it_is_sent(tmp_path):
    """The case names a scenario file and a model that do not exist where it runs: the
    worker rebuilds the model from the text it received."""
    doc = {"robot": "../models/elsewhere.yaml", "start": {"positions": [0, 0, 0, 0, 0]},
           "goal": {"positions": GOALS[0]}, "collocation": {"scheme": "trapezoidal",
                                                            "intervals": 10}}
    task = CaseTask(index=7, data=doc, scenario="/nonexistent/sweep/base.yaml",
                    model_ref="../models/elsewhere.yaml", model_text=CHULA2.read_bytes())
    outcome = run_case(pickle.loads(pickle.dumps(task)))
    ref = reference(write_base(tmp_path), {}, tmp_path)
    assert outcome.index == 7 and outcome.row["success"], outcome.row["message"]
    assert outcome.row["duration"] == pytest.approx(ref.duration, rel=1e-7)


def test_the_cli_stops_cleanly_on_ctrl_c_and_resumes(tmp_path, pool):
    write_base(tmp_path)
    # each mass is another model, whose NLP is built anew: slow enough to be stopped
    path = write_sweep(tmp_path, {"payload.mass": [0.0, 0.1, 0.2, 0.3]})
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "planner.cli", "sweep", str(path), "--out", str(out),
           "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    table = out / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if table.exists() and len(table.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "run the same command again" in stderr
    assert "Traceback" not in stderr
    _, rows = read_table(table)
    assert 1 <= len(rows) < 4
    # the rest, in this process (the same as running the command again)
    result = planner.sweep(path, out, executor=pool, figure=False)
    assert result.resumed == len(rows)
    assert sorted(result.ran) == sorted(set(range(4)) - {r["case"] for r in rows})
    _, final = read_table(table)
    assert [r["case"] for r in final] == list(range(4)) and all(r["success"] for r in final)


# -- pieces --------------------------------------------------------------------------

@pytest.fixture
def listeners():
    """Two servers on free local ports that are not Dask schedulers: an HTTP server (each
    in a thread of this process) and a raw TCP socket that accepts and never answers."""
    import http.server
    import socket
    import threading

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                            http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    mute = socket.socket()
    mute.bind(("127.0.0.1", 0))
    mute.listen(8)
    accepted = []

    def accept():
        with contextlib.suppress(OSError):
            while True:
                accepted.append(mute.accept()[0])

    threading.Thread(target=accept, daemon=True).start()
    yield {"http": f"tcp://127.0.0.1:{httpd.server_port}",
           "mute": f"tcp://127.0.0.1:{mute.getsockname()[1]}"}
    httpd.shutdown()
    httpd.server_close()
    mute.close()
    for conn in accepted:
        conn.close()


@pytest.mark.parametrize("given", ["malformed", "ipv6 unclosed", "http", "mute"])
def test_a_scheduler_address_that_is_no_scheduler_is_an_input_error(given, tmp_path,
                                                                    listeners):
    """--scheduler: a malformed address, an HTTP server, a listener that never answers:
    exit 2 within the 10 s the message names (plus the start), one line that names the
    flag and what is allowed; no traceback, no internal error."""
    write_base(tmp_path)
    path = write_sweep(tmp_path, {"payload.mass": [0.0]})
    address = {"malformed": "tcp://127.0.0.1:port", "ipv6 unclosed": "http://[::1",
               **listeners}[given]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    started = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "planner.cli", "sweep", str(path), "--out",
                          str(tmp_path / "out"), "--scheduler", address],
                         capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    elapsed = time.monotonic() - started
    assert run.returncode == 2, run.stderr
    assert elapsed < 30, f"{elapsed:.1f} s"
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("planner: error: --scheduler: "), lines
    assert "tcp://HOST:PORT" in lines[0]
    if given in ("http", "mute"):
        assert "within 10 s" in lines[0] and address in lines[0]
    else:
        assert f"got '{address}'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_the_progress_bar_counts():
    c = Counts(total=10, done=4, failed=1, resumed=2, elapsed=4.0)
    assert c.rate == pytest.approx(0.5) and c.left == pytest.approx(12.0)
    line = format_bar(c, width=10)
    assert line.startswith("sweep [####......]") and "4/10 cases" in line
    assert "1 failed" in line and "0.5 cases/s" in line and "12 s left" in line
    import io

    stream = io.StringIO()
    bar = SweepProgress(stream, live=True, min_interval=0)
    bar(c)
    bar.finish()
    assert stream.getvalue().startswith("\rsweep [") and stream.getvalue().endswith("\r")
    quiet = io.StringIO()
    SweepProgress(quiet)(c)  # not a terminal: nothing drawn
    assert quiet.getvalue() == ""


def test_the_picture_suits_the_sweep(tmp_path):
    write_base(tmp_path)
    kinds = {}
    for name, vary, mode in [
        ("line", {"payload.mass": [0.0, 1.0]}, None),
        ("map", {"goal.tool_position": [[0.3, 0.1, 0.12], [0.3, 0.2, 0.12]]}, None),
        ("heat", {"goal.positions": list(GOALS), "payload.mass": [0.0, 1.0]}, None),
        ("cases", {"goal.positions": list(GOALS), "payload.mass": [0.0, 1.0]}, "zip"),
    ]:
        kinds[name] = picture_kind(read_sweep(write_sweep(tmp_path, vary, name=name,
                                                          mode=mode)))
    assert kinds == {k: k for k in kinds}


def test_shipped_sweeps_read_and_validate():
    """Every shipped sweep reads; its first and last cases and every seventh validate
    (the full runs are in the notebook and the benchmark)."""
    from planner.sweeps import validate_cases

    paths = sorted((ROOT / "scenarios" / "sweeps").glob("*.yaml"))
    assert len(paths) >= 2
    for path in paths:
        sw = read_sweep(path)
        cases = sw.cases()
        assert len(cases) == sw.size > 1
        chosen = sorted({0, len(cases) - 1, *range(0, len(cases), 7)})
        problems = validate_cases(sw, [cases[i] for i in chosen])
        assert len(problems) == len(chosen)


def test_the_shipped_payload_sweep_on_a_subset(tmp_path, pool):
    path = ROOT / "scenarios" / "sweeps" / "payload_sweep.yaml"
    result = planner.sweep(path, tmp_path, executor=pool, cases=[0, 3],
                           overrides={"collocation.intervals": 20})
    rows = {r["case"]: r for r in result.rows}
    assert sorted(rows) == [0, 3] and all(r["success"] for r in rows.values())
    # carrying 1.5 kg is slower than carrying nothing
    assert rows[3]["duration"] > rows[0]["duration"]
    assert np.isfinite([r["effort_integral"] for r in rows.values()]).all()
    assert os.path.exists(result.figure)
