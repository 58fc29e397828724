"""IPOPT's OpenBLAS runs one thread unless the user chose a number
(:mod:`planner.threads`), read back from the library itself in fresh processes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# plans the reference scenario at 10 intervals, then asks CasADi's OpenBLAS how many
# threads it runs
SCRIPT = r"""
import ctypes, json, sys
from pathlib import Path
import casadi
import planner
from planner.scenario import with_options
lib = Path(casadi.__file__).with_name("libcasadi-tp-openblas.so.0")
problem = with_options(planner.load_scenario(sys.argv[1]), intervals=10)
result = planner.plan(problem)
threads = ctypes.CDLL(str(lib)).openblas_get_num_threads()
print(json.dumps({"success": result.success, "threads": threads}))
"""


def _run(env_threads: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if env_threads is not None:
        env["OPENBLAS_NUM_THREADS"] = env_threads
    scenario = str(ROOT / "scenarios" / "reference.yaml")
    proc = subprocess.run([sys.executable, "-c", SCRIPT, scenario], capture_output=True,
                          text=True, env=env, timeout=600, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _bundled() -> bool:
    import casadi

    return Path(casadi.__file__).with_name("libcasadi-tp-openblas.so.0").exists()


@pytest.mark.skipif(not _bundled(), reason="this CasADi has no bundled OpenBLAS")
def test_a_plan_runs_one_blas_thread_by_default():
    out = _run(None)
    assert out["success"]
    assert out["threads"] == 1


@pytest.mark.skipif(not _bundled(), reason="this CasADi has no bundled OpenBLAS")
def test_the_users_thread_count_is_kept():
    out = _run("2")
    assert out["success"]
    assert out["threads"] == 2
