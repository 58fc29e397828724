"""The report of a plan: a text summary and a PNG figure of the motion against its limits.

The summary gives the duration, the objective, the worst usage of each limit per joint,
the verification results, for minimum-time plans the TOPPRA baseline, and how long each
phase took when known. The figure has one panel each for position, velocity,
acceleration and effort, every joint's curve as a fraction of its limit, the limits
drawn as dashed lines (and a jerk panel, for plans under a jerk or effort-rate limit;
the summary then adds a table of the jerk and effort-rate usage). matplotlib is
imported only inside
:func:`write_figure` (Agg canvas, no display needed).
"""

from __future__ import annotations

import os
import unicodedata
from pathlib import Path
from typing import Any

import numpy as np

from planner import caches
from planner.check import format_usage
from planner.limits import KINDS
from planner.result import PlanResult
from planner.trajectory import LimitUsage

ROWS = (("position", "q", "rad", "m"), ("velocity", "qd", "rad/s", "m/s"),
        ("acceleration", "qdd", "rad/s²", "m/s²"), ("effort", "tau", "N·m", "N"))
JERK_ROW = ("jerk", "qddd", "rad/s³", "m/s³")


def summary_text(result: PlanResult, usage: LimitUsage | None = None, *,
                 timings: dict[str, float | None] | None = None) -> str:
    """The printed summary of a result, as lines of plain text; ``timings`` (see
    :func:`phase_timings`) adds a line of the phases' wall times."""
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
    if timings:
        lines.append("  wall time: " + ", ".join(
            f"{k} {'-' if v is None else f'{v:.3g} s'}" for k, v in timings.items()))
    if usage is not None:
        lines.append("")
        lines.extend(usage_table(usage, p.robot.joint_names))
    if result.trajectory is not None and p.limits.has_rates:
        lines.append("")
        lines.extend(rate_table(result))
    lines += section_lines(result)  # the clearance's
    lines += constraint_lines(result)
    if result.verification:
        lines.append("")
        lines.extend(certificate_lines(result.verification))
        lines.append("")
        lines.append("verification:")
        lines.extend(f"  {k}: {_fmt(v, k)}" for k, v in result.verification.items())
    if result.notes:
        lines.append("")
        lines.append("notes:")
        lines.extend(f"  - {n}" for n in result.notes)
    return "\n".join(lines)


def section_lines(result: PlanResult) -> list[str]:
    """The report's sections of the constraints that have one (``report_section``: the
    clearance, a line per obstacle), in their order."""
    from planner.constraints import constraints

    return [line for c in constraints(every=True).values() if c.report_section
            for line in c.report_lines(result)]


def constraint_lines(result: PlanResult) -> list[str]:
    """One line per constraint of :mod:`planner.constraints` that the problem sets and
    whose items are not the joints (the tool speed, the tilt): its own report line, with
    the worst usage of the check between points."""
    from planner.constraints import active

    worst = (result.verification or {}).get("worst_usage") or {}
    lines = [c.report_line(result.problem, worst[c.name]) for c in active(result.problem)
             if not c.per_joint and not c.report_section and c.name in worst]
    return [""] + lines if lines else []


def phase_timings(result: PlanResult, given: dict[str, float | None] | None = None
                  ) -> dict[str, float | None]:
    """Wall times [s] of a plan's phases: ``load`` (reading the scenario), ``build``
    (the NLP, 0 when reused), ``solve``, ``baseline`` (the TOPPRA straight-line
    baseline), ``write`` (every output file but ``trajectory.json`` and ``report.txt``,
    written last); None where not known. ``given`` (updated in place and returned)
    supplies or overrides them."""
    timings = given if given is not None else {}
    baseline = (result.baseline or {}).get("time")
    for key, value in (("load", None), ("build", result.build_time),
                       ("solve", result.solve_time), ("baseline", baseline), ("write", None)):
        timings.setdefault(key, value)
    return timings


def certificate_lines(v: dict[str, Any]) -> list[str]:
    """The verdict of each check of the verification, in words, with its numbers and
    tolerances (the same numbers as the table and the record)."""
    checks = v.get("checks") or {}
    if not checks:
        return []
    worst = v.get("worst_usage") or {}
    others = [u for k, u in worst.items() if k != "position"]
    exported = v.get("exported_position_usage")
    detail = {
        "positions": f"worst usage {format_usage(worst.get('position', 0.0))} on the grid "
                     "and at the interval extremes"
                     + ("" if exported is None else
                        f", {format_usage(exported)} on the exported rows")
                     + f", accepted at most 1 (tolerance {v.get('position_tolerance', 0):g})",
        "limits": f"worst usage {format_usage(max(others, default=0.0))}, accepted at most "
                  f"1 + {v.get('tolerance', 0):g}",
        "defects": "" if v.get("max_defect") is None else
                   f"largest {v['max_defect']:.3g}, accepted at most {v['defect_tolerance']:g}",
        "accuracy": "" if v.get("accuracy_tolerance") is None else
                    (f"integration error {v['integration_error_relative']:.4g} (relative), "
                     f"accepted at most {v['accuracy_tolerance']:g}"
                     + (f": {v['integration_note']}" if v.get("integration_note") else "")),
    }
    verdict = "PASSED" if v.get("passed") else "FAILED"
    lines = [f"certificate: {verdict} "
             f"({', '.join(f'{k} {w}' for k, w in checks.items())})"]
    for key, word in checks.items():
        text = detail.get(key, "")
        lines.append(f"  {key}: {word}" + (f" ({text})" if text else ""))
    return lines


