"""The code blocks of the Markdown docs, and a fresh clone of the repository to run them in.

A block is a fenced code block (three backticks and a language word). Shell blocks
(``sh``, ``bash``, ``shell``) run in bash from the clone's root, ``python`` blocks in the
project's Python from the same place, and ``yaml`` blocks with a top-level ``robot:`` key
(scenarios) are written into ``scenarios/`` and checked with ``planner check``. A block
right after an HTML comment ``<!-- not-run: REASON -->`` is not run; the reason is kept.

The clone gets the working tree's files (so that uncommitted edits are what is tested),
no ``out/`` and no build files, and a ``.venv`` link to the virtual environment running
the tests: nothing is reinstalled. The commands run with a ``PATH`` that holds neither
that environment nor any other ``planner``, as in a new user's shell.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHELL = ("sh", "bash", "shell")
PYTHON = ("python", "py")
NOT_RUN = re.compile(r"<!--\s*not-run:\s*(?P<reason>.*?)\s*-->")
FENCE = re.compile(r"^(?P<indent> *)(?P<fence>```+)\s*(?P<lang>[\w+-]*)\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced code block of a Markdown file."""

    path: Path
    line: int  # of the opening fence, from 1
    lang: str
    code: str
    not_run: str | None  # the reason given, or None when the block runs

    @property
    def kind(self) -> str | None:
        """'shell', 'python', 'scenario' or None (not code that runs)."""
        if self.lang in SHELL:
            return "shell"
        if self.lang in PYTHON:
            return "python"
        if self.lang == "yaml" and re.search(r"^robot:", self.code, re.M):
            return "scenario"
        return None

    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def blocks(path: Path) -> list[Block]:
    """The fenced code blocks of a Markdown file, in order, dedented to their fence."""
    lines = path.read_text(encoding="utf-8").splitlines()
    found, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence = len(m["indent"]), m["fence"]
        start, body = i, []
        i += 1
        while i < len(lines) and lines[i].strip() != fence:
            text = lines[i]
            body.append(text[min(indent, len(text) - len(text.lstrip(" "))):])
            i += 1
        if i >= len(lines):
            raise ValueError(f"{path}:{start + 1}: code block without its closing fence")
        i += 1
        before = [t for t in lines[:start] if t.strip()]
        marker = NOT_RUN.search(before[-1]) if before else None
        found.append(Block(path, start + 1, m["lang"].lower(), "\n".join(body) + "\n",
                           marker["reason"] if marker else None))
    return found


def venv_dir() -> Path | None:
    """The virtual environment running the tests, when it has the ``planner`` command."""
    prefix = Path(sys.prefix)
    if prefix == Path(sys.base_prefix) or not (prefix / "bin" / "planner").exists():
        return None
    return prefix


def fresh_clone(dest: Path, venv: Path) -> Path:
    """A clone of the repository at ``dest`` holding the working tree's files, with
    ``.venv`` linked to ``venv``."""
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(dest)], check=True,
                   capture_output=True, timeout=120)
    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard"], check=True, capture_output=True).stdout
    for name in filter(None, listed.decode().split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    (dest / ".venv").symlink_to(venv, target_is_directory=True)
    return dest


MAKE_VARIABLES = ("MAKELEVEL", "MAKEFLAGS", "MFLAGS", "MAKEOVERRIDES")


def user_env(venv: Path, **extra: str) -> dict[str, str]:
    """The environment of a new user's shell: no virtual environment active, no other
    ``planner`` on the PATH, and not inside a ``make`` (whose variables would make a
    nested ``make`` print "Entering/Leaving directory")."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP",
                        *MAKE_VARIABLES)}
    keep = []
    for entry in env.get("PATH", "").split(os.pathsep):
        folder = Path(entry) if entry else None
        if folder is None or (folder / "planner").exists():
            continue
        if folder.resolve() == (venv / "bin").resolve():
            continue
        keep.append(entry)
    env["PATH"] = os.pathsep.join(keep)
    env.update(extra)
    return env


@dataclass(frozen=True)
class Run:
    """What running one block gave."""

    block: Block
    returncode: int
    stdout: str
    stderr: str

    def report(self) -> str:
        return (f"{self.block.where()}: the {self.block.lang} block exited with status "
                f"{self.returncode}\n--- block\n{self.block.code}--- stdout\n{self.stdout}"
                f"--- stderr\n{self.stderr}")


def run_block(block: Block, clone: Path, env: dict[str, str], timeout: float = 600) -> Run:
    """Run one block in ``clone`` as a user would type or paste it."""
    if block.kind == "shell":
        cmd = ["bash", "--noprofile", "--norc", "-e", "-o", "pipefail", "-c", block.code]
    elif block.kind == "python":
        cmd = [str(clone / ".venv" / "bin" / "python"), "-c", block.code]
    elif block.kind == "scenario":
        name = f"doc_{block.path.stem}_{block.line}.yaml".replace("-", "_")
        (clone / "scenarios" / name).write_text(block.code, encoding="utf-8")
        cmd = [str(clone / ".venv" / "bin" / "planner"), "check", f"scenarios/{name}"]
    else:
        raise ValueError(f"{block.where()}: a {block.lang!r} block does not run")
    done = subprocess.run(cmd, cwd=clone, env=env, capture_output=True, text=True,
                          timeout=timeout)
    return Run(block, done.returncode, done.stdout, done.stderr)
