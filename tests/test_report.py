"""The report of a plan: its table fits any joint name, its figure draws any name without
a library warning, and it holds no path of the machine it was made on."""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from test_cli_text import ragged_columns

from planner.cli import main
from planner.collocation.nlp import compiled
from planner.model import load_model
from planner.report import display_width, font_families, use_drawable_fonts

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("ข้อต่อ1", "関節2", "elbow_pitch_joint", "θ4", "q5")  # Thai, CJK, long, Greek
CHULA2 = ROOT / "models" / "chula2.yaml"


def renamed_arm(folder: Path) -> Path:
    """A copy of the retime scenario on a copy of Chula 2 whose joints have ``NAMES``."""
    text = CHULA2.read_text(encoding="utf-8")
    for old, new in zip(("q1", "q2", "d3", "q4", "q5"), NAMES, strict=True):
        text = text.replace(f"name: {old}\n", f"name: {new}\n")
    (folder / "models").mkdir()
    (folder / "models" / "arm.yaml").write_text(text, encoding="utf-8")
    (folder / "scenarios").mkdir()
    scenario = (ROOT / "scenarios" / "retime.yaml").read_text(encoding="utf-8")
    out = folder / "scenarios" / "arm.yaml"
    out.write_text(scenario.replace("../models/chula2.yaml", "../models/arm.yaml"),
                   encoding="utf-8")
    return out


def figure_with_titles(titles) -> Figure:
    fig = Figure(figsize=(6, 2))
    FigureCanvasAgg(fig)
    for ax, title in zip(fig.subplots(1, len(titles)), titles, strict=True):
        ax.set_title(title)
    fig.suptitle("plan 'ข้อ': minimum_time")
    return fig


def glyph_warnings(draw) -> list[str]:
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        draw()
    return [str(w.message) for w in seen if "missing from font" in str(w.message)]


def test_without_fallback_fonts_matplotlib_warns():
    """The control: the check below would see the warning."""
    fig = figure_with_titles(NAMES)
    assert glyph_warnings(lambda: fig.savefig(io.BytesIO(), format="png"))


def test_fallback_fonts_draw_every_name_without_a_warning():
    fig = figure_with_titles(NAMES)
    use_drawable_fonts(fig)
    assert glyph_warnings(lambda: fig.savefig(io.BytesIO(), format="png")) == []
    families, drawable = font_families(list(NAMES))
    assert families[0] == "DejaVu Sans"
    assert drawable("q1\nθ") == "q1\nθ"  # what DejaVu Sans has is left alone


def test_a_plan_with_such_names_is_quiet_and_its_table_lines_up(tmp_path, capsys):
    scenario = renamed_arm(tmp_path)
    assert load_model(tmp_path / "models" / "arm.yaml").joint_names == NAMES
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert main(["plan", str(scenario), "--out", str(tmp_path / "out"),
                     "--no-animation"]) == 0
    # what a user would see: Python hides these categories unless asked for
    hidden = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)
    shown = [f"{w.category.__name__}: {w.message}" for w in seen
             if not issubclass(w.category, hidden)]
    assert shown == []
    assert capsys.readouterr().err == ""
    report = (tmp_path / "out" / "report.txt").read_text(encoding="utf-8").splitlines()
    head = next(i for i, line in enumerate(report) if line.strip().startswith("joint "))
    table = [line[2:] for line in report[head:head + 1 + len(NAMES)]]
    assert [row.split()[0] for row in table[1:]] == list(NAMES)
    assert ragged_columns(table) == [], "\n".join(table)


def test_display_width_counts_terminal_columns():
    assert display_width("q1") == 2
    assert display_width("関節") == 4  # wide
    assert display_width("ข้อ") == 2  # a combining tone mark takes no column
    assert display_width("θ4") == 2


@pytest.fixture
def empty_cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "machine-specific-cache"
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(folder))
    monkeypatch.delenv("PLANNER_NO_COMPILE", raising=False)
    return folder


def test_kernel_notes_name_the_cache_not_a_path(empty_cache, chula2):
    if not compiled.enabled():
        pytest.skip("compiling is off")
    library = compiled.library.__wrapped__  # bypass the per-process memo: a fresh cache
    path, compiled_note = library(chula2.model, "trapezoidal")
    if path is None:
        pytest.skip(f"no C compiler here: {compiled_note}")
    assert path.parent == empty_cache  # it did compile into the cache given
    _, loaded_note = library(chula2.model, "trapezoidal")
    for note in (compiled_note, loaded_note):
        assert "kernel cache" in note
        assert os.sep not in note and str(empty_cache) not in note


def test_a_report_holds_no_machine_path(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    assert main(["plan", "scenarios/reference.yaml", "--out", str(out), "--no-animation",
                 "--intervals", "12", "-q"]) == 0
    report = (out / "report.txt").read_text(encoding="utf-8")
    places = (str(tmp_path), str(ROOT), os.path.expanduser("~"), str(compiled.cache_dir()))
    for place in places:
        assert len(place) < 2 or place not in report, place
    assert "robot chula2 (models/chula2.yaml), scenario scenarios/reference.yaml" in report
