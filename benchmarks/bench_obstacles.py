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

Run ``python benchmarks/bench_obstacles.py`` (``--no-write`` to only print); it replaces
its own section of ``benchmarks/RESULTS.md``. Run it once: the machine is shared.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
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
    """The result and the median wall time [s] of REPEATS plans of ``p``, each from
    emptied caches."""
    walls = []
    for _ in range(REPEATS):
        caches.clear()
        t0 = time.perf_counter()
        result = planner.plan(p)
        walls.append(time.perf_counter() - t0)
    return result, statistics.median(walls)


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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true")
    args = parser.parse_args(argv)
    header = machine(["casadi", "numpy"])
    warm_up()
    rows = []
    base, base_time = timed(problem([]))
    rows.append(("none (reference)", base, base_time, None))
    for count in (1, 3, 10):
        p = problem([BALL] + FAR[:count - 1])
        r, wall = timed(p)
        clearance = penetration_1khz(p, r.trajectory) if r.success else None
        rows.append((f"{count} sphere{'s' if count > 1 else ''}", r, wall, clearance))
    pillar = planner.load_scenario(PILLAR)
    assert pillar.collocation.intervals == INTERVALS
    r, wall = timed(pillar)
    rows.append(("pillar (a capsule)", r, wall,
                 penetration_1khz(pillar, r.trajectory) if r.success else None))
    p_pts = problem([BALL], between=False)
    r_pts, wall_pts = timed(p_pts)
    pen = penetration_1khz(p_pts, r_pts.trajectory) if r_pts.trajectory is not None else None
    rows.append(("1 sphere, points only", r_pts, wall_pts, pen))
    lines = ["## Obstacles (bench_obstacles.py)", "", header,
             "The machine is shared with other engineers' jobs (2 cores, 8 users): compare "
             "the ratios, measured in one run, not the seconds.", "",
             f"Chula 2 reference motion, Hermite-Simpson, {INTERVALS} intervals; sphere 1 "
             "across the obstacle-free optimum, the others away from the motion. Wall: "
             f"median of {REPEATS} plans, each from emptied caches (NLP built anew), "
             "compiled kernels from the kernel cache.", "",
             "| obstacles | success | wall [s] (build + guess + solves) | ratio | duration [s] | "
             "IPOPT iterations | min clearance at 1 kHz [mm] |", "|---|---|---|---|---|---|---|"]
    for label, r, wall, c in rows:
        cl = "-" if c is None else f"{1000 * c:.2f}"
        dur = f"{r.trajectory.duration:.4g}" if r.trajectory is not None else "-"
        lines.append(f"| {label} | {r.success} | {wall:.3g} | {wall / base_time:.2f} | {dur} | "
                     f"{r.iterations} | {cl} |")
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
