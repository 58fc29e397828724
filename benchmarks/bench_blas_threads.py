"""IPOPT's linear algebra with one OpenBLAS thread against one per core.

Each case is a fresh process that plans a minimum-time motion with ``planner.plan``
(kernels from a kernel cache filled before the timed runs): the Chula 2 reference
scenario, and the PUMA 560 and the 12-joint chain of ``bench_first_plan.py``
(Hermite–Simpson, 50 intervals, between configurations at 30 % of each joint's
half-range either side of its middle). *One thread*: the planner's default
(:mod:`planner.threads`); *per core*: ``OPENBLAS_NUM_THREADS`` set to the number of
cores, which is what CasADi's OpenBLAS does by itself. The two alternate, so that
they meet the same load. Wall and CPU time (user + system of the process) of the
``plan`` call, and IPOPT's iterations.

Run ``python benchmarks/bench_blas_threads.py`` (``--no-write`` to only print; ``--reps``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_first_plan import PROBLEM
from results import machine, write_section

ROOT = Path(__file__).resolve().parents[1]

CASE = r'''
import json, sys, time, resource
INTERVALS = 50
''' + PROBLEM + r'''
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
c0, t0 = cpu(), time.perf_counter()
result = planner.plan(problem)
print(json.dumps({"success": result.success, "duration": result.duration,
                  "iterations": result.iterations, "wall": time.perf_counter() - t0,
                  "cpu": cpu() - c0}))
'''

ARMS = ("reference", "puma560", "chain12")


def run_case(arm: str, cache: Path, threads: int | None) -> dict:
    env = dict(os.environ, PLANNER_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    env.pop("OPENBLAS_NUM_THREADS", None)
    if threads is not None:
        env["OPENBLAS_NUM_THREADS"] = str(threads)
    proc = subprocess.run([sys.executable, "-c", CASE, arm, str(ROOT), ""], capture_output=True,
                          text=True, env=env, cwd=ROOT, timeout=3600)
    if proc.returncode != 0:
        raise RuntimeError(f"{arm}: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=2)
    parser.add_argument("--arms", default=",".join(ARMS))
    parser.add_argument("--no-write", action="store_true")
    args = parser.parse_args()
    header = machine(["casadi", "numpy"])
    cores = os.cpu_count() or 1
    cache = Path(tempfile.mkdtemp(prefix="bench_blas_"))
    variants = {"one thread (default)": None, f"per core ({cores})": cores}
    rows = []
    for arm in args.arms.split(","):
        run_case(arm, cache, None)  # fills the kernel cache, untimed
        runs = {label: [] for label in variants}
        for _ in range(args.reps):
            for label, threads in variants.items():
                runs[label].append(run_case(arm, cache, threads))
        one = statistics.median(r["wall"] for r in runs["one thread (default)"])
        for label, rs in runs.items():
            walls, cpus = [r["wall"] for r in rs], [r["cpu"] for r in rs]
            rows.append(f"| {arm} | {label} | {rs[0]['success']} | {rs[0]['duration']:.6f} | "
                        f"{rs[0]['iterations']} | {min(walls):.2f} / "
                        f"{statistics.median(walls):.2f} | {min(cpus):.2f} / "
                        f"{statistics.median(cpus):.2f} | "
                        f"{statistics.median(walls) / one:.2f} |")
            print(rows[-1], flush=True)
    end_load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    text = "\n".join([
        "## BLAS threads inside IPOPT (`benchmarks/bench_blas_threads.py`)", "", header, "",
        f"{args.reps} fresh processes per row, the two variants alternating; `planner.plan` "
        "of a minimum-time motion with the kernels cached (the Chula 2 reference "
        "scenario as shipped; the others Hermite–Simpson, 50 intervals). Wall and CPU "
        "(user + system) of the call, min / median [s]; the last column divides the "
        f"median wall by the one-thread median. Load average {end_load} at the end.", "",
        "| arm | OpenBLAS threads | success | duration [s] | iterations | wall [s] | "
        "CPU [s] | wall / one thread |",
        "|---|---|---|---:|---:|---:|---:|---:|", *rows])
    print(text)
    if not args.no_write:
        write_section("bench_blas_threads", text)


if __name__ == "__main__":
    main()
