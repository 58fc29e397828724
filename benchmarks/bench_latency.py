"""What a user waits for: whole ``planner plan`` and ``planner check`` processes on the
reference scenario, phase by phase, against a naive fresh-process script.

Run ``python benchmarks/bench_latency.py`` (``--no-write`` to only print, ``--reps N``,
default 5); it replaces its own section of ``benchmarks/RESULTS.md``. With
``--obstacles`` it times instead whole ``planner plan`` commands (every output file) of
the reference scenario with one sphere across its obstacle-free optimum and with that
sphere and two more away from the motion, against the scenario without obstacles, in
interleaved rounds, and replaces its section ``bench_latency_obstacles``. Every measurement is
a fresh process, timed from outside (wall clock, ``subprocess.run``), and the cases are
interleaved repetition by repetition so that a change of the machine's load hits them
alike; the table gives the minimum and the median over the repetitions. The phases of a
plan come from its own ``meta.timings`` (``trajectory.json``); "start and imports" is the
rest of the process's wall time (interpreter start, imports, argument parsing, printing,
exit). The naive script is the lean one a user would write: it imports CasADi, reads the
model with ``planner.io.load_robot`` for its dynamics, builds the same Hermite–Simpson NLP
in plain CasADi SX (``benchmarks/ocp_plain.py``, IPOPT's default options) and solves it
once, checking and writing nothing. The compiled kernels'
disk cache is warm (one untimed plan runs first).
"""

from __future__ import annotations

import argparse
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

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "reference.yaml"
PLANNER = [sys.executable, "-m", "planner.cli"]
PHASES = ("load", "build", "solve", "baseline", "write")
# the lean script a user would write: import, build the same NLP in plain CasADi, one
# IPOPT solve, nothing else (the planner only reads the model file for the dynamics)
NAIVE = """
import sys
sys.path.insert(0, {bench!r})
import numpy as np
from planner.io import load_robot
from ocp_plain import plain_hermite_simpson
out = plain_hermite_simpson(load_robot({model!r}), np.array({q0!r}), np.array({q1!r}),
                            {intervals!r}, check=False)
print(out["status"], out["duration"])
"""
IMPORTS = ("scipy.interpolate", "scipy.integrate", "matplotlib", "matplotlib.pyplot",
           "toppra", "meshcat")
PROBE = """
import sys, time
t0 = time.perf_counter()
import planner
print(time.perf_counter() - t0, ",".join(m for m in {mods!r} if m in sys.modules))
"""


# as a user runs it: Python caches the modules' bytecode (this machine's environment
# sets PYTHONDONTWRITEBYTECODE, which makes every process compile the planner's sources)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
CPU: list[float] = []  # CPU time [s] of the last timed process, its children included


def timed(cmd: list[str], **kw) -> tuple[float, subprocess.CompletedProcess]:
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=ENV, **kw)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU[:] = [r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime]
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr}")
    return wall, proc


def plan_case(out: Path, extra: list[str]) -> dict[str, float]:
    wall, _ = timed(PLANNER + ["plan", str(SCENARIO), "--out", str(out), "-q"] + extra)
    meta = json.loads((out / "trajectory.json").read_text())["meta"]
    phases = {k: float(meta["timings"].get(k) or 0.0) for k in PHASES}
    phases["start and imports"] = wall - sum(phases.values())
    phases["wall"] = wall
    phases["cpu"] = CPU[0]
    phases["duration"] = meta["duration"]
    return phases


def measure(reps: int) -> dict[str, list[dict[str, float]]]:
    runs: dict[str, list[dict[str, float]]] = {k: [] for k in (
        "plan", "plan --no-report --no-animation", "check", "naive", "python -c pass",
        "import planner")}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "ref"
        plan_case(out, [])  # warms the kernel cache and the file system cache
        for _ in range(reps):
            runs["plan"].append(plan_case(out, []))
            runs["plan --no-report --no-animation"].append(
                plan_case(Path(tmp) / "bare", ["--no-report", "--no-animation"]))
            wall, _ = timed(PLANNER + ["check", str(SCENARIO)])
            runs["check"].append({"wall": wall, "cpu": CPU[0]})
            wall, proc = timed([sys.executable, "-c", naive_script()])
            status, duration = proc.stdout.split()
            runs["naive"].append({"wall": wall, "duration": float(duration), "status": status,
                                  "cpu": CPU[0]})
            wall, _ = timed([sys.executable, "-c", "pass"])
            runs["python -c pass"].append({"wall": wall, "cpu": CPU[0]})
            wall, proc = timed([sys.executable, "-c", PROBE.format(mods=IMPORTS)])
            t_import, *mods = proc.stdout.split()
            runs["import planner"].append({"wall": wall, "import": float(t_import),
                                           "heavy": mods[0] if mods else "", "cpu": CPU[0]})
            print(" ".join(f"{k} {v[-1]['wall']:.3f}" for k, v in runs.items()), flush=True)
    return runs


