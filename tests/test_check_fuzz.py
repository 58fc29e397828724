"""Seeded random scenarios, valid and not, through ``planner check``: every outcome is a
known exit status; a failure is one line naming its file, with no traceback."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from ruamel.yaml import YAML
from test_cli import ROOT

from planner.cli import main

BASE = {
    "robot": str(ROOT / "models" / "chula2.yaml"),
    "start": {"positions": [0, 0, 0, 0, 0]},
    "goal": {"positions": [1.5, -1.0, -0.15, 1.0, 0.5]},
    "limits": {"velocity_scale": 1.0, "effort_scale": 1.0},
    "collocation": {"intervals": 20},
    "payload": {"mass": 0.0},
}
# (dotted key, a generator of a value that may be right or wrong)
KEYS = [
    ("start.positions", lambda r: r.uniform(-3, 3, 5).round(9).tolist()),
    ("start.velocities", lambda r: r.uniform(-4, 4, 5).round(3).tolist()),
    ("goal.positions", lambda r: r.uniform(-3, 3, int(r.integers(4, 7))).round(9).tolist()),
    ("goal.velocities", lambda r: r.uniform(-1, 1, 5).round(3).tolist()),
    ("limits.velocity_scale", lambda r: float(10.0 ** r.uniform(-10, 0.1))),
    ("limits.effort_scale", lambda r: float(r.choice([1.0000001, 0.3, 0.05, 0.0, -1.0]))),
    ("collocation.intervals", lambda r: [1, 2, 20, 2001, 2.5, "x"][int(r.integers(6))]),
    ("payload.mass", lambda r: float(r.choice([0.0, 2.0, 12.0, 1e5, -1.0]))),
    ("duration", lambda r: float(r.choice([0.0001, 0.2, 1.0, 5000.0]))),
    ("objective", lambda r: str(r.choice(["minimum_time", "minimum_torque", "fastest"]))),
]


def scenario(seed: int) -> dict:
    rng = np.random.default_rng(seed)
    data = copy.deepcopy(BASE)
    for k in rng.choice(len(KEYS), size=int(rng.integers(1, 4)), replace=False):
        key, make = KEYS[int(k)]
        *path, last = key.split(".")
        node = data
        for part in path:
            node = node[part]
        node[last] = make(rng)
    return data


@pytest.mark.parametrize("seed", range(40))
def test_random_scenarios_check_cleanly(seed, tmp_path, capsys):
    path = tmp_path / f"case{seed}.yaml"
    with open(path, "w") as fh:
        YAML(typ="safe").dump(scenario(seed), fh)
    status = main(["check", str(path)])
    captured = capsys.readouterr()
    assert status in (0, 2, 3), captured.err
    assert "Traceback" not in captured.err + captured.out
    if status == 0:
        assert captured.out.startswith(f"ok: {path}")
    else:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and str(path) in lines[0], captured.err
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # nothing written
