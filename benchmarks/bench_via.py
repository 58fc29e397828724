"""Many via points: how the mesh refinement grows the mesh, and what it costs.

Each case is one fresh process that plans, on Chula 2 in minimum time (Hermite–Simpson,
kernels from the disk cache), ``scenarios/reference.yaml``'s motion through ``k`` via
points close together near the straight joint line between its start and goal: the
``i``-th at ``start + (goal - start) (i + 1) / (k + 1)``, moved by a seeded uniform
perturbation of up to ``noise`` times (1, 1, 0.1, 1, 1) [rad, rad, m, rad, rad] per
joint (kept inside the joint ranges), on ``2 (k + 1)`` intervals (2 per phase, the
fewest). It records the process's wall time, the planning call's, whether the plan
passed its certificate, the motion's duration, the mesh rounds, the intervals of each
mesh and the IPOPT iterations of each mesh (its first solve, then the re-solves of the
check between points).

``--before REV`` runs every case a second time with the code of commit ``REV`` (a
temporary git worktree), interleaved with this tree's runs, so that both meet the same
load. Run ``python benchmarks/bench_via.py`` (``--no-write`` to only print,
``--cases small`` for the 49-via-point case alone); it replaces its section of
``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results import code_trees, machine, write_section

ROOT = Path(__file__).resolve().parents[1]

# name: (via points, intervals, noise)
CASES = {"small": (49, 100, 0.1), "large": (199, 400, 0.1)}

CASE = r'''
import json, re, sys, time
import numpy as np
import planner
from planner.collocation.method import CollocationSolve
tree, k, intervals, noise, path = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), \
    float(sys.argv[4]), sys.argv[5]
a, b = np.zeros(5), np.array([1.5, -1.0, -0.15, 1.0, 0.5])
rng = np.random.default_rng(0)
span = np.array([1.0, 1.0, 0.1, 1.0, 1.0])
lo, hi = np.array([-9, -9, -0.25, -9, -9]), np.array([9, 9, 0.0, 9, 9])
pts = [np.clip(a + (b - a) * (i + 1) / (k + 1) + noise * span * rng.uniform(-1, 1, 5), lo, hi)
       for i in range(k)]
lines = [f"robot: {tree}/models/chula2.yaml", "objective: minimum_time",
         "start: {positions: [0, 0, 0, 0, 0]}",
         "goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}", "via:"]
lines += ["  - {positions: [" + ", ".join(f"{x:.6f}" for x in p) + "]}" for p in pts]
lines += ["method: collocation",
          f"collocation: {{scheme: hermite_simpson, intervals: {intervals}}}",
          "output: {rate: 100}"]
open(path, "w").write("\n".join(lines) + "\n")
problem = planner.load_scenario(path)
t0 = time.perf_counter()
solve = CollocationSolve(problem)
result = solve.run()
plan = time.perf_counter() - t0
sizes = [intervals] + [int(m.group(1)) for n in result.notes
                       for m in [re.search(r"^mesh: round \d+, \d+ -> (\d+) intervals", n)] if m]
v = result.verification or {}
print(json.dumps({"success": result.success, "status": str(result.status),
                  "duration": result.duration, "iterations": result.iterations,
                  "plan": plan, "intervals": result.intervals, "sizes": sizes,
                  "meshes": solve.meshes, "rounds": v.get("mesh", {}).get("refinements"),
                  "error": v.get("integration_error_relative"),
                  "capped": [n for n in result.notes if "stopped at" in n]}))
'''


def run_case(tree: Path, case: str, tmp: Path) -> dict:
    k, intervals, noise = CASES[case]
    env = dict(os.environ, PYTHONPATH=str(tree))
    path = tmp / f"{case}-{tree.name}.yaml"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CASE, str(tree), str(k), str(intervals),
                           str(noise), str(path)], capture_output=True, text=True, env=env,
                          cwd=tree, timeout=3600)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{case} in {tree}: {proc.stderr[-2000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["wall"] = wall
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", help="also run the cases with the code of this commit")
    parser.add_argument("--cases", default="small,large")
    parser.add_argument("--no-write", action="store_true")
    args = parser.parse_args()
    header = machine(["casadi", "numpy"])
    tmp = Path(tempfile.mkdtemp(prefix="bench_via_"))
    rows = []
    with code_trees(args.before, tmp) as trees:
        for case in args.cases.split(","):
            k, intervals, noise = CASES[case]
            for label, tree in trees.items():
                r = run_case(tree, case, tmp)
                iters = " ".join(str(m) for m in r["meshes"]).replace(" ", "")
                rows.append(
                    f"| {k} via, {intervals} intervals, noise {noise:g} | {label} | "
                    f"{r['success']} | {r['duration']:.6f} | {r['rounds']} | "
                    f"{' -> '.join(map(str, r['sizes']))} | {iters} | {r['iterations']} | "
                    f"{r['plan']:.1f} | {r['wall']:.1f} | {'yes' if r['capped'] else 'no'} |")
                print(rows[-1], flush=True)
    end_load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [
        "## Many via points: mesh refinement (`benchmarks/bench_via.py`)", "", header, "",
        "Each row is one fresh process: the reference motion of Chula 2 through k via "
        "points near the straight joint line (seeded perturbation of up to `noise` x "
        "(1, 1, 0.1, 1, 1) per joint), minimum time, Hermite–Simpson, 2 intervals per "
        "phase, accuracy 1e-3; kernels from the disk cache. Iterations per mesh: the "
        "first solve on the mesh, then the re-solves of the check between points. "
        f"Load average {end_load} at the end (2 cores shared with other work: times "
        "are noisy, iterations and intervals are the robust numbers).", "",
        "| case | code | certificate passed | duration [s] | rounds | intervals per mesh | "
        "IPOPT iterations per mesh | iterations | plan [s] | process [s] | round capped |",
        "|---|---|---|---:|---:|---|---|---:|---:|---:|---|", *rows,
    ]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("bench_via", text)


if __name__ == "__main__":
    main()
