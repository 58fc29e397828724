"""The sweep's table ``results.csv``: one row per case, rewritten atomically.

Columns: ``case``, one column per varied key (its value as compact JSON), then
``success`` (``true``/``false``), ``status``, ``duration`` [s], ``effort_integral`` [s],
``worst_usage`` [-], ``solve_time`` [s], ``message``. A varied key's column is named by
the dotted key, except a key that is itself one of those names (``duration``, the
scenario's fixed duration): its column is ``vary.<key>`` (see :func:`key_column`).
Numbers are written in full precision (``repr``); a quantity a failed case does not have
is empty. Rows are sorted by case. Each write goes to a temporary file in the same folder
that then replaces the table, so the file on disk is always a complete table, whatever
stops the sweep.
Beside it, ``sweep.json`` records what the rows were computed from (a fingerprint of
the base scenario, its models, the mode and the overrides), so that a rerun reuses only
rows of the same sweep.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from planner.errors import InputError
from planner.io.files import atomic_write
from planner.sweeps.worker import ROW_FIELDS

TABLE = "results.csv"
STAMP = "sweep.json"


OWN_COLUMNS = ("case", *ROW_FIELDS)  # the table's columns that are not varied keys
VARY_PREFIX = "vary."


def key_column(key: str) -> str:
    """The column of the varied ``key``: the dotted key, or ``vary.<key>`` when the key
    is the name of one of the table's own columns (:data:`OWN_COLUMNS`), as a sweep of
    ``duration`` is (``vary.duration`` is where the sweep file writes it)."""
    return VARY_PREFIX + key if key in OWN_COLUMNS else key


def columns(keys: tuple[str, ...] | list[str]) -> list[str]:
    """The table's header: ``case``, a column per varied key, the result columns."""
    return ["case", *(key_column(k) for k in keys), *ROW_FIELDS]


def format_row(index: int, values: list[str], row: dict[str, Any]) -> list[str]:
    out = [str(index), *values]
    for name in ROW_FIELDS:
        value = row.get(name)
        if name == "success":
            out.append("true" if value else "false")
        elif value is None:
            out.append("")
        elif isinstance(value, float):
            out.append(repr(value))
        else:
            out.append(str(value))
    return out


def parse_row(header: list[str], cells: list[str]) -> dict[str, Any]:
    """A row of the table as a dict by column name (a varied key's column is
    :func:`key_column`'s): case an int, success a bool, numbers floats (None when empty),
    the key columns as their JSON text."""
    rec = dict(zip(header, cells, strict=True))
    out: dict[str, Any] = dict(rec)
    out["case"] = int(rec["case"])
    out["success"] = rec["success"] == "true"
    for name in ("duration", "effort_integral", "worst_usage", "solve_time"):
        out[name] = float(rec[name]) if rec[name] != "" else None
    return out


def write_table(folder: Path, header: list[str], rows: dict[int, list[str]]) -> Path:
    """Replace ``folder/results.csv`` by ``rows`` (case -> cells), sorted by case."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for index in sorted(rows):
        writer.writerow(rows[index])
    return atomic_write(folder / TABLE, buffer.getvalue().encode("utf-8"))


def read_table(path: Path) -> tuple[list[str], list[dict[str, Any]]]:
    """The header and rows of a table written by :func:`write_table`."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        rows = [parse_row(header, cells) for cells in reader if cells]
    return header, rows


def previous_rows(folder: Path, header: list[str], fingerprint: str,
                  expected: dict[int, list[str]]) -> dict[int, list[str]]:
    """The rows of an earlier run of the same sweep in ``folder``, case -> cells.

    Args:
        header: this sweep's columns.
        fingerprint: this sweep's fingerprint (see :meth:`Sweep.fingerprint`).
        expected: case -> its key columns' JSON texts, for every case of this sweep.

    Raises:
        InputError: the folder holds the table of another sweep (other keys, values,
            base scenario, models or overrides).
    """
    table = folder / TABLE
    if not table.exists():
        return {}
    stamp = folder / STAMP
    where = str(table)
    advice = "remove it or choose another --out"
    try:
        recorded = json.loads(stamp.read_text(encoding="utf-8")).get("fingerprint")
    except (OSError, ValueError, AttributeError):
        recorded = None
    if recorded != fingerprint:
        raise InputError(f"was written by another sweep, or from another version of its "
                         f"base scenario, models or options; {advice}", file=where)
    try:
        with open(table, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            found = next(reader, [])
            if found != header:
                raise InputError(f"has the columns {', '.join(found)}, not those of this sweep "
                                 f"({', '.join(header)}); {advice}", file=where)
            rows = {}
            for line, cells in enumerate(reader, start=2):
                if not cells:
                    continue
                if len(cells) != len(header) or not cells[0].isdigit():
                    raise InputError(f"is not a table of this sweep; {advice}", file=where,
                                     line=line)
                index = int(cells[0])
                keys = cells[1:1 + len(expected.get(index, []))]
                if index not in expected or keys != expected[index]:
                    raise InputError(f"row of case {index} does not match this sweep's case "
                                     f"{index}; {advice}", file=where, line=line)
                rows[index] = cells
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"cannot be read ({exc}); {advice}", file=where) from None
    return rows


def write_stamp(folder: Path, fingerprint: str, sweep_file: str) -> None:
    doc = {"fingerprint": fingerprint, "sweep": sweep_file}
    atomic_write(folder / STAMP, (json.dumps(doc, indent=2) + "\n").encode("utf-8"))


__all__ = ["OWN_COLUMNS", "STAMP", "TABLE", "VARY_PREFIX", "columns",
           "key_column", "format_row", "parse_row",
           "previous_rows", "read_table", "write_stamp", "write_table"]
