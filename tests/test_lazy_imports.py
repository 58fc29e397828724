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


def modules_after(code: str, names: tuple[str, ...]) -> list[str]:
    """Which of ``names`` are in ``sys.modules`` after running ``code`` in a new
    interpreter."""
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted(m for m in {names!r} if m in sys.modules)))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_planner_leaves_out_the_sweeps_and_they_still_resolve():
    code = ("import planner\n"
            "assert 'planner.sweeps' not in __import__('sys').modules\n"
            "from planner.sweeps import sweep, read_sweep, SweepResult\n"
            "assert planner.sweep is sweep and planner.read_sweep is read_sweep\n"
            "assert planner.SweepResult is SweepResult\n"
            "assert {'sweep', 'read_sweep', 'SweepResult'} <= set(dir(planner))\n")
    assert modules_after(code, ("planner.sweeps",)) == ["planner.sweeps"]
    assert modules_after("import planner", ("planner.sweeps", "multiprocessing")) == []


def test_plan_imports_only_its_own_command_and_no_scipy(tmp_path):
    """A plan needs no scipy: its piecewise polynomials and the verification's integrator
    are numpy's, and the TOPPRA baseline (toppra and scipy) is computed in a forked
    child; the file still has the baseline."""
    code = ("from planner.cli import main\n"
            f"assert main(['plan', 'scenarios/reference.yaml', '--out', {str(tmp_path)!r}, "
            "'-q', '--no-report', '--no-animation']) == 0\n")
    others = ("planner.cli.sweep", "planner.cli.view", "planner.cli.check", "planner.sweeps",
              "numpy.testing", "numpy.f2py", "matplotlib", "meshcat", "scipy",
              "scipy.interpolate", "scipy.integrate", "toppra")
    assert modules_after(code, others + ("planner.cli.plan",)) == ["planner.cli.plan"]
    meta = json.loads((tmp_path / "trajectory.json").read_text())["meta"]
    assert meta["baseline"]["duration"] > 0 and meta["baseline"]["background_time"] > 0


def test_scipy_without_numpy_test_tools_and_they_still_import():
    code = ("import numpy, sys\n"
            "from planner._scipy import import_scipy\n"
            "import_scipy()\n"
            "assert 'numpy.testing' not in sys.modules and 'numpy.f2py' not in sys.modules\n"
            "assert 'testing' not in numpy.__dict__\n"
            "import numpy.testing\n"
            "assert type(numpy.testing).__name__ == 'module'\n"
            "assert numpy.testing is sys.modules['numpy.testing']\n"
            "from scipy._lib.array_api_compat import numpy as xp\n"
            "assert xp.testing.assert_allclose is numpy.testing.assert_allclose\n"
            "import numpy.f2py\n"
            "assert type(numpy.f2py).__name__ == 'module'\n")
    assert modules_after(code, ("numpy.testing", "scipy.integrate")) == [
        "numpy.testing", "scipy.integrate"]


def test_viz_imports_meshcat_without_its_viewer_and_meshcat_still_works():
    code = ("import sys\n"
            "import planner.viz\n"
            "assert 'meshcat' not in sys.modules and 'IPython' not in sys.modules\n"
            "assert 'meshcat.geometry' in sys.modules\n"
            "from planner.viz._meshcat import viewer_assets\n"
            "assert (viewer_assets() / 'dist' / 'main.min.js').is_file()\n"
            "import meshcat\n"
            "assert hasattr(meshcat, 'Visualizer')\n"
            "assert meshcat.geometry is sys.modules['meshcat.geometry']\n"
            "assert str(viewer_assets()) == meshcat.viewer_assets_path()\n"
            "import planner.viz.scene as scene\n"
            "assert scene.g is meshcat.geometry\n")
    assert modules_after(code, ("meshcat",)) == ["meshcat"]


def test_python_dash_m_planner_is_the_command():
    proc = subprocess.run([sys.executable, "-m", "planner", "--version"], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0 and proc.stdout.startswith("planner ")


def test_plan_writes_the_animation_itself_while_its_child_draws_the_figure(tmp_path):
    """With a forked drawing child, the figure is the child's (this process never imports
    matplotlib) and the animation this process's, written while the child draws."""
    code = ("from planner.cli import main\n"
            f"assert main(['plan', 'scenarios/reference.yaml', '--out', {str(tmp_path)!r}, "
            "'-q']) == 0\n")
    assert modules_after(code, ("planner.viz", "matplotlib", "scipy")) == ["planner.viz"]
    assert (tmp_path / "report.png").stat().st_size > 0
    assert (tmp_path / "animation.html").stat().st_size > 0
