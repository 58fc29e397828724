"""What the benchmarks share: the results file and the description of the machine.

Each benchmark owns one section of ``RESULTS.md``, between the lines
``<!-- NAME:start -->`` and ``<!-- NAME:end -->``, and replaces only that section.
"""

from __future__ import annotations

import contextlib
import datetime
import os
import platform
import subprocess
from collections.abc import Iterable, Iterator
from importlib import metadata
from pathlib import Path

RESULTS = Path(__file__).with_name("RESULTS.md")
ROOT = Path(__file__).resolve().parent.parent


def cpu_model() -> str:
    info = Path("/proc/cpuinfo")
    lines = info.read_text().splitlines() if info.exists() else []
    return next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("model name")),
                platform.processor() or "unknown CPU")


def machine(packages: Iterable[str], extra: str = "") -> str:
    """Date, CPU and cores, load, OS, Python, package versions, C compiler and commit."""
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    versions = ", ".join(f"{p} {metadata.version(p)}" for p in packages)
    cc = subprocess.run([os.environ.get("CC", "cc"), "--version"], capture_output=True,
                        text=True).stdout.splitlines()[:1]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    return (f"{now}; {cpu_model()}, {os.cpu_count()} cores (load average {load} at the "
            f"start, other processes included); {platform.system()} {platform.release()}; "
            f"Python {platform.python_version()}, {versions}{extra}; "
            f"{cc[0] if cc else 'no C compiler'}; commit {commit or 'unknown'}.")


def write_section(name: str, body: str, path: Path = RESULTS) -> None:
    """Put ``body`` between this benchmark's markers in ``path``, leaving the rest."""
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    old = path.read_text(encoding="utf-8") if path.exists() else "# Benchmark results\n"
    block = f"{start}\n{body.strip(chr(10))}\n\n{end}"
    if start in old and end in old:
        new = old[:old.index(start)] + block + old[old.index(end) + len(end):]
    else:
        new = old.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(new, encoding="utf-8")


@contextlib.contextmanager
def code_trees(before: str | None, tmp: Path) -> Iterator[dict[str, Path]]:
    """The code a benchmark runs, by the label of its rows: this tree, and with
    ``before`` (a commit) first the code of that commit too, in a temporary git worktree
    under ``tmp`` removed at the end (``--before REV``: the two interleaved, so that both
    meet the same load)."""
    if not before:
        yield {"this tree": ROOT}
        return
    path = tmp / "before"
    subprocess.run(["git", "worktree", "add", "--detach", str(path), before], cwd=ROOT,
                   check=True, capture_output=True)
    try:
        yield {f"before ({before})": path, "this tree": ROOT}
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(path)], cwd=ROOT,
                       capture_output=True)

