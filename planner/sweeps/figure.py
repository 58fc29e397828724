"""``sweep.png``: the picture of a sweep's table.

- one varied key with numbers for values: the duration and the effort integral against
  the values;
- one varied key whose values are tool positions (``...tool_position``): a map of the
  duration over the workspace, seen from above;
- two varied keys (product): a heat map of the duration;
- anything else: the duration of each case.

Failed cases are marked with a red cross.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from planner.sweeps.spec import Sweep
from planner.sweeps.table import key_column


def write_figure(sweep: Sweep, rows: list[dict[str, Any]], path: Path) -> Path:
    """Draw the picture of ``rows`` (parsed table rows) into ``path`` (PNG)."""
    # the figure and its canvas, not pyplot: no global backend is set, and pyplot's
    # import (half of matplotlib's) is not paid
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    keys = sweep.keys
    values = {k: [json.loads(r[key_column(k)]) for r in rows] for k in keys}
    ok = np.array([r["success"] for r in rows])
    duration = np.array([r["duration"] if r["duration"] is not None else np.nan for r in rows])
    effort = np.array([r["effort_integral"] if r["effort_integral"] is not None else np.nan
                       for r in rows])
    fig = Figure(figsize=(7.5, 5.2), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    kind = picture_kind(sweep)
    if kind == "map":
        _map(fig, ax, np.array(values[keys[0]], float), duration, ok)
    elif kind == "line":
        _line(ax, np.array(values[keys[0]], float), duration, effort, ok, keys[0])
    elif kind == "heat":
        _heat(fig, ax, sweep, rows, duration, ok)
    else:
        _cases(ax, [r["case"] for r in rows], duration, ok)
    failed = int((~ok).sum())
    title = f"{sweep.name}: {len(rows)} cases"
    if failed:
        title += f", {failed} failed (x)"
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path)
    return path


def picture_kind(sweep: Sweep) -> str:
    """'map', 'line', 'heat' or 'cases': which picture suits the sweep."""
    keys = sweep.keys
    if len(keys) == 1:
        vals = sweep.values[keys[0]]
        if keys[0].split(".")[-1] == "tool_position" and all(_vector(v, 3) for v in vals):
            return "map"
        if all(_number(v) for v in vals):
            return "line"
    if len(keys) == 2 and sweep.mode == "product":
        return "heat"
    return "cases"


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _vector(v: Any, n: int) -> bool:
    return isinstance(v, list) and len(v) == n and all(_number(x) for x in v)


def _mark_failed(ax, x, y) -> None:
    if len(x):
        ax.scatter(x, y, marker="x", s=60, color="red", zorder=5, label="failed")


def _map(fig, ax, points, duration, ok) -> None:
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    step = _spacing(x, y)
    size = max(30.0, min(900.0, (step * 350) ** 2))
    sc = ax.scatter(x[ok], y[ok], c=duration[ok], marker="s", s=size, cmap="viridis")
    _mark_failed(ax, x[~ok], y[~ok])
    if ok.any():
        fig.colorbar(sc, ax=ax, label="duration [s]")
    ax.scatter([0], [0], marker="+", s=120, color="black", label="base axis")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("tool x [m]")
    ax.set_ylabel("tool y [m]")
    heights = np.unique(np.round(z, 6))
    if len(heights) == 1:
        ax.text(0.01, 0.01, f"z = {heights[0]:g} m", transform=ax.transAxes)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)


def _spacing(x, y) -> float:
    pts = np.stack([x, y], 1)
    if len(pts) < 2:
        return 0.1
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    d[d == 0] = np.inf
    return float(np.min(d)) if np.isfinite(d).any() else 0.1


def _line(ax, v, duration, effort, ok, key) -> None:
    order = np.argsort(v, kind="stable")
    v, duration, effort, ok = v[order], duration[order], effort[order], ok[order]
    ax.plot(v[ok], duration[ok], "o-", color="tab:blue", label="duration")
    ax.set_xlabel(key)
    ax.set_ylabel("duration [s]", color="tab:blue")
    floor = np.nanmin(duration) if ok.any() else 0.0
    _mark_failed(ax, v[~ok], np.full((~ok).sum(), floor))
    right = ax.twinx()
    right.plot(v[ok], effort[ok], "s--", color="tab:orange", label="effort integral")
    right.set_ylabel("effort integral [s]", color="tab:orange")
    lines = ax.get_legend_handles_labels()
    more = right.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="best", fontsize=8)


def _heat(fig, ax, sweep, rows, duration, ok) -> None:
    k1, k2 = sweep.keys
    n1, n2 = len(sweep.values[k1]), len(sweep.values[k2])
    grid = np.full((n1, n2), np.nan)
    failed = np.zeros((n1, n2), bool)
    for r, d, good in zip(rows, duration, ok, strict=True):
        i, j = divmod(r["case"], n2)
        grid[i, j] = d
        failed[i, j] = not good
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    if np.isfinite(grid).any():
        fig.colorbar(im, ax=ax, label="duration [s]")
    fi, fj = np.nonzero(failed)
    _mark_failed(ax, fj, fi)
    ax.set_xticks(range(n2), [_label(v) for v in sweep.values[k2]], rotation=30, ha="right",
                  fontsize=8)
    ax.set_yticks(range(n1), [_label(v) for v in sweep.values[k1]], fontsize=8)
    ax.set_xlabel(k2)
    ax.set_ylabel(k1)


def _cases(ax, cases, duration, ok) -> None:
    cases = np.asarray(cases)
    ax.plot(cases[ok], duration[ok], "o", color="tab:blue", label="duration")
    floor = np.nanmin(duration) if ok.any() else 0.0
    _mark_failed(ax, cases[~ok], np.full((~ok).sum(), floor))
    ax.set_xlabel("case")
    ax.set_ylabel("duration [s]")
    ax.legend(loc="best", fontsize=8)


def _label(v: Any) -> str:
    text = json.dumps(v, separators=(",", ":"))
    return text if len(text) <= 28 else text[:25] + "..."


__all__ = ["picture_kind", "write_figure"]
