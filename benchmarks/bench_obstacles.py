"""Obstacle avoidance cost: build + solve time of Chula 2's reference motion with 0, 1,
3 and 10 sphere obstacles and with the pillar (a capsule, benchmarks/scenarios), as
ratios to the obstacle-free plan in the same run; and the same one-sphere problem with
clearance constraints at the collocation points only, with its penetration between the
points measured at 1 kHz (exact distances).

The first sphere ('ball') lies across the obstacle-free optimum, so every case with
obstacles must go around it; the others lie away from the motion (their rows are in the
NLP but inactive). Each timed plan starts with the process's caches emptied
(``planner.caches.clear()``), so that it builds its NLP as a fresh process would; the
compiled kernel libraries, made once per machine, are compiled (or loaded) by an
untimed warm-up first. Each case is the median of REPEATS plans.

Each case runs in a fresh process that plans the obstacle-free reference REPEATS times
too, just before the case: the ratio is the case's median over the reference's, both
under the same load. ``--before REV`` runs every case a second time with the code of
commit ``REV`` (a temporary git worktree; this script, with ``planner`` imported from
that tree), interleaved with this tree's, so that both meet the same load; ``--cases``
picks cases (comma-separated labels of :data:`CASES`).

Run ``python benchmarks/bench_obstacles.py`` (``--no-write`` to only print); it replaces
its own section of ``benchmarks/RESULTS.md``. Run it once: the machine is shared.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from results import machine, write_section

import planner
from planner import caches
from planner.geometry import Clearances, Sphere, model_link_shapes
from planner.io import load_scenario

ROOT = Path(__file__).resolve().parents[1]
INTERVALS = 30
REPEATS = 3
PILLAR = ROOT / "benchmarks" / "scenarios" / "pillar.yaml"
BALL = Sphere((0.45, 0.25, 0.4), 0.06, name="ball")
# away from the motion: behind the base and high above it
FAR = [Sphere((-0.5 + 0.1 * k, -0.5, 0.2 + 0.05 * k), 0.05, name=f"far{k}") for k in range(9)]


def problem(obstacles, between: bool = True):
    p = load_scenario(ROOT / "scenarios" / "reference.yaml")
    options = dataclasses.replace(p.collocation, intervals=INTERVALS,
                                  clearance_between_points=between)
    return dataclasses.replace(p, collocation=options, obstacles=tuple(obstacles))


def timed(p):
    """The result and the median wall and CPU times [s] of REPEATS plans of ``p``, each
    from emptied caches (CPU: this process's, which the other jobs on the machine
    inflate less than the wall clock)."""
    walls, cpus = [], []
    for _ in range(REPEATS):
        caches.clear()
        t0, c0 = time.perf_counter(), time.process_time()
        result = planner.plan(p)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return result, statistics.median(walls), statistics.median(cpus)


def warm_up() -> None:
    """Compile (or load) the kernel libraries this benchmark uses, untimed: the
    dynamics', the spheres', the capsules' and the self pairs'."""
    for p in (problem([BALL]), planner.load_scenario(PILLAR)):
        options = dataclasses.replace(p.collocation, intervals=8, mesh_rounds=0,
                                      refine_rounds=0)
        planner.plan(dataclasses.replace(p, collocation=options))


def penetration_1khz(p, traj) -> float:
    """The smallest exact link-obstacle clearance sampled every millisecond [m]."""
    exact = Clearances(p.robot, p.obstacles, model_link_shapes(p.robot.model),
                       self_collision=False, smoothing=0.0)
    t = np.append(np.arange(0.0, traj.duration, 1e-3), traj.duration)
    return float(exact.batch(traj.q_poly(t)).min())


CASES = {  # label (without commas: --cases splits at them) -> the problem
    "1 sphere": lambda: problem([BALL]),
    "3 spheres": lambda: problem([BALL] + FAR[:2]),
    "10 spheres": lambda: problem([BALL] + FAR[:9]),
    "pillar (a capsule)": lambda: planner.load_scenario(PILLAR),
    "1 sphere at the points only": lambda: problem([BALL], between=False),
}


def run_case(label: str) -> dict:
    """One case in this process: the kernels warmed up, the reference planned REPEATS
    times, then the case (see the module's docstring)."""
    warm_up()
    base, base_time, base_cpu = timed(problem([]))
    p = CASES[label]()
    r, wall, cpu = timed(p)
    clearance = penetration_1khz(p, r.trajectory) if r.trajectory is not None else None
    return {"label": label, "success": r.success, "wall": wall, "reference": base_time,
            "cpu": cpu, "reference_cpu": base_cpu,
            "reference_iterations": base.iterations, "reference_duration": base.duration,
            "duration": r.trajectory.duration if r.trajectory is not None else None,
            "iterations": r.iterations, "clearance": clearance}


def in_process(tree: Path, label: str) -> dict:
    """:func:`run_case` in a fresh process with ``planner`` from ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    proc = subprocess.run([sys.executable, __file__, "--case", label], capture_output=True,
                          text=True, env=env, cwd=tree, timeout=3600)
    if proc.returncode != 0:
        raise RuntimeError(f"{label} in {tree}: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true")
    parser.add_argument("--before", help="also run the cases with the code of this commit")
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--case", help=argparse.SUPPRESS)  # one case, in this process
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(args.case)))
        return 0
    header = machine(["casadi", "numpy"])
    labels = [c for c in args.cases.split(",") if c]
    trees = {"this tree": ROOT}
    tmp = Path(tempfile.mkdtemp(prefix="bench_obstacles_"))
    if args.before:
        before = tmp / "before"
        subprocess.run(["git", "worktree", "add", "--detach", str(before), args.before],
                       cwd=ROOT, check=True, capture_output=True)
        trees = {f"before ({args.before})": before, "this tree": ROOT}
    rows = []
    try:
        for label in labels:
            for code, tree in trees.items():
                out = in_process(tree, label)
                rows.append((code, out))
                print(json.dumps({"code": code, **out}), flush=True)
    finally:
        if args.before:
            subprocess.run(["git", "worktree", "remove", "--force", str(tmp / "before")],
                           cwd=ROOT, capture_output=True)
    end_load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = ["## Obstacles (bench_obstacles.py)", "", header,
             "The machine is shared with other engineers' jobs (2 cores): compare the "
             "ratios, each measured in one process, not the seconds. Load average "
             f"{end_load} at the end.", "",
             f"Chula 2 reference motion, Hermite-Simpson, {INTERVALS} intervals; sphere 1 "
             "across the obstacle-free optimum, the others away from the motion. Wall: "
             f"median of {REPEATS} plans, each from emptied caches (NLP built anew), "
             "compiled kernels from the kernel cache. Each case runs in a fresh process "
             "that first plans the obstacle-free reference (20 IPOPT iterations, 0.6206 s) "
             f"{REPEATS} times: ratio = case / reference, both medians; the same for the "
             "process's CPU time.", "",
             "| obstacles | code | success | wall [s] (build + guess + solves) | reference "
             "[s] | ratio | CPU [s] | reference CPU [s] | CPU ratio | duration [s] | "
             "IPOPT iterations | min clearance at 1 kHz [mm] |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for code, r in rows:
        cl = "-" if r["clearance"] is None else f"{1000 * r['clearance']:.2f}"
        dur = "-" if r["duration"] is None else f"{r['duration']:.10f}"
        cpu = (f"{r['cpu']:.3g} | {r['reference_cpu']:.3g} | "
               f"{r['cpu'] / r['reference_cpu']:.2f}") if "cpu" in r else "- | - | -"
        lines.append(f"| {r['label']} | {code} | {r['success']} | {r['wall']:.3g} | "
                     f"{r['reference']:.3g} | {r['wall'] / r['reference']:.2f} | {cpu} | "
                     f"{dur} | {r['iterations']} | {cl} |")
    lines += ["", "A negative minimum clearance is a penetration: with constraints at the "
              "collocation points only, a link passes through the ball between points "
              "when the value is below zero; with the bound between points it keeps the "
              "5 mm margin."]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("bench_obstacles", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