def naive_script() -> str:
    """The lean script for the reference problem (its model, ends and node count)."""
    sys.path.insert(0, str(ROOT))
    from planner.io import load_scenario

    problem = load_scenario(SCENARIO)
    return NAIVE.format(bench=str(ROOT / "benchmarks"), model=problem.robot.model.source,
                        q0=[float(x) for x in problem.start.positions],
                        q1=[float(x) for x in problem.goal.positions],
                        intervals=problem.collocation.intervals)


def stat(values: list[float]) -> str:
    return f"{min(values):.3f} / {statistics.median(values):.3f}"


def imported_by(command: list[str]) -> str:
    """The heavy modules a command imports (``-X importtime`` of one run, with the
    children off (`PLANNER_NO_FORK=1`) so that one process does all the work)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-X", "importtime", "-m", "planner.cli"] + [
            a.replace("{out}", tmp) for a in command]
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT,
                              env=dict(ENV, PLANNER_NO_FORK="1"))
    names = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
             if line.startswith("import time:")}
    # a package counts when it or one of its modules was imported (-X importtime does
    # not print every package's own line)
    return ", ".join(m for m in IMPORTS if any(x == m or x.startswith(m + ".")
                                               for x in names)) or "none of them"


def report(runs: dict[str, list[dict[str, float]]], reps: int, load_start: str) -> str:
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    plan, naive = runs["plan"], runs["naive"]
    lines = [machine(["casadi", "numpy", "scipy", "matplotlib", "toppra", "meshcat"]), "",
             f"{reps} repetitions, interleaved; min / median [s] of each. Load average "
             f"{load_start} at the start and {load_end} at the end: the machine (2 cores) "
             "was shared with several other engineers' test runs, so single numbers move "
             "by a factor of up to two; compare within a row's repetitions and use the "
             "ratios. CPU: user + system time of the process and its children (a forked "
             "drawing child included), which the load inflates less than the wall clock. "
             "Bytecode caching on (as for a user).", "",
             "| process | wall [s] min / median | CPU [s] min / median | notes |",
             "|---|---:|---:|---|"]
    for name, rows in runs.items():
        note = ""
        if name == "naive":
            note = (f"the lean script: IPOPT {naive[0]['status']}, duration "
                    f"{naive[0]['duration']:.6f} s (IPOPT's defaults; no check, no outputs)")
        elif name.startswith("plan"):
            note = f"duration {rows[0]['duration']:.6f} s"
        elif name == "import planner":
            note = (f"import itself {stat([r['import'] for r in rows])} s; heavy modules "
                    f"imported: {rows[0]['heavy'] or 'none'}")
        lines.append(f"| `{name}` | {stat([r['wall'] for r in rows])} | "
                     f"{stat([r['cpu'] for r in rows])} | {note} |")
    lines += ["", "Phases of `planner plan` (from `meta.timings`), min / median [s]:", "",
              "| phase | plan | plan --no-report --no-animation |", "|---|---:|---:|"]
    bare = runs["plan --no-report --no-animation"]
    for phase in ("start and imports",) + PHASES:
        lines.append(f"| {phase} | {stat([r[phase] for r in plan])} | "
                     f"{stat([r[phase] for r in bare])} |")
    lines.append("")
    for name, rows, aim in (("`planner plan`", plan, 0.7),
                            ("`planner plan --no-report --no-animation`", bare, 0.5)):
        ratio = [p["wall"] / n["wall"] for p, n in zip(rows, naive, strict=True)]
        ratio_min = min(r["wall"] for r in rows) / min(r["wall"] for r in naive)
        lines += [f"{name} / lean script, per repetition: "
                  + ", ".join(f"{r:.2f}" for r in ratio)
                  + f" (median {statistics.median(ratio):.2f}; ratio of the minima "
                  f"{ratio_min:.2f}; aim at most {aim}); in CPU time, ratio of the minima "
                  f"{min(r['cpu'] for r in rows) / min(r['cpu'] for r in naive):.2f}.", ""]
    lines.append(imports_line())
    return "\n".join(lines) + "\n"


def imports_line() -> str:
    return ("Heavy modules imported (`-X importtime`, one run, the forked children off, "
            "so that one process does all the work; with them, `tests/test_lazy_imports.py` "
            "checks that the command itself imports no scipy, toppra or matplotlib): "
            "`planner check`: "
                 + imported_by(["check", str(SCENARIO)]) + "; `planner plan --no-report "
                 "--no-animation`: " + imported_by(
                     ["plan", str(SCENARIO), "--out", "{out}", "-q", "--no-report",
                      "--no-animation"]) + "; `planner plan`: " + imported_by(
                     ["plan", str(SCENARIO), "--out", "{out}", "-q"]) + ".")


# the obstacles of --obstacles: the first lies across the obstacle-free optimum, the
# others behind the base, away from the motion (benchmarks/bench_obstacles.py's)
BALL = "{center: [0.45, 0.25, 0.4], radius: 0.06, name: ball}"
FAR = ["{center: [-0.5, -0.5, 0.2], radius: 0.05, name: far0}",
       "{center: [-0.4, -0.5, 0.25], radius: 0.05, name: far1}"]
OBSTACLE_CASES = {"no obstacle": [], "1 sphere": [BALL], "3 spheres": [BALL, *FAR]}


def obstacle_scenario(folder: Path, label: str, obstacles: list[str]) -> Path:
    """The reference scenario with ``obstacles`` (YAML flow mappings), written to
    ``folder``."""
    text = SCENARIO.read_text().replace("../models/", str(ROOT / "models") + "/")
    if obstacles:
        text += "obstacles:\n" + "".join(f"  - {o}\n" for o in obstacles)
    path = folder / (label.replace(" ", "_") + ".yaml")
    path.write_text(text)
    return path


def measure_obstacles(reps: int) -> dict[str, list[dict[str, float]]]:
    runs: dict[str, list[dict[str, float]]] = {k: [] for k in OBSTACLE_CASES}
    with tempfile.TemporaryDirectory() as tmp:
        files = {k: obstacle_scenario(Path(tmp), k, v) for k, v in OBSTACLE_CASES.items()}
        for label, path in files.items():  # warms the kernel cache and the file system's
            timed(PLANNER + ["plan", str(path), "--out", str(Path(tmp) / label), "-q"])
        for _ in range(reps):
            for label, path in files.items():
                out = Path(tmp) / label
                wall, _ = timed(PLANNER + ["plan", str(path), "--out", str(out), "-q"])
                meta = json.loads((out / "trajectory.json").read_text())["meta"]
                runs[label].append({"wall": wall, "cpu": CPU[0], "duration": meta["duration"],
                                    "iterations": meta["solver"]["iterations"]})
            print(" ".join(f"{k} {v[-1]['wall']:.3f}" for k, v in runs.items()), flush=True)
    return runs


def report_obstacles(runs: dict[str, list[dict[str, float]]], reps: int,
                     load_start: str) -> str:
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    free = runs["no obstacle"]
    lines = [machine(["casadi", "numpy"]), "",
             f"Whole `planner plan` commands of `scenarios/reference.yaml` (Hermite-Simpson, "
             f"{50} intervals, every output file) with its obstacles, {reps} interleaved "
             f"rounds; load average {load_start} at the start and {load_end} at the end. "
             "CPU: user + system time of the command and its children. Ratios: per round, "
             "the command over the obstacle-free one of the same round.", "",
             "| scenario | wall [s] min / median | CPU [s] min / median | duration [s] | "
             "IPOPT iterations | wall ratio, median (per round) | CPU ratio of the minima |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for label, rows in runs.items():
        ratio = [r["wall"] / f["wall"] for r, f in zip(rows, free, strict=True)]
        cpu = min(r["cpu"] for r in rows) / min(f["cpu"] for f in free)
        lines.append(f"| {label} | {stat([r['wall'] for r in rows])} | "
                     f"{stat([r['cpu'] for r in rows])} | {rows[0]['duration']:.10f} | "
                     f"{rows[0]['iterations']} | {statistics.median(ratio):.2f} ("
                     + ", ".join(f"{x:.2f}" for x in ratio) + f") | {cpu:.2f} |")
    lines += ["", "The aims (issue 22): at most 2x for one sphere, 3x for three."]
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--no-write", action="store_true", help="print only")
    p.add_argument("--reps", type=int, default=5, help="repetitions of every process")
    p.add_argument("--obstacles", action="store_true",
                   help="whole plans with obstacles against the plan without")
    args = p.parse_args()
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    if args.obstacles:
        text = ("## Latency with obstacles: whole `planner plan` commands "
                "(`benchmarks/bench_latency.py --obstacles`)\n\n"
                + report_obstacles(measure_obstacles(args.reps), args.reps, load_start))
        print(text)
        if not args.no_write:
            write_section("bench_latency_obstacles", text)
        return
    text = ("## Latency: whole `planner plan` and `planner check` processes "
            "(`benchmarks/bench_latency.py`)\n\n" + report(measure(args.reps), args.reps,
                                                            load_start))
    print(text)
    if not args.no_write:
        write_section("bench_latency", text)


if __name__ == "__main__":
    main()
