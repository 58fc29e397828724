"""The report of a plan: a text summary and a PNG figure of the motion against its limits.

The summary gives the duration, the objective, the worst usage of each limit per joint,
the verification results and, for minimum-time plans, the TOPPRA baseline. The figure
has one column per joint and rows for position, velocity, acceleration and effort, with
the limits drawn as dashed lines. matplotlib is imported only inside
:func:`write_figure` (Agg canvas, no display needed).
"""

from __future__ import annotations

import os
import unicodedata
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from planner.limits import KINDS
from planner.result import PlanResult
from planner.trajectory import LimitUsage

ROWS = (("position", "q", "rad", "m"), ("velocity", "qd", "rad/s", "m/s"),
        ("acceleration", "qdd", "rad/s²", "m/s²"), ("effort", "tau", "N·m", "N"))


def summary_text(result: PlanResult, usage: LimitUsage | None = None) -> str:
    """The printed summary of a result, as lines of plain text."""
    p = result.problem
    usage = usage if usage is not None else result.limit_usage
    head = (f"plan '{p.name}': {p.objective.kind} by {result.method}"
            + (f" ({result.scheme}, {result.intervals} intervals)" if result.scheme else ""))
    lines = [head + (": success" if result.success else ": FAILED")]
    if result.message:
        lines.append(f"  {result.message}")
    source = os.path.normpath(p.robot.model.source) if p.robot.model.source else "built in code"
    lines.append(f"  robot {p.robot.name} ({source})"
                 + (f", scenario {p.source}" if p.source else ""))
    lines.append(f"  solver status {result.status}, {result.iterations} iterations, "
                 f"build {result.build_time:.3g} s, solve {result.solve_time:.3g} s")
    if result.trajectory is not None:
        obj = "-" if result.objective is None else f"{result.objective:.6g}"
        lines.append(f"  duration {result.trajectory.duration:.6g} s, objective {obj}")
    if result.baseline is not None:
        lines.append("  " + baseline_line(result.baseline))
    if usage is not None:
        lines.append("")
        lines.extend(usage_table(usage, p.robot.joint_names))
    lines += clearance_lines(result)
    if result.verification:
        lines.append("")
        lines.append("verification:")
        lines.extend(f"  {k}: {_fmt(v)}" for k, v in result.verification.items())
    if result.notes:
        lines.append("")
        lines.append("notes:")
        lines.extend(f"  - {n}" for n in result.notes)
    return "\n".join(lines)


def clearance_lines(result: PlanResult) -> list[str]:
    """A line per obstacle (then the self pairs): closest link, smallest clearance, when."""
    from planner.geometry.motion import motion_clearance

    summary = motion_clearance(result.problem, result.trajectory)
    if summary is None:
        return []
    out = ["", f"clearance (margin {summary.margin:g} m, smallest over the motion):"]
    for a in summary.approaches:
        link = a.pair.split(" vs ")[0] if a.obstacle != "self" else a.pair
        out.append(f"  {a.obstacle}: {link}, {a.clearance * 1000:.2f} mm at {a.time:.4g} s")
    return out


def baseline_line(baseline: dict[str, Any]) -> str:
    """One line on the TOPPRA straight-line baseline."""
    if baseline.get("duration") is None:
        return f"TOPPRA straight-line baseline: not available ({baseline.get('error', '?')})"
    text = f"TOPPRA straight-line baseline {baseline['duration']:.6g} s"
    if baseline.get("ratio") is not None:
        text += f", planned / baseline = {baseline['ratio']:.4f}"
    if baseline.get("note"):
        text += f" ({baseline['note']})"
    return text


def usage_table(usage: LimitUsage, joint_names: tuple[str, ...]) -> list[str]:
    """Rows of the worst usage per joint and limit, as fractions of the limit."""
    worst = usage.worst_per_joint
    kinds = usage.worst_kind_per_joint()
    rows = [[name, *(f"{usage.usage[k][j]:.4f}" for k in KINDS), f"{worst[j]:.4f}", kinds[j]]
            for j, name in enumerate(joint_names)]
    table = format_table(["joint", *KINDS, "worst", "binding"], rows,
                         align="l" + "r" * (len(KINDS) + 1) + "l")
    return [f"worst limit usage (fraction of the limit, {usage.samples_per_interval + 1} "
            "samples per interval, both ends included):"] + ["  " + line for line in table]


def display_width(text: str) -> int:
    """The terminal columns ``text`` takes: wide East Asian characters count two,
    combining marks and format characters none."""
    width = 0
    for c in text:
        if unicodedata.combining(c) or unicodedata.category(c) in ("Mn", "Me", "Cf"):
            continue
        width += 2 if unicodedata.east_asian_width(c) in ("W", "F") else 1
    return width


def format_table(header: list[str], rows: list[list[str]], align: str, gap: int = 2
                 ) -> list[str]:
    """Lines of a plain-text table whose columns are as wide as their widest cell.

    Args:
        header: the column titles.
        rows: the cells, one list per row, as long as ``header``.
        align: one letter per column, ``l`` (left) or ``r`` (right).
        gap: spaces between columns.
    """
    cells = [list(header)] + [list(r) for r in rows]
    widths = [max(display_width(row[k]) for row in cells) for k in range(len(header))]
    lines = []
    for row in cells:
        parts = []
        for cell, width, a in zip(row, widths, align, strict=True):
            pad = " " * (width - display_width(cell))
            parts.append(cell + pad if a == "l" else pad + cell)
        lines.append((" " * gap).join(parts).rstrip())
    return lines


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.4g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {_fmt(v)}" for k, v in value.items())
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "fiu":
            return "[" + ", ".join(f"{x:.4g}" for x in arr.ravel()) + "]"
    return str(value)


