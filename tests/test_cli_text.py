"""What the ``planner`` command prints for people: --version, --help, info's tables."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

import planner
from planner.cli import DETAILS, build_parser, main
from planner.cli.info import summary
from planner.model import load_model

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"
MARKUP = re.compile(r"`|:(class|func|mod|meth|attr):")  # reStructuredText roles, backticks


def command_words() -> list[str]:
    return list(build_parser()._subparsers._group_actions[0].choices)


def help_of(argv: list[str], capsys, monkeypatch) -> str:
    monkeypatch.setenv("COLUMNS", "80")
    with pytest.raises(SystemExit) as done:
        main([*argv, "--help"])
    assert done.value.code == 0
    return capsys.readouterr().out


def test_version_is_the_installed_distributions(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"planner {planner.__version__}"
    assert importlib.metadata.version("planner") == planner.__version__


def test_version_through_python_dash_m():
    done = subprocess.run([sys.executable, "-m", "planner.cli", "--version"],
                          capture_output=True, text=True, timeout=120)
    assert (done.returncode, done.stdout.strip()) == (0, f"planner {planner.__version__}")


def test_program_help_is_plain_text_with_an_example(capsys, monkeypatch):
    text = help_of([], capsys, monkeypatch)
    assert not MARKUP.search(text), MARKUP.search(text)
    assert "example:\n  planner plan scenarios/" in text
    for word in command_words():
        assert re.search(rf"^    {re.escape(word)} +\w", text, re.M), word
    assert max(len(line) for line in text.splitlines()) <= 80


@pytest.mark.parametrize("word", command_words())
def test_every_command_help_is_plain_text_with_one_working_example(word, capsys, monkeypatch):
    text = help_of([word], capsys, monkeypatch)
    assert not MARKUP.search(text), f"{word} --help: {MARKUP.search(text)}"
    assert max(len(line) for line in text.splitlines()) <= 80
    example = re.findall(r"^example:\n  (planner .+)\n      \S", text, re.M)
    assert len(example) == 1, f"{word} --help should end with one example"
    words = example[0].split()
    assert words[:2] == ["planner", word]
    args = build_parser().parse_args(words[1:])  # the example parses as written
    assert args.command == word
    assert DETAILS[word][1] == example[0]  # tests/test_quickstart.py runs it


def ragged_columns(lines: list[str]) -> list[str]:
    """The table lines whose cells do not line up with the header's, on a terminal.

    Cells are runs of text separated by two spaces or more; a column lines up when its
    cells all start at the same terminal column (left-aligned) or all end at one
    (right-aligned). Wide characters take two columns, combining marks none."""
    def spans(line: str) -> list[tuple[int, int]]:
        out, col = [], 0
        widths = []
        for c in line:
            w = 0 if unicodedata.combining(c) else 2 if unicodedata.east_asian_width(c) in "WF" \
                else 1
            widths.append(col)
            col += w
        widths.append(col)
        for m in re.finditer(r"\S+(?: \S+)*", line):
            out.append((widths[m.start()], widths[m.end()]))
        return out

    rows = [spans(line) for line in lines]
    bad = []
    if any(len(r) != len(rows[0]) for r in rows):
        return [f"cell counts {[len(r) for r in rows]}"]
    for k in range(len(rows[0])):
        starts = {r[k][0] for r in rows}
        ends = {r[k][1] for r in rows}
        if len(starts) > 1 and len(ends) > 1:
            bad.append(f"column {k}: starts {sorted(starts)}, ends {sorted(ends)}")
    return bad


def tables(text: str) -> list[list[str]]:
    """The blocks of lines that start with the word 'joint' in their first line."""
    found = []
    for chunk in text.split("\n\n"):
        lines = chunk.splitlines()
        while lines and not lines[0].startswith("joint"):
            lines = lines[1:]
        if lines:
            found.append([ln for ln in lines if not ln.startswith("inertias ")])
    return found


@pytest.mark.parametrize("names", [
    ("q1", "q2", "d3", "q4", "q5"),
    ("shoulder_yaw", "elbow_pitch_joint_long", "quill", "wrist_1", "w2"),
    ("ข้อต่อ1", "関節2", "d3", "θ4", "q5"),  # Thai with combining marks, CJK, Greek
])
def test_info_columns_fit_any_joint_name(names, tmp_path, capsys):
    text = CHULA2.read_text(encoding="utf-8")
    for old, new in zip(("q1", "q2", "d3", "q4", "q5"), names, strict=True):
        text = text.replace(f"name: {old}\n", f"name: {new}\n")
    model_file = tmp_path / "arm.yaml"
    model_file.write_text(text, encoding="utf-8")
    model = load_model(model_file)
    assert model.joint_names == names
    assert main(["info", str(model_file)]) == 0
    printed = capsys.readouterr().out
    assert printed.strip() == summary(model)
    found = tables(printed)
    assert len(found) == 3
    for table in found:
        assert len(table) == 1 + len(names)
        assert [row.split()[0] for row in table[1:]] == list(names)
        assert ragged_columns(table) == [], "\n".join(table)


def test_the_column_check_sees_a_ragged_table():
    assert ragged_columns(["joint  type", "q1     revolute", "shoulder revolute"])
    assert not ragged_columns(["joint     type", "q1        revolute", "shoulder  revolute"])
