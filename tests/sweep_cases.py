"""Shared pieces of the sweep tests: a fast base scenario, sweep files, and the
independent reference (each case written out as its own scenario file and planned by
``planner.plan`` in this process)."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ruamel.yaml import YAML

import planner
from planner.sweeps import CaseTask, run_case

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"
GOALS = ([1.5, -1.0, -0.15, 1.0, 0.5], [1.0, -0.5, -0.10, 0.5, 0.2])
# the fast collocation every test case uses (the results are compared with planner.plan
# on the same settings, not with the shipped meshes)
FAST = {"scheme": "trapezoidal", "intervals": 10}
COLUMNS_AFTER = ["success", "status", "duration", "effort_integral", "worst_usage",
                 "solve_time", "message"]


def write_base(folder: Path, **changes) -> Path:
    base = {"robot": str(CHULA2), "objective": "minimum_time",
            "start": {"positions": [0, 0, 0, 0, 0]}, "goal": {"positions": GOALS[0]},
            "collocation": dict(FAST), "output": {"rate": 50}}
    base.update(changes)
    path = folder / "base.yaml"
    _dump(base, path)
    return path


def write_sweep(folder: Path, vary: dict, *, name: str = "grid", mode: str | None = None,
                scenario: str = "base.yaml") -> Path:
    doc = {"scenario": scenario, "vary": vary}
    if mode:
        doc["mode"] = mode
    path = folder / f"{name}.yaml"
    _dump(doc, path)
    return path


def _dump(doc: dict, path: Path) -> None:
    yaml = YAML(typ="safe")
    yaml.default_flow_style = None
    with open(path, "w", encoding="utf-8") as f:
        yaml.dump(doc, f)


def reference(base: Path, values: dict, folder: Path) -> planner.PlanResult:
    """``planner.plan`` of the base scenario with ``values`` (dotted keys) written into a
    new scenario file by hand."""
    doc = YAML(typ="safe").load(base.read_text())
    doc["robot"] = str((base.parent / doc["robot"]).resolve())
    for key, value in values.items():
        node = doc
        *path, last = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[last] = value
    tag = "_".join(json.dumps(v).replace(" ", "").replace("/", "") for v in values.values())
    target = folder / f"case_{abs(hash(tag))}.yaml"
    _dump(doc, target)
    return planner.plan(planner.load_scenario(target))


def crash_on_case_one(task: CaseTask):
    """A worker task that kills its own process on case 1 (a lost worker)."""
    if task.index == 1:
        os._exit(13)
    return run_case(task)


def report_reuse(task: CaseTask):
    """A worker task that plans the case and says, in its row's message, which process
    planned it and whether that process had already built the case's NLP."""
    from planner.collocation import structure_of
    from planner.collocation.nlp.transcription import is_built as cached
    from planner.sweeps.spec import validate_scenario
    from planner.sweeps.worker import model_file

    data = dict(task.data, robot=model_file(task.scenario, task.model_ref, task.model_text))
    built_before = cached(structure_of(validate_scenario(data, Path(task.scenario))))
    outcome = run_case(task)
    outcome.row["message"] = f"pid={os.getpid()} built_before={built_before}"
    return outcome


ALONE = "PLANNER_TEST_ALONE"


def alone_if_threads(request) -> None:
    """For a test that needs a process that can fork: where earlier tests left threads
    running (a Dask cluster's), run it by itself in a fresh interpreter instead, and skip
    it here once it passed there."""
    import subprocess
    import sys

    import pytest

    from planner.export import background

    if background.can_fork():
        return
    if os.environ.get(ALONE):
        pytest.skip("this process cannot fork (threads running)")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                           f"{request.node.path}::{request.node.name}"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600,
                          env={**os.environ, ALONE: "1", "PLANNER_NO_FORK": ""})
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    pytest.skip("passed by itself in a fresh interpreter (threads of earlier tests run here)")