def write_figure(result: PlanResult, path: str | Path, *, per_interval: int = 10) -> Path:
    """Draw positions, velocities, accelerations and efforts per joint with the limits.

    Args:
        result: a result with a trajectory.
        path: the PNG file to write.
        per_interval: samples per node interval for the curves.

    Returns:
        The path written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    traj, limits, robot = result.trajectory, result.problem.limits, result.problem.robot
    s = traj.evaluate(traj.dense_times(per_interval))
    values = {"q": s.q, "qd": s.qd, "qdd": s.qdd, "tau": s.tau}
    bounds = {"position": (limits.lower, limits.upper), "velocity": limits.velocity,
              "acceleration": limits.acceleration, "effort": limits.effort}
    n = robot.n
    from planner.geometry.motion import motion_clearance

    clearance = motion_clearance(result.problem, traj)
    extra = 0.0 if clearance is None else 2.2
    fig = Figure(figsize=(2.8 * n, 8.5 + extra), dpi=100)
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(ROWS), n, sharex=True, squeeze=False)
    for r, (kind, key, unit_rev, unit_pri) in enumerate(ROWS):
        for j in range(n):
            ax = axes[r][j]
            ax.plot(s.t, values[key][:, j], color="C0", lw=1.4)
            lo, hi = _bounds(bounds[kind], j)
            for b in (lo, hi):
                if np.isfinite(b):
                    ax.axhline(b, color="C3", ls="--", lw=1.0)
            ax.grid(True, alpha=0.3)
            unit = unit_rev if robot.model.joints[j].is_revolute else unit_pri
            if r == 0:
                ax.set_title(robot.joint_names[j])
            ax.set_ylabel(f"{kind} [{unit}]", fontsize=8)
            if r == len(ROWS) - 1:
                ax.set_xlabel("t [s]")
            ax.tick_params(labelsize=7)
    bottom = 0.06 if clearance is None else 0.3
    fig.subplots_adjust(left=0.06, right=0.99, bottom=bottom, top=0.92, wspace=0.35,
                        hspace=0.12)
    if clearance is not None:
        ax = fig.add_axes((0.06, 0.05, 0.93, 0.17))
        ax.plot(clearance.times, 1000 * clearance.minimum, color="C2", lw=1.4)
        ax.axhline(1000 * clearance.margin, color="C3", ls="--", lw=1.0)
        ax.set_ylabel("min clearance [mm]", fontsize=8)
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"{result.problem.name}: {result.problem.objective.kind}, duration "
                 f"{traj.duration:.4g} s (dashed: limits)")
    use_drawable_fonts(fig)
    fig.savefig(path)
    return Path(path)


_PRIMARY_FONT = "DejaVu Sans"  # matplotlib's own font, always there
_LAST_RESORT_FONT = "Last Resort High-Efficiency"  # shipped with recent matplotlib


def use_drawable_fonts(fig: Any) -> None:
    """Give every text of ``fig`` fonts that have its characters (see
    :func:`font_families`)."""
    from matplotlib.text import Text

    texts = fig.findobj(Text)
    families, drawable = font_families([t.get_text() for t in texts])
    for t in texts:
        t.set_fontfamily(families)
        t.set_text(drawable(t.get_text()))


def font_families(texts: list[str]) -> tuple[list[str], Any]:
    """Font families that draw every character of ``texts``, and a function that makes a
    text drawable with them.

    DejaVu Sans first; for characters it lacks (a Thai or Chinese joint name), the
    installed fonts that have them; then matplotlib's Last Resort font, which draws a
    placeholder box for any other character. Characters no font can draw become ``?``,
    so matplotlib never warns about a missing glyph.
    """
    from matplotlib import font_manager

    def charmap(family: str) -> frozenset[int]:
        path = font_manager.findfont(font_manager.FontProperties(family=family),
                                     fallback_to_default=False)
        return _charmap(path)

    wanted = {ord(c) for t in texts for c in t if c.isprintable()}
    families, missing = [_PRIMARY_FONT], wanted - charmap(_PRIMARY_FONT)
    if missing:
        for entry in font_manager.fontManager.ttflist:
            if entry.name in families:
                continue
            covered = missing & _charmap(entry.fname)
            if covered:
                families.append(entry.name)
                missing -= covered
                if not missing:
                    break
    if missing and any(e.name == _LAST_RESORT_FONT for e in font_manager.fontManager.ttflist):
        families.append(_LAST_RESORT_FONT)
        missing = set()

    def drawable(text: str) -> str:
        return "".join("?" if ord(c) in missing or not (c.isprintable() or c == "\n") else c
                       for c in text)

    return families, drawable


@cache
def _charmap(path: str) -> frozenset[int]:
    from matplotlib.ft2font import FT2Font

    try:
        return frozenset(FT2Font(path).get_charmap())
    except (OSError, RuntimeError, ValueError):
        return frozenset()


def _bounds(bound: Any, j: int) -> tuple[float, float]:
    if isinstance(bound, tuple):
        return float(bound[0][j]), float(bound[1][j])
    return -float(bound[j]), float(bound[j])


__all__ = ["baseline_line", "display_width", "format_table", "summary_text", "usage_table",
           "write_figure"]
