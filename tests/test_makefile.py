"""The Makefile's install is quiet: pip's own warnings and errors show, setuptools'
"Editable installation" banner does not. Read from ``make --dry-run``, not reinstalled."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# what setuptools (editable_wheel) emits on every editable install, as pip relays it
BANNER = ("Editable installation.\n!!\n\n        Please be careful with folders in your "
          "working directory with the same\n        name as your package as they may take "
          "precedence during imports.\n\n!!")

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
# run as a user would, not as a make nested in the one that runs the tests (CI's
# `make test`), which would add "Entering/Leaving directory" lines
ENV = {k: v for k, v in os.environ.items()
       if k not in ("MAKELEVEL", "MAKEFLAGS", "MFLAGS", "MAKEOVERRIDES")}


def install_lines() -> list[str]:
    done = subprocess.run(["make", "--dry-run", "--always-make", "venv"], cwd=ROOT, env=ENV,
                          capture_output=True, text=True, timeout=60, check=True)
    return [line for line in done.stdout.splitlines() if " pip install " in line]


def warnings_filter(line: str) -> str:
    words = shlex.split(line)
    settings = [w.split("=", 1)[1] for w in words if w.startswith("PYTHONWARNINGS=")]
    assert len(settings) == 1, line
    return settings[0]


def shown(filter_setting: str, message: str) -> str:
    """What a Python process with that PYTHONWARNINGS prints for a UserWarning."""
    code = ("import warnings; warnings.warn_explicit(" + repr(message)
            + ", UserWarning, 'editable_wheel.py', 354)")
    env = {**os.environ, "PYTHONWARNINGS": filter_setting}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=60)
    return done.stderr


def test_every_pip_install_is_quiet_and_filtered():
    lines = install_lines()
    assert len(lines) >= 2  # pip itself, then the project
    assert any("-e '.[dev]'" in line or "-e .[dev]" in line for line in lines)
    for line in lines:
        assert "--quiet" in line.split() and "-qq" not in line  # warnings still show
        assert warnings_filter(line) == warnings_filter(lines[0])


def test_the_filter_hides_the_banner_and_nothing_else():
    setting = warnings_filter(install_lines()[-1])
    assert shown("", BANNER)  # the control: without the filter it prints
    assert shown(setting, BANNER) == ""
    other = "Editable install will be performed using a meta path finder."
    assert other in shown(setting, other)
    assert "could not build" in shown(setting, "could not build the wheel")


def test_make_demo_ends_with_two_lines_on_where_and_what():
    done = subprocess.run(["make", "--dry-run", "demo"], cwd=ROOT, env=ENV, capture_output=True,
                          text=True, timeout=60, check=True)
    last = done.stdout.strip().splitlines()[-2:]
    assert all(line.startswith("echo ") for line in last), last
    assert re.search(r"out/reference/", last[0])
    assert "animation.html" in last[1] and "report.png" in last[1]
