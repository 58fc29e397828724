"""The trajectory files: CSV, JSON (a ROS JointTrajectory with a ``meta`` object), NPZ.

Formats (``docs/output-formats.md`` describes every field):

- ``trajectory.csv``: header ``t, pos_<joint>..., vel_<joint>..., acc_<joint>...,
  effort_<joint>...`` in model order, then one row per sample, SI units.
- ``trajectory.json``: ``joint_names``, ``points`` (each with ``time_from_start``
  ``{"sec", "nanosec"}``, ``positions``, ``velocities``, ``accelerations``, ``effort``)
  and ``meta``.
- ``trajectory.npz``: arrays ``t`` (N,), ``q``, ``qd``, ``qdd``, ``tau`` (N, n),
  ``joint_names`` (n,), ``node_times`` and the limits in force.

With a jerk or effort-rate limit in force, every JSON point also has ``jerks`` (and
``effort_rates`` when an effort-rate limit is in force) and the NPZ the arrays ``jerk``
(and ``effort_rate``) (N, n) with ``jerk_limit`` (and ``effort_rate_limit``) (n,).

Floats are written with the shortest text that reads back to the same double. At most
:data:`MAX_ROWS` samples are written. :func:`read_trajectory_json` is the one reader of
``trajectory.json`` (the API's and ``planner view``'s).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from planner.errors import InputError
from planner.limits import Limits
from planner.problem import MAX_ROWS
from planner.trajectory import Samples

CSV_PREFIXES = ("pos", "vel", "acc", "effort")
JSON_FIELDS = ("positions", "velocities", "accelerations", "effort")


def rows_problem(duration: float, rate: float) -> str | None:
    """Why ``duration`` [s] sampled at ``rate`` [1/s] gives too many rows, or None."""
    rows = duration * rate
    if rows <= MAX_ROWS:
        return None
    return (f"duration x output rate gives {rows:.3g} rows ({duration:.6g} s at {rate:g} "
            f"samples per second); at most {MAX_ROWS} are written")


def csv_header(joint_names: tuple[str, ...]) -> list[str]:
    """The CSV columns: t, then pos_, vel_, acc_, effort_ per joint in model order."""
    return ["t"] + [f"{p}_{j}" for p in CSV_PREFIXES for j in joint_names]


def write_csv(path: Path, samples: Samples, joint_names: tuple[str, ...]) -> None:
    """Write samples (times (N,), arrays (N, n)) as CSV rows."""
    table = np.hstack([samples.t[:, None], samples.q, samples.qd, samples.qdd, samples.tau])
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write(",".join(csv_header(joint_names)) + "\n")
        for row in table.tolist():
            f.write(",".join(map(repr, row)) + "\n")


def time_from_start(t: float) -> dict[str, int]:
    """A time [s] >= 0 as ROS ``{"sec": int, "nanosec": int}``, nanosec in [0, 1e9)."""
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def trajectory_document(samples: Samples, joint_names: tuple[str, ...],
                        meta: dict[str, Any],
                        extra: dict[str, np.ndarray] | None = None) -> dict[str, Any]:
    """The JSON document: a ROS JointTrajectory shape plus ``meta``; ``extra`` adds
    fields to every point ({'jerks': (N, n) array}, say)."""
    points = []
    for k in range(samples.t.shape[0]):
        points.append({
            "time_from_start": time_from_start(float(samples.t[k])),
            "positions": samples.q[k].tolist(),
            "velocities": samples.qd[k].tolist(),
            "accelerations": samples.qdd[k].tolist(),
            "effort": samples.tau[k].tolist(),
            **{name: values[k].tolist() for name, values in (extra or {}).items()},
        })
    return {"joint_names": list(joint_names), "points": points, "meta": plain(meta)}


def write_json(path: Path, document: dict[str, Any]) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(document, f, indent=1, allow_nan=False)
        f.write("\n")


def write_npz(path: Path, samples: Samples, joint_names: tuple[str, ...], limits: Limits,
              node_times: np.ndarray, extra: dict[str, np.ndarray] | None = None) -> None:
    """Samples, joint names, node times [s] and the limits in force as numpy arrays;
    ``extra``: further arrays by name (the jerk and effort rate of jerk-limited plans,
    with their limits ``jerk_limit``, ``effort_rate_limit``)."""
    rates = {f"{k}_limit": getattr(limits, k) for k in ("jerk", "effort_rate")
             if getattr(limits, k, None) is not None}
    with open(path, "wb") as f:
        np.savez(f, t=samples.t, q=samples.q, qd=samples.qd, qdd=samples.qdd, tau=samples.tau,
                 joint_names=np.array(joint_names), node_times=np.asarray(node_times),
                 lower=limits.lower, upper=limits.upper, velocity=limits.velocity,
                 acceleration=limits.acceleration, effort=limits.effort, **rates,
                 **(extra or {}))


def plain(value: Any) -> Any:
    """``value`` with numpy types made plain Python and non-finite floats made None."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return x if math.isfinite(x) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


