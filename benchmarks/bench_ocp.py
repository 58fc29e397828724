"""Minimum-time collocation on the reference problem and its twin without acceleration
limits: both schemes at N = 25, 50, 100, 200; durations against the mesh-converged value
and TOPPRA along the straight line; cold and warm build and solve times; what each
ingredient of the transcription is worth.

Run ``python benchmarks/bench_ocp.py`` (``--no-write`` to only print); it replaces its own
section of ``benchmarks/RESULTS.md``. Every case runs in a fresh process: the first solve
there is the cold one (NLP built, kernels loaded from the disk cache), the next ones reuse
the built NLP (warm; median of the repeats). Times are wall-clock; the verification
(integration error, checks) is excluded from them and timed apart.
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

import numpy as np
from results import machine, write_section

ROOT = Path(__file__).resolve().parents[1]
MODELS = {"reference": "chula2", "twin (no acceleration limits)": "chula2_no_accel_limits"}
SCHEMES = ("hermite_simpson", "trapezoidal")
MESHES = (25, 50, 100, 200)
CONVERGED = 400
Q_START = np.zeros(5)
Q_GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])


def worker(model: str, scheme: str, n: int, reps: int, sets: list[str], plain: bool) -> dict:
    """One case in this process: a cold solve, then ``reps`` warm ones."""
    from planner.collocation import solve
    from planner.io import load_robot
    from planner.problem import CollocationOptions, JointTarget, Problem

    robot = load_robot(ROOT / "models" / f"{model}.yaml")
    if plain:
        from ocp_plain import plain_hermite_simpson

        out = plain_hermite_simpson(robot, Q_START, Q_GOAL, n)
        out["total"] = out["build"] + out["solve"]
        return out
    changes = {}
    for item in sets:
        key, value = item.split("=")
        kind = type(getattr(CollocationOptions(), key))
        changes[key] = bool(int(value)) if kind is bool else kind(value)
    problem = Problem(robot, JointTarget(Q_START), JointTarget(Q_GOAL),
                      collocation=CollocationOptions(scheme=scheme, intervals=n, **changes))
    runs = []
    for _ in range(reps + 1):
        t0 = time.perf_counter()
        r = solve(problem)
        wall = time.perf_counter() - t0 - r.verification.get("time", 0.0)
        runs.append((wall, r))
    cold, r = runs[0]
    warm = float(np.median([w for w, _ in runs[1:]])) if reps else None
    return {"success": r.success, "duration": r.duration, "iterations": r.iterations,
            "build": runs[0][1].build_time, "cold": cold, "warm": warm,
            "usage20": r.limit_usage.worst if r.limit_usage else None,
            "usage40": r.verification.get("worst_limit_usage"),
            "resolves": sum("limits between points: round" in x for x in r.notes),
            "verify": r.verification.get("time"), "notes": r.notes}


def run(model, scheme, n, reps=3, sets=(), plain=False, env=None) -> dict:
    cmd = [sys.executable, __file__, "--one", model, scheme, str(n), "--reps", str(reps)]
    for s in sets:
        cmd += ["--set", s]
    if plain:
        cmd.append("--plain")
    full_env = dict(os.environ, **(env or {}))
    full_env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "benchmarks"),
                                              full_env.get("PYTHONPATH", "")])
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=full_env,
                         timeout=580)
    return json.loads(out.stdout.strip().splitlines()[-1])


def toppra_baseline(model: str) -> tuple[float, float]:
    from planner.io import load_robot
    from planner.limits import Limits
    from planner.retime import straight_line

    robot = load_robot(ROOT / "models" / f"{model}.yaml")
    straight_line(robot, Q_START, Q_GOAL, Limits.from_model(robot.model))  # warm up
    t0 = time.perf_counter()
    r = straight_line(robot, Q_START, Q_GOAL, Limits.from_model(robot.model))
    return r.trajectory.duration, time.perf_counter() - t0


def fmt(x, spec=".3f"):
    return "–" if x is None else format(x, spec)


def report(args) -> str:
    about = machine(("casadi", "numpy", "scipy", "toppra"), ", IPOPT 3.14 with MUMPS (casadi's)")
    lines = ["## Minimum-time collocation (`benchmarks/bench_ocp.py`)", "", about, ""]
    with tempfile.TemporaryDirectory() as tmp:
        fresh = {s: run("chula2", s, 25, reps=0, env={"PLANNER_CACHE_DIR": tmp})
                 for s in SCHEMES}
    lines += ["Kernels compiled into an empty disk cache (first run on a machine): build "
              + ", ".join(f"{s} {fresh[s]['build']:.2f} s" for s in SCHEMES)
              + " (code generation and gcc -O1, once per model and scheme); every later "
              "process loads the library from the cache.", ""]
    table = {}
    for label, model in MODELS.items():
        base, base_time = toppra_baseline(model)
        conv = {s: run(model, s, CONVERGED, reps=0)["duration"] for s in SCHEMES}
        ref = conv["hermite_simpson"]
        lines += [f"### {label}: `models/{model}.yaml`", "",
                  f"TOPPRA along the straight joint line: {base:.6f} s ({1000 * base_time:.0f} "
                  f"ms). Mesh-converged duration (Hermite–Simpson, N = {CONVERGED}): "
                  f"{ref:.6f} s (trapezoidal, N = {CONVERGED}: {conv['trapezoidal']:.6f} s).",
                  "", "| scheme | N | duration [s] | vs converged | / TOPPRA | iterations | "
                  "re-solves | cold build [s] | cold build+solve [s] | warm solve [s] | "
                  "worst usage (20/int.) | verify [s] |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for scheme in SCHEMES:
            for n in MESHES:
                r = run(model, scheme, n, reps=args.reps)
                table[model, scheme, n] = (r, ref)
                ok = "" if r["success"] else " (failed)"
                lines.append(
                    f"| {scheme}{ok} | {n} | {r['duration']:.6f} | "
                    f"{100 * (r['duration'] / ref - 1):+.3f} % | {r['duration'] / base:.4f} | "
                    f"{r['iterations']} | {r['resolves']} | {r['build']:.3f} | "
                    f"{r['cold']:.3f} | {fmt(r['warm'])} | {fmt(r['usage20'], '.4f')} | "
                    f"{fmt(r['verify'])} |")
                print(lines[-1], flush=True)
        lines.append("")
    lines += targets(table)
    lines += ["### What each ingredient is worth (N = 100, warm solve, median)", "",
              "| variant | model | scheme | duration [s] | iterations | re-solves | "
              "warm solve [s] | cold build+solve [s] |", "|---|---|---|---:|---:|---:|---:|---:|"]
    variants = [("planner (all of the below)", {}, None, False),
                ("kernels in CasADi's virtual machine, not compiled", {},
                 {"PLANNER_NO_COMPILE": "1"}, False),
                ("objective not scaled at the guess", {"scale_objective=0"}, None, False),
                ("no interior (Bernstein) bounds: re-solves only", {"interior_bounds=0"},
                 None, False),
                ("no regularisation (weight 0)", {"regularization=0"}, None, False)]
    for label, model in MODELS.items():
        for scheme in SCHEMES:
            for name, sets, env, _ in variants:
                r = run(model, scheme, 100, reps=args.reps, sets=sorted(sets), env=env)
                lines.append(f"| {name} | {label} | {scheme} | {r['duration']:.6f} | "
                             f"{r['iterations']} | {r['resolves']} | {fmt(r['warm'])} | "
                             f"{r['cold']:.3f} |")
                print(lines[-1], flush=True)
        for n in (100, 200):
            r = run(model, "hermite_simpson", n, plain=True)
            status = "" if r["status"] == "Solve_Succeeded" else f" (IPOPT: {r['status']})"
            lines.append(f"| plain transcription (`benchmarks/ocp_plain.py`), N = {n}{status}; "
                         f"its worst usage between points {r['usage20']:.3f} | {label} | "
                         f"hermite_simpson | {r['duration']:.6f} | {r['iterations']} | – | – "
                         f"| {r['total']:.3f} |")
            print(lines[-1], flush=True)
    lines += ["", "Cold: the first solve in a fresh process (NLP built; kernels from the disk "
              "cache). Warm: the same problem solved again in that process (NLP reused; only "
              "numbers change). Re-solves: warm re-solves after the check between points "
              "tightened bounds. The plain transcription has no check between points, so "
              "its solution may break limits between them."]
    return "\n".join(lines) + "\n"


def targets(table: dict) -> list[str]:
    """The targets (build + solve under 0.3 s at N = 100 and 1 s at N = 200 on both
    problems, durations within 0.1 % of the mesh-converged value), case by case."""
    out = ["### Against the targets", ""]
    for scheme in SCHEMES:
        for n, limit in ((100, 0.3), (200, 1.0)):
            parts, met = [], True
            for label, model in MODELS.items():
                r, ref = table[model, scheme, n]
                dev = abs(r["duration"] / ref - 1)
                met &= r["cold"] < limit and dev < 1e-3 and r["success"]
                parts.append(f"{label.split(' ')[0]} {r['cold']:.2f} s cold, "
                             f"{fmt(r['warm'], '.2f')} s warm, {100 * dev:.3f} %")
            verdict = "met" if met else "missed"
            out.append(f"- {scheme}, N = {n}, under {limit:g} s and within 0.1 %: {verdict} "
                       f"({'; '.join(parts)}).")
    return out + [""]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--no-write", action="store_true", help="print only")
    p.add_argument("--reps", type=int, default=3, help="warm solves per case")
    p.add_argument("--one", nargs=3, metavar=("MODEL", "SCHEME", "N"), help=argparse.SUPPRESS)
    p.add_argument("--set", action="append", default=[], help=argparse.SUPPRESS)
    p.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.one:
        model, scheme, n = args.one
        print(json.dumps(worker(model, scheme, int(n), args.reps, args.set, args.plain)))
        return
    text = report(args)
    print(text)
    if not args.no_write:
        write_section("bench_ocp", text)


if __name__ == "__main__":
    main()
