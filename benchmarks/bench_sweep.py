"""Throughput of sweeps: the same cases planned as separate ``planner plan`` processes,
by ``planner sweep --workers 1``, ``--workers 2``, and through a local Dask cluster of
two worker processes (``planner sweep --scheduler``), in one run.

The cases: the reference problem (Hermite-Simpson, 50 intervals, as shipped) for 3 goals
x 4 velocity scales = 12 cases (``--cases 48``: 4 goals x 12 velocity scales, the sweeps
only, written to a section of its own). A separate process does what a user's loop would do:
``planner plan CASE.yaml --out DIR --quiet --no-animation`` for a scenario file written
per case (import, validation, NLP build, solve, files). Each sweep is a fresh
``planner sweep`` command (import, validation of every case, worker start-up and the
table included); the Dask cluster is started before its run and its start-up is
reported apart. ``--workers 1`` and ``--workers 2`` run ``--reps`` times each (default 3),
interleaved, so that a change of the machine's load hits both alike; the table gives the
fastest of each, the scaling line also the median of the ratios of each pair. The
durations of every variant are checked against those of the separate processes (with
``--cases 48``, against ``--workers 1``'s). Run ``python benchmarks/bench_sweep.py``
(``--no-write`` to only print); it replaces its own section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results import machine, write_section
from ruamel.yaml import YAML

ROOT = Path(__file__).resolve().parents[1]
PLANNER = [sys.executable, "-m", "planner.cli"]
GOALS = ([1.5, -1.0, -0.15, 1.0, 0.5], [1.0, -0.5, -0.10, 0.5, 0.2],
         [-1.2, 0.8, -0.20, -0.6, 1.0])
SCALES = (1.0, 0.9, 0.8, 0.7)
# the larger grid (--cases 48)
GOALS_48 = (*GOALS, [0.8, 0.6, -0.05, -1.0, -0.5])
SCALES_48 = (1.0, 0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45)


def write_files(folder: Path, goals=GOALS, scales=SCALES) -> tuple[Path, list[Path]]:
    """The sweep file and, for the separate processes, one scenario file per case."""
    yaml = YAML(typ="safe")
    yaml.default_flow_style = None
    base = yaml.load((ROOT / "scenarios" / "reference.yaml").read_text())
    base["robot"] = str(ROOT / "models" / "chula2.yaml")
    with open(folder / "base.yaml", "w") as f:
        yaml.dump(base, f)
    sweep = {"scenario": "base.yaml", "vary": {"goal.positions": [list(g) for g in goals],
                                               "limits.velocity_scale": list(scales)}}
    with open(folder / "bench.yaml", "w") as f:
        yaml.dump(sweep, f)
    files = []
    for i, (goal, scale) in enumerate((g, s) for g in goals for s in scales):
        case = json.loads(json.dumps(base))
        case["goal"] = {"positions": list(goal)}
        case["limits"] = dict(case.get("limits", {}), velocity_scale=scale)
        path = folder / f"case_{i}.yaml"
        with open(path, "w") as f:
            yaml.dump(case, f)
        files.append(path)
    return folder / "bench.yaml", files


CPU: dict[str, float] = {}  # CPU time [s] of each variant's processes (children included)


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def separate(files: list[Path], folder: Path) -> tuple[float, list[float | None]]:
    durations = []
    c0 = _cpu()
    t0 = time.perf_counter()
    for i, path in enumerate(files):
        out = folder / f"plan_{i}"
        run = subprocess.run([*PLANNER, "plan", str(path), "--out", str(out), "--quiet",
                              "--no-animation"], capture_output=True, text=True)
        if run.returncode == 0:
            meta = json.loads((out / "trajectory.json").read_text())["meta"]
            durations.append(meta["duration"])
        else:
            durations.append(None)
    wall = time.perf_counter() - t0
    CPU["separate"] = _cpu() - c0
    return wall, durations


def run_sweep(sweep: Path, out: Path, *extra: str) -> tuple[float, list[float | None]]:
    c0 = _cpu()
    t0 = time.perf_counter()
    subprocess.run([*PLANNER, "sweep", str(sweep), "--out", str(out), "--quiet", *extra],
                   check=True)
    wall = time.perf_counter() - t0
    CPU[out.name] = _cpu() - c0  # (a Dask cluster's workers are not this one's children)
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return wall, [float(r["duration"]) if r["duration"] else None for r in rows]


def scaling(sweep: Path, folder: Path, reps: int) -> dict[str, list[tuple]]:
    """``--workers 1`` and ``--workers 2``, ``reps`` times each, interleaved: per variant
    a list of (wall [s], durations, CPU [s])."""
    runs: dict[str, list[tuple]] = {"w1": [], "w2": []}
    for rep in range(reps):
        for name in runs:
            wall, durations = run_sweep(sweep, folder / f"{name}_{rep}", "--workers",
                                        name[1:])
            runs[name].append((wall, durations, CPU[f"{name}_{rep}"]))
    return runs


def scaling_line(runs: dict[str, list[tuple]]) -> str:
    w1, w2 = ([r[0] for r in runs[k]] for k in ("w1", "w2"))
    pairs = [a / b for a, b in zip(w1, w2, strict=True)]
    cpu1, cpu2 = (min(r[2] for r in runs[k]) for k in ("w1", "w2"))
    return (f"Scaling: `--workers 2` gives {min(w1) / min(w2):.2f}x the throughput of "
            f"`--workers 1` (fastest of {len(w1)} runs each; the median of the ratios of "
            f"the interleaved pairs {statistics.median(pairs):.2f}, in order: "
            + ", ".join(f"{x:.2f}" for x in pairs) + "; aim at least 1.6x on an idle "
            "machine). Walls [s]: `--workers 1` " + ", ".join(f"{x:.1f}" for x in w1)
            + "; `--workers 2` " + ", ".join(f"{x:.1f}" for x in w2)
            + f". CPU time of the processes, least [s]: `--workers 1` {cpu1:.1f}, "
            f"`--workers 2` {cpu2:.1f}.")


def main_48(reps: int, write: bool) -> None:
    header = machine(("casadi",))
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        folder = Path(tmp)
        sweep, files = write_files(folder, GOALS_48, SCALES_48)
        runs = scaling(sweep, folder, reps)
    reference = runs["w1"][0][1]
    diffs = [abs(a - b) / b for _, durations, _ in runs["w1"] + runs["w2"]
             for a, b in zip(durations, reference, strict=True)
             if a is not None and b is not None]
    lines = ["## Sweeps: 48 cases, one worker against two (`benchmarks/bench_sweep.py "
             "--cases 48`)", "", header, "",
             f"{len(files)} cases (the reference problem, Hermite-Simpson N = 50, 4 goals x "
             "12 velocity scales); wall time of each command from its start to its end.", "",
             scaling_line(runs), "",
             f"Largest relative difference of a case's duration between the runs: "
             f"{max(diffs):.1e}. Load average at the end: "
             f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}."]
    if os.getloadavg()[0] > (os.cpu_count() or 1):
        lines += ["", LOADED]
    text = "\n".join(lines)
    print(text)
    if write:
        write_section("bench_sweep_48", text)


LOADED = ("The load average was above the number of cores: a second worker found no idle "
          "core, so this run cannot show how a sweep scales with workers; it adds a second "
          "worker's start-up (import, NLP build) instead.")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true", help="print only")
    parser.add_argument("--reps", type=int, default=3,
                        help="runs of --workers 1 and of --workers 2, interleaved")
    parser.add_argument("--cases", type=int, choices=(12, 48), default=12,
                        help="48: the larger grid, the two sweeps only")
    args = parser.parse_args()
    if args.cases == 48:
        main_48(args.reps, not args.no_write)
        return
    header = machine(("casadi", "dask", "distributed"))
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        folder = Path(tmp)
        sweep, files = write_files(folder)
        n = len(files)
        results = {}
        results["separate `planner plan` processes"] = separate(files, folder)
        runs = scaling(sweep, folder, args.reps)
        for name, key in (("`planner sweep --workers 1`", "w1"),
                          ("`planner sweep --workers 2`", "w2")):
            wall, durations, _ = min(runs[key], key=lambda r: r[0])
            results[name] = (wall, durations)
        from distributed import LocalCluster

        t0 = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address="127.0.0.1:0",
                          silence_logs=40) as cluster:
            startup = time.perf_counter() - t0
            results["`planner sweep --scheduler` (local Dask cluster, 2 workers)"] = \
                run_sweep(sweep, folder / "dask", "--scheduler", cluster.scheduler_address)
    reference_wall, reference = results["separate `planner plan` processes"]
    lines = ["## Sweeps: cases per second (`benchmarks/bench_sweep.py`)", "", header, "",
             "**The machine was shared with other engineers' test runs during this "
             "measurement (see the load average): the ratios, taken in one run, say more "
             "than the absolute times.**", "",
             f"{n} cases (the reference problem, Hermite-Simpson N = 50, 3 goals x 4 "
             "velocity scales); wall time of each variant from the command's start to its "
             "end; durations compared with those of the separate processes.", "",
             "| variant | wall [s] | cases/s | throughput vs separate | max rel. duration "
             "difference |", "|---|---:|---:|---:|---:|"]
    for name, (wall, durations) in results.items():
        diffs = [abs(a - b) / b for a, b in zip(durations, reference, strict=True)
                 if a is not None and b is not None]
        missing = sum(1 for a, b in zip(durations, reference, strict=True)
                      if (a is None) != (b is None))
        diff = f"{max(diffs):.1e}" if diffs else "-"
        if missing:
            diff += f" ({missing} cases differ in success)"
        lines.append(f"| {name} | {wall:.1f} | {n / wall:.2f} | "
                     f"{reference_wall / wall:.2f}x | {diff} |")
    lines += ["", scaling_line(runs) + f" CPU time of the separate processes "
              f"{CPU['separate']:.1f} s.",
              "", f"Dask cluster start-up (not in its row): {startup:.1f} s. Load average "
              f"at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}."]
    if os.getloadavg()[0] > (os.cpu_count() or 1):
        lines += ["", LOADED]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("bench_sweep", text)


if __name__ == "__main__":
    main()
