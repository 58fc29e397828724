"""The commands of docs/*.md work as written, in a fresh clone (marked ``fresh_clone``).

Each page's shell, Python and scenario blocks run in order in a clone of its own, from the
repository root, in a shell where the project's environment is not active: a block that
says ``planner`` or ``python`` without saying which one fails here as it would for a new
user. The README's blocks run in tests/test_quickstart.py, with the checks of the quick
start. Blocks marked ``<!-- not-run: REASON -->`` are skipped; there are few, each with
its reason.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from docs_blocks import ROOT, Block, blocks, fresh_clone, run_block, user_env, venv_dir

DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [ROOT / "README.md", *DOCS]
WITH_COMMANDS = [p for p in DOCS if any(b.kind is not None for b in blocks(p))]
# blocks that may be marked not-run across README.md and docs/: only illustrative ones
MAX_NOT_RUN = 2


def all_blocks() -> list[Block]:
    return [b for page in PAGES for b in blocks(page)]


def test_every_page_has_its_blocks_closed_and_found():
    found = all_blocks()
    assert {p.name for p in WITH_COMMANDS} >= {"model-format.md", "output-formats.md"}
    assert {b.path for b in found} >= {ROOT / "README.md", ROOT / "docs" / "model-format.md"}
    assert any(b.kind == "python" for b in found) and any(b.kind == "shell" for b in found)


def test_not_run_blocks_are_few_and_say_why():
    skipped = [b for b in all_blocks() if b.not_run is not None]
    assert len(skipped) <= MAX_NOT_RUN, [b.where() for b in skipped]
    for b in skipped:
        assert len(b.not_run.split()) >= 4, f"{b.where()}: say why the block is not run"
        assert b.kind is not None, f"{b.where()}: a not-run mark on a block that never runs"


def test_the_extractor_dedents_list_blocks_and_reads_marks(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("1. Step:\n\n   ```sh\n   cat > a <<'EOF'\n   x: 1\n   EOF\n   ```\n\n"
                    "<!-- not-run: draws a window, no use in a test -->\n```python\nshow()\n```\n"
                    "```\nplain text\n```\n```yaml\nrobot: ../models/chula2.yaml\n```\n",
                    encoding="utf-8")
    found = blocks(page)
    assert [(b.line, b.kind) for b in found] == [(3, "shell"), (10, "python"), (13, None),
                                                 (16, "scenario")]
    assert found[0].code == "cat > a <<'EOF'\nx: 1\nEOF\n"
    assert found[0].not_run is None and found[1].not_run == "draws a window, no use in a test"


def test_the_system_python_is_not_what_the_docs_mean():
    """Docs that say plain ``python`` or ``planner`` in a block, without activating the
    environment, would be run by whatever the user's PATH holds."""
    for b in all_blocks():
        if b.kind != "shell" or "source .venv/bin/activate" in b.code:
            continue
        for n, line in enumerate(b.code.splitlines()):
            words = line.split()
            if words and words[0] in ("planner", "python", "python3", "pip", "pytest"):
                pytest.fail(f"{b.where()}: line {n + 1} of the block calls {words[0]!r} "
                            "without saying which: write .venv/bin/" + words[0])


@pytest.mark.fresh_clone
@pytest.mark.parametrize("page", WITH_COMMANDS, ids=[p.name for p in WITH_COMMANDS])
def test_the_page_runs_as_written(page: Path, tmp_path):
    runnable = [b for b in blocks(page) if b.kind is not None and b.not_run is None]
    venv = venv_dir()
    if venv is None or shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs git, a git checkout and the project's virtual environment")
    clone = fresh_clone(tmp_path / "clone", venv)
    env = user_env(venv)
    for block in runnable:
        run = run_block(block, clone, env)
        assert run.returncode == 0, run.report()
        assert "Traceback" not in run.stderr, run.report()