def rate_table(result: PlanResult) -> list[str]:
    """Rows of the jerk and effort-rate limits per joint, their peak on the check's grid
    and its usage (a fraction of the limit; '-' where a joint has no limit)."""
    from planner.check import check_trajectory

    p, traj = result.problem, result.trajectory
    check = check_trajectory(traj, p.limits, problem=p)
    kinds = [k for k in ("jerk", "effort_rate") if getattr(p.limits, k) is not None]
    header, align = ["joint"], "l"
    for k in kinds:
        header += [f"{k} limit", "usage"]
        align += "rr"
    rows = []
    for j, name in enumerate(p.robot.joint_names):
        row = [name]
        for k in kinds:
            bound = getattr(p.limits, k)[j]
            finite = np.isfinite(bound)
            row += [f"{bound:.4g}" if finite else "-",
                    f"{check.per_item(k)[j]:.4f}" if finite else "-"]
        rows.append(row)
    units = "jerk [rad/s³ or m/s³]" + (", effort rate [N·m/s or N/s]"
                                        if "effort_rate" in kinds else "")
    return [f"jerk and effort-rate usage ({units}; fraction of the limit, "
            f"{check.per_interval + 1} samples per interval):",
            *("  " + line for line in format_table(header, rows, align))]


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
    rows = [[name, *(format_usage(usage.usage[k][j]) for k in KINDS), format_usage(worst[j]),
             kinds[j]]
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


USAGE_KEYS = ("worst_limit_usage", "worst_usage", "exported_position_usage")


def _fmt(value: Any, key: str = "") -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return format_usage(float(value)) if key in USAGE_KEYS else f"{float(value):.6g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {_fmt(v, key)}" for k, v in value.items())
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "fiu":
            return "[" + ", ".join(f"{x:.4g}" for x in arr.ravel()) + "]"
    return str(value)


def write_figure(result: PlanResult, path: str | Path, *, per_interval: int = 10) -> Path:
    """Draw every joint's position, velocity, acceleration and effort against time, each
    as a signed fraction of its limit, one panel per quantity (dashed: the limits at -1
    and +1; positions map the lower bound to -1 and the upper to +1). A quantity without
    a limit is drawn as a fraction of its largest magnitude, and its legend entry says so.

    Four panels with five curves each draw in about a tenth of the time of one panel per
    joint and quantity; the values in their units are in the trajectory files.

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
    rows = ROWS
    if limits.has_rates:  # a jerk panel, only for plans under a jerk or effort-rate limit
        values["qddd"] = np.asarray(traj.qdd_poly.derivative()(s.t), float).reshape(s.q.shape)
        bounds["jerk"] = limits.jerk if limits.jerk is not None else np.full(robot.n, np.inf)
        rows = (*ROWS, JERK_ROW)
    from planner.geometry.motion import motion_clearance

    clearance = motion_clearance(result.problem, traj)  # None without obstacles
    panels = len(rows) + (clearance is not None)
    fig = Figure(figsize=(9.0, 8.0 * panels / len(ROWS)), dpi=90)
    FigureCanvasAgg(fig)
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (kind, key, _, _) in zip(axes, rows, strict=False):
        for j, name in enumerate(robot.joint_names):
            fraction, limited = _fraction(values[key][:, j], *_bounds(bounds[kind], j))
            ax.plot(s.t, fraction, lw=1.3, color=f"C{j % 10}",
                    label=name if limited else f"{name} (no limit: of its peak)")
        for b in (-1.0, 1.0):
            ax.axhline(b, color="0.3", ls="--", lw=0.9)
        ax.set_ylim(-1.15, 1.15)
        ax.set_ylabel(f"{kind}\n[fraction of limit]", fontsize=8)
        ax.tick_params(labelsize=7)
    if clearance is not None:  # the smallest clearance over every pair, against the margin
        ax = axes[-1]
        ax.plot(clearance.times, 1000 * clearance.minimum, color="C2", lw=1.4)
        ax.axhline(1000 * clearance.margin, color="C3", ls="--", lw=1.0)
        ax.set_ylabel("min clearance\n[mm]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper center", ncol=robot.n,
               fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.96))
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.06, top=0.92, hspace=0.12)
    fig.suptitle(f"{result.problem.name}: {result.problem.objective.kind}, duration "
                 f"{traj.duration:.4g} s (dashed: limits)", fontsize=10)
    use_drawable_fonts(fig)
    fig.savefig(path)
    return Path(path)


def _fraction(x: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, bool]:
    """``x`` mapped so that ``lo`` goes to -1 and ``hi`` to +1, and whether both bounds
    are finite (if not: ``x`` over its largest magnitude)."""
    if np.isfinite(lo) and np.isfinite(hi) and hi > lo:
        return (2.0 * x - (hi + lo)) / (hi - lo), True
    peak = float(np.max(np.abs(x), initial=0.0))
    return (x / peak if peak > 0 else x), False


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


# Font files whose character sets are kept (cache report.charmap, the last looked at):
# a figure in Latin script needs DejaVu Sans alone, one with a Thai or Chinese joint
# name looks through the installed fonts until some have its characters (a Chinese
# font's set holds tens of thousands of code points: not every font is kept).
CHARMAPS_KEPT = 64


@caches.memoize("report.charmap", CHARMAPS_KEPT)
def _charmap(path: str) -> frozenset[int]:
    """The code points the font file ``path`` draws (empty when it cannot be read)."""
    from matplotlib.ft2font import FT2Font

    try:
        return frozenset(FT2Font(path).get_charmap())
    except (OSError, RuntimeError, ValueError):
        return frozenset()


def _bounds(bound: Any, j: int) -> tuple[float, float]:
    if isinstance(bound, tuple):
        return float(bound[0][j]), float(bound[1][j])
    return -float(bound[j]), float(bound[j])


__all__ = ["baseline_line", "certificate_lines", "display_width", "format_table",
           "phase_timings", "rate_table", "summary_text", "usage_table", "write_figure"]
