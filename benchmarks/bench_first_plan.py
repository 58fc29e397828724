"""The first plan of an arm the machine has never planned for, and where its time goes.

Each case is one fresh process that plans a minimum-time motion (Hermite–Simpson,
100 intervals, between two configurations at 30 % of each joint's half-range either side
of its middle) with an empty kernel cache (``PLANNER_CACHE_DIR`` a new folder): the
kernels are generated, compiled and loaded, the NLP built and solved, the check between
points run. Then a second fresh process plans the same motion with that cache
(*cached*). The reference, in the same run, is the Chula 2 reference scenario planned in a
fresh process with its kernels cached (the ratio column divides by it).

Arms: the PUMA 560 (``models/puma560.yaml``, 6 joints), the Panda (the URDF of
example-robot-data, a test dependency, to ``panda_link8``: 7 joints) when installed, and
a 12-joint revolute chain (the seeded random DH table of ``tests/random_chains.py``).
For each, the size of the C code of every kernel (with its derivatives) is recorded, and
which kernels a minimum-time plan compiles.

``--before REV`` runs every case a second time with the code of commit ``REV`` (a
temporary git worktree), interleaved with this tree's runs, so that both meet the same
load. Run ``python benchmarks/bench_first_plan.py`` (``--no-write`` to only print); it
replaces its section of ``benchmarks/RESULTS.md``.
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

# The problem of one case (sys.argv: arm, tree, Panda wrapper), with INTERVALS set
# before it; bench_blas_threads.py uses it too.
PROBLEM = r'''
import numpy as np
import planner
from planner.limits import Limits
from planner.problem import CollocationOptions, JointTarget, Problem
arm = sys.argv[1]
if arm == "reference":
    problem = planner.load_scenario(sys.argv[2] + "/scenarios/reference.yaml")
else:
    if arm == "chain12":
        sys.path.insert(0, sys.argv[2] + "/tests")
        from random_chains import random_dh_table
        from planner.dh import dh_model
        robot = planner.Robot(dh_model("chain12", random_dh_table(3, "R" * 12)))
    elif arm == "panda":
        robot = planner.load_robot(sys.argv[3])
    else:
        robot = planner.load_robot(sys.argv[2] + f"/models/{arm}.yaml")
    lim = Limits.from_model(robot.model)
    mid = np.where(np.isfinite(lim.lower + lim.upper), 0.5 * (lim.lower + lim.upper), 0.0)
    half = np.where(np.isfinite(lim.upper - lim.lower), 0.5 * (lim.upper - lim.lower), 3.0)
    problem = Problem(robot, JointTarget(mid - 0.3 * half), JointTarget(mid + 0.3 * half),
                      collocation=CollocationOptions(scheme="hermite_simpson", intervals=INTERVALS))
'''

CASE = r'''
import json, sys, time
t0 = time.perf_counter()
INTERVALS = 100
''' + PROBLEM + r'''
t1 = time.perf_counter()
result = planner.plan(problem)
t2 = time.perf_counter()
print(json.dumps({"success": result.success, "duration": result.duration,
                  "iterations": result.iterations, "plan": t2 - t1, "start": t1 - t0,
                  "notes": [n for n in result.notes if "kernel" in n]}))
'''

SIZES = r'''
import json, sys
import casadi as ca
import planner
from planner.collocation.nlp.blocks import local_derivatives
from planner.collocation.nlp.kernels import NAMES, build_kernels
arm = sys.argv[1]
if arm == "chain12":
    sys.path.insert(0, sys.argv[2] + "/tests")
    from random_chains import random_dh_table
    from planner.dh import dh_model
    model = dh_model("chain12", random_dh_table(3, "R" * 12))
elif arm == "panda":
    model = planner.load_robot(sys.argv[3]).model
else:
    model = planner.load_robot(sys.argv[2] + f"/models/{arm}.yaml").model
ker = build_kernels(model, "hermite_simpson")
out = {}
for name in NAMES:
    f = getattr(ker, name)
    der = local_derivatives(f)
    cg = ca.CodeGenerator("k.c", {"with_header": False})
    for g in (f, der.jac, der.hess):
        cg.add(g)
    out[name] = len(cg.dump())
print(json.dumps(out))
'''

# the kernels a minimum-time Hermite–Simpson plan between joint configurations uses
MINIMUM_TIME_KERNELS = ("point", "interval", "interior", "smooth")


def panda_urdf() -> str | None:
    """The Panda URDF of example-robot-data, or None when it is not installed."""
    import site

    for folder in site.getsitepackages():
        path = (Path(folder) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
                / "panda_description" / "urdf" / "panda.urdf")
        if path.exists():
            return str(path)
    return None


def panda_wrapper(tmp: Path) -> str | None:
    urdf = panda_urdf()
    if urdf is None:
        return None
    wrapper = tmp / "panda_link8.yaml"
    wrapper.write_text(f"urdf: {urdf}\ntip: panda_link8\nname: panda\n")
    return str(wrapper)


def run_case(tree: Path, arm: str, cache: Path, panda: str | None) -> dict:
    env = dict(os.environ, PLANNER_CACHE_DIR=str(cache), PYTHONPATH=str(tree))
    env.pop("PLANNER_NO_COMPILE", None)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CASE, arm, str(tree), panda or ""],
                          capture_output=True, text=True, env=env, cwd=tree, timeout=1800)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{arm} in {tree}: {proc.stderr[-2000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["wall"] = wall
    return out


def sizes(tree: Path, arm: str, panda: str | None) -> dict:
    proc = subprocess.run([sys.executable, "-c", SIZES, arm, str(tree), panda or ""],
                          capture_output=True, text=True, cwd=tree, timeout=600,
                          env=dict(os.environ, PYTHONPATH=str(tree)))
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", help="also run the cases with the code of this commit")
    parser.add_argument("--arms", default="puma560,panda,chain12")
    parser.add_argument("--no-write", action="store_true")
    args = parser.parse_args()
    header = machine(["casadi", "numpy"])
    tmp = Path(tempfile.mkdtemp(prefix="bench_first_plan_"))
    panda = panda_wrapper(tmp)
    arms = [a for a in args.arms.split(",") if a != "panda" or panda]
    rows, kernel_rows = [], []
    with code_trees(args.before, tmp) as trees:
        warm = tmp / "warm-cache"
        for tree in trees.values():  # the reference's kernels cached for every tree
            run_case(tree, "reference", warm, panda)
        for arm in arms:
            code = sizes(ROOT, arm, panda)
            total = sum(code.values())
            used = sum(code[k] for k in MINIMUM_TIME_KERNELS)
            kernel_rows.append(f"| {arm} | " + " | ".join(f"{code[k] / 1e3:.0f}" for k in code)
                               + f" | {total / 1e3:.0f} | {used / 1e3:.0f} |")
            for label, tree in trees.items():
                cache = tmp / f"cache-{arm}-{len(rows)}"
                ref = run_case(tree, "reference", warm, panda)
                first = run_case(tree, arm, cache, panda)
                cached = run_case(tree, arm, cache, panda)
                rows.append(
                    f"| {arm} | {label} | {first['success']} | {first['duration']:.6f} | "
                    f"{first['wall']:.1f} | {first['plan']:.1f} | {cached['wall']:.2f} | "
                    f"{ref['wall']:.2f} | {first['wall'] / ref['wall']:.1f} |")
                print(rows[-1], flush=True)
            kernel_names = list(code)
    end_load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [
        "## First plan of a new arm (`benchmarks/bench_first_plan.py`)", "", header, "",
        "Each cell is one fresh process: `planner.plan` of a minimum-time motion "
        "(Hermite–Simpson, 100 intervals) with an empty kernel cache (*first*: kernels "
        "generated, compiled, loaded; NLP built and solved; check between points), then "
        "again with that cache (*cached*). *Reference*: the Chula 2 reference scenario "
        "planned in a fresh process with its kernels cached, run just before each pair; "
        f"ratio = first / reference. Load average {end_load} at the end.", "",
        "| arm | code | success | duration [s] | first, process [s] | first, plan() [s] | "
        "cached, process [s] | reference, process [s] | first / reference |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|", *rows, "",
        "C code per kernel with its Jacobian and Hessian [kB] (Hermite–Simpson); a "
        "minimum-time plan compiles " + ", ".join(MINIMUM_TIME_KERNELS) + ":", "",
        "| arm | " + " | ".join(kernel_names) + " | all | minimum time |",
        "|---|" + "---:|" * (len(kernel_names) + 2), *kernel_rows,
    ]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("bench_first_plan", text)


if __name__ == "__main__":
    main()
