"""What a command imports: ``import planner`` and ``planner check`` leave out the heavy
optional modules, and toppra comes without matplotlib.pyplot.

Each check runs in a fresh interpreter, since this test session has imported them all.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("scipy.interpolate", "scipy.integrate", "matplotlib", "toppra", "meshcat")


def imported_after(code: str) -> list[str]:
    """The heavy modules in ``sys.modules`` after running ``code`` in a new interpreter."""
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_planner_imports_none_of_the_heavy_modules():
    assert imported_after("import planner") == []


def test_check_imports_none_of_the_heavy_modules():
    code = ("from planner.cli import main\n"
            "assert main(['check', 'scenarios/reference.yaml', 'models/chula2.yaml', '-q']) == 0")
    assert imported_after(code) == []


def test_the_probe_sees_an_import():  # the check above can fail
    assert imported_after("import scipy.interpolate") == ["scipy.interpolate"]


def test_retime_imports_toppra_without_pyplot_and_pyplot_still_works():
    code = ("import sys\n"
            "import planner.retime\n"
            "assert 'toppra' in sys.modules\n"
            "assert 'matplotlib.pyplot' not in sys.modules\n"
            "assert 'matplotlib' not in sys.modules\n"
            "import matplotlib\n"
            "matplotlib.use('Agg')\n"
            "import matplotlib.pyplot as plt\n"
            "import toppra.algorithm.algorithm as alg\n"
            "assert type(plt).__name__ == 'module' and hasattr(plt, 'subplots')\n"
            "assert alg.plt.subplots is plt.subplots  # toppra's stand-in forwards\n")
    assert "toppra" in imported_after(code)