# -- reading ---------------------------------------------------------------------------

def read_trajectory_json(path: str | Path) -> dict[str, Any]:
    """Read a ``trajectory.json``.

    ``time_from_start`` may be ROS ``{"sec", "nanosec"}`` or a number of seconds. Every
    point needs a time and one position per joint, finite; times must increase. The
    velocities, accelerations and efforts of a point that lacks them (or gives the wrong
    number of entries) are NaN.

    Returns:
        {'joint_names': tuple of str, 't': (N,) [s] as written, 'positions',
        'velocities', 'accelerations', 'effort': (N, n) arrays in the file's joint order,
        'meta': dict ({} when absent or not an object), 'path': Path}.

    Raises:
        InputError: the file is missing, is not JSON, or is not a trajectory; the message
            names the file (and the line for JSON syntax) and the field.
    """
    path = Path(path)
    file = str(path)
    doc = _read_json_object(path)
    for key in ("joint_names", "points"):
        if key not in doc:
            raise InputError(f"required field '{key}' is missing", file=file, key=key)
    if not isinstance(doc["joint_names"], list):
        raise InputError("must be a list of joint names", file=file, key="joint_names")
    names = tuple(str(n) for n in doc["joint_names"])
    points = doc["points"]
    if not isinstance(points, list) or not points:
        raise InputError("must list at least one point", file=file, key="points")
    n, count = len(names), len(points)
    t = np.empty(count)
    out = {f: np.full((count, n), np.nan) for f in JSON_FIELDS}
    for k, p in enumerate(points):
        try:
            t[k] = _seconds(p["time_from_start"])
            row = p["positions"]
            if not isinstance(row, list) or len(row) != n:
                raise ValueError(f"positions must list {n} numbers, one per joint")
            out["positions"][k] = np.array(row, float)
            for field in JSON_FIELDS[1:]:  # optional: used when complete
                if isinstance(p.get(field), list) and len(p[field]) == n:
                    out[field][k] = np.array(p[field], float)
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as exc:
            what = f"'{exc.args[0]}' is missing" if isinstance(exc, KeyError) else str(exc)
            raise InputError(f"malformed points: point {k}: {what}", file=file,
                             key=f"points[{k}]") from None
    if not np.all(np.isfinite(out["positions"])) or not np.all(np.isfinite(t)):
        raise InputError("malformed points: every point needs finite positions and a finite "
                         "time", file=file, key="points")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(f"time_from_start must increase; point {k} does not",
                         file=file, key=f"points[{k}].time_from_start")
    meta = doc.get("meta")
    return {"joint_names": names, "t": t, **out,
            "meta": meta if isinstance(meta, dict) else {}, "path": path}


def _read_json_object(path: Path) -> dict[str, Any]:
    """The JSON object in ``path``; InputError if missing, unreadable or not an object."""
    file = str(path)
    if not path.is_file():
        raise InputError("file not found" if not path.exists() else "is not a file", file=file)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"is not a trajectory JSON file (it is not valid JSON: {exc.msg})",
                         file=file, line=exc.lineno, column=exc.colno) from None
    except RecursionError:
        raise InputError("is not a trajectory JSON file: nested too deeply", file=file) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot be read ({exc})", file=file) from None
    if not isinstance(doc, dict):
        raise InputError("must hold a JSON object with joint_names and points", file=file)
    return doc


def _seconds(value: Any) -> float:
    """A ``time_from_start``: {"sec", "nanosec"} or a number of seconds."""
    if isinstance(value, dict):
        return float(value["sec"]) + 1e-9 * float(value.get("nanosec", 0))
    if isinstance(value, bool):
        raise TypeError("a time cannot be true or false")
    return float(value)


__all__ = ["MAX_ROWS", "csv_header", "plain", "read_trajectory_json", "rows_problem",
           "time_from_start",
           "trajectory_document", "write_csv", "write_json", "write_npz"]
