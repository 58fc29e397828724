"""Retiming time: the project's TOPPRA wrapper against toppra called directly with
Pinocchio's rnea, same path and gridpoints, in one run; and, when the collocation is in
the tree, what the straight-line TOPPRA timing does to it as a warm start.

Run ``python benchmarks/bench_retime.py`` (``--no-write`` to only print); it replaces its
own section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import toppra
import toppra.algorithm
import toppra.constraint as tc
from results import machine, write_section

from planner.io import load_robot
from planner.limits import Limits
from planner.pinocchio_model import to_pinocchio
from planner.problem import RetimeOptions
from planner.retime import retime_waypoints, straight_line
from planner.retime.coefficients import build_rows, compute_coefficients
from planner.retime.path import build_path, make_gridpoints
from planner.retime.profile import compose_trajectory, run_toppra

ROOT = Path(__file__).resolve().parents[1]
Q_START = np.zeros(5)
Q_GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])  # the collocation's reference problem


def cases():
    """(label, robot, waypoints (K, n), limits) of every timed case."""
    chula, puma = load_robot(ROOT / "models/chula2.yaml"), load_robot(ROOT / "models/puma560.yaml")
    out = []
    for robot in (chula, puma):
        limits = Limits.from_model(robot.model)
        rng = np.random.default_rng(7)
        mid, half = (limits.upper + limits.lower) / 2, (limits.upper - limits.lower) / 2
        curved = mid + half * rng.uniform(-0.35, 0.35, size=(5, robot.n))
        if robot is chula:
            line = np.vstack([Q_START, Q_GOAL])
            free = Limits(limits.lower, limits.upper, limits.velocity,
                          np.full(robot.n, np.inf), limits.effort)
            out += [("reference line", robot, line, limits),
                    ("reference line, no acceleration limits", robot, line, free)]
        else:
            out.append(("line", robot, curved[[0, -1]], limits))
        out.append(("5 seeded waypoints", robot, curved, limits))
    return out


def direct_toppra(robot, pm, knots, waypoints, limits, s):
    """toppra's own constraints, inverse dynamics by Pinocchio model ``pm``; returns the
    path speeds at the gridpoints."""
    data = pm.createData()
    pair = np.column_stack
    interp = tc.DiscretizationType.Interpolation
    constraints = [tc.JointVelocityConstraint(pair([-limits.velocity, limits.velocity])),
                   tc.JointTorqueConstraint(lambda q, v, a: pin.rnea(pm, data, q, v, a).copy(),
                                            pair([-limits.effort, limits.effort]),
                                            np.zeros(robot.n), discretization_scheme=interp)]
    if np.all(np.isfinite(limits.acceleration)):
        constraints.append(tc.JointAccelerationConstraint(
            pair([-limits.acceleration, limits.acceleration]), discretization_scheme=interp))
    instance = toppra.algorithm.TOPPRA(constraints, toppra.SplineInterpolator(knots, waypoints),
                                       gridpoints=s, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    return sd


def core_once(robot, waypoints, limits, count):
    """The wrapper's single-solve core: path, coefficients, rows, TOPPRA, trajectory."""
    path, _ = build_path(waypoints, limits, robot.joint_names)
    s = make_gridpoints(path, count)
    coef = compute_coefficients(robot, path, s)
    profile = run_toppra(path, s, build_rows(coef, limits, None), 0.0, 0.0)
    return compose_trajectory(robot, path, s, profile.x)


def interleaved_ms(fns: dict, repeats: int) -> tuple[dict, dict]:
    """Best wall time [ms] of each function, run in turn ``repeats`` times after one
    warm-up (casadi maps are built once per size), and each one's last output."""
    outputs = {k: fn() for k, fn in fns.items()}
    times = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            outputs[k] = fn()
            times[k].append(time.perf_counter() - t0)
    return {k: 1e3 * min(v) for k, v in times.items()}, outputs


def time_case(robot, pm, waypoints, limits, count: int, repeats: int) -> dict:
    path, _ = build_path(waypoints, limits, robot.joint_names)
    s = make_gridpoints(path, count)
    traj = core_once(robot, waypoints, limits, count)
    ms, out = interleaved_ms({
        "direct": lambda: direct_toppra(robot, pm, path.knots, path.waypoints, limits, s),
        "wrapper": lambda: retime_waypoints(robot, waypoints, limits,
                                            RetimeOptions(gridpoints=count)),
        "core": lambda: core_once(robot, waypoints, limits, count),
        "check": lambda: traj.limit_usage(limits)}, repeats)
    res = out["wrapper"]
    direct = compose_trajectory(robot, path, s, out["direct"] ** 2)  # its exact q(s(t))
    return dict(ms, gridpoints=count, solves=res.iterations, d_direct=direct.duration,
                d_wrap=res.duration, worst=res.verification["worst_limit_usage"],
                worst_direct=direct.limit_usage(limits).worst)


def bench(repeats: int) -> list[dict]:
    rows = []
    for label, robot, waypoints, limits in cases():
        pm, _ = to_pinocchio(robot.model)
        for count in (101, 401):
            rows.append(dict(robot=robot.name, path=label,
                             **time_case(robot, pm, waypoints, limits, count, repeats)))
            print(rows[-1], file=sys.stderr)
    return rows


def first_solve_iterations(log: str) -> str:
    """IPOPT's iteration count of the first solve in a log (later ones are re-solves)."""
    found = re.findall(r"Number of Iterations\.*: *(\d+)", log)
    return found[0] if found else ""


def warm_start(intervals=(50, 100), repeats: int = 3) -> list[str]:
    """Iterations and solve time of the collocation on its reference problem and the twin
    without acceleration limits, from its default guess and from the straight-line TOPPRA
    timing (best solve time of ``repeats``, the two guesses in turn)."""
    from planner.collocation import solve
    from planner.problem import CollocationOptions, JointTarget, Problem

    robot = load_robot(ROOT / "models/chula2.yaml")
    nominal = Limits.from_model(robot.model)
    twin = Limits(nominal.lower, nominal.upper, nominal.velocity, np.full(robot.n, np.inf),
                  nominal.effort)
    lines = ["| problem | scheme | intervals | guess | iterations (first solve) | "
             "solve time [s] | duration [s] | ratio to the baseline |",
             "|---|---|---:|---|---|---:|---:|---:|"]
    baselines = []
    tally = []  # per case: TOPPRA guess lower in (first-solve iterations, total, time)
    for name, limits in (("reference", nominal), ("twin, no acceleration limits", twin)):
        guess = straight_line(robot, Q_START, Q_GOAL, limits).trajectory
        baselines.append(f"{name}: {guess.duration:.6f} s")
        for scheme in ("hermite_simpson", "trapezoidal"):
            for n in intervals:
                problem = Problem(robot, JointTarget(Q_START), JointTarget(Q_GOAL), limits=limits,
                                  collocation=CollocationOptions(scheme=scheme, intervals=n))
                runs = {"default": [], "TOPPRA straight line": []}
                for _ in range(repeats):
                    for label, kw in (("default", {}), ("TOPPRA straight line",
                                                        {"guess": guess})):
                        runs[label].append(solve(problem, **kw))
                pair = []
                for label, results in runs.items():
                    r = results[-1]
                    best = min(x.solve_time for x in results)
                    pair.append((int(first_solve_iterations(r.log) or 0), r.iterations, best))
                    lines.append(f"| {name} | {scheme} | {n} | {label} | {r.iterations} "
                                 f"({first_solve_iterations(r.log)}) | {best:.3f} | "
                                 f"{r.duration:.6f} | {r.duration / guess.duration:.4f} |")
                tally.append([b < a for a, b in zip(pair[0], pair[1], strict=True)])
    return ["Collocation `solve(problem)` against `solve(problem, guess=straight_line(...)"
            ".trajectory)`; iterations are IPOPT's, summed over the collocation's own "
            "re-solves (limits between points), the first solve's in brackets; solve time "
            f"best of {repeats}. Baseline (`straight_line`, default gridpoints): "
            + "; ".join(baselines) + ".", ""] + lines + [
        "", "With the TOPPRA guess, of {} cases: fewer first-solve iterations in {}, fewer "
        "total iterations in {}, a shorter solve in {}.".format(
            len(tally), *(sum(t[k] for t in tally) for k in range(3)))]


def report(rows: list[dict], warm: list[str], repeats: int) -> str:
    out = ["## Retiming: wrapper against toppra with Pinocchio (`benchmarks/"
           "bench_retime.py`)", "", machine(("toppra", "casadi", "numpy", "scipy", "pin")), "",
           f"Best of {repeats} runs, interleaved, after one warm-up, all in one process (load "
           f"average {os.getloadavg()[0]:.1f} at the end). *direct*: toppra's "
           "JointVelocityConstraint, JointAccelerationConstraint and JointTorqueConstraint "
           "(Pinocchio rnea as inverse dynamics), interpolation discretisation, seidel solver, "
           "`compute_parameterization`, on the same spline and gridpoints. *wrapper*: "
           "`retime_waypoints`, all included: path, batched casadi coefficients, TOPPRA "
           "(re-solved with tightened limits until the dense check passes: *solves*), exact "
           "trajectory, dense check (41 samples per interval, both ends included) and result. "
           "*core*: the "
           "wrapper's first solve alone (path, coefficients, TOPPRA, trajectory); *check*: "
           "one dense check. Overhead = time / direct - 1. *dense worst usage*: the largest "
           "fraction of any limit on the dense grid, for the wrapper's result and for the exact "
           "trajectory q(s(t)) of the direct call's path speeds.", "",
           "| robot | path | gridpoints | direct [ms] | wrapper [ms] | overhead | core [ms] "
           "| core overhead | check [ms] | solves | duration direct / wrapper [s] | "
           "dense worst usage direct / wrapper |",
           "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in rows:
        out.append(
            f"| {r['robot']} | {r['path']} | {r['gridpoints']} | {r['direct']:.2f} | "
            f"{r['wrapper']:.2f} | {100 * (r['wrapper'] / r['direct'] - 1):+.0f} % | "
            f"{r['core']:.2f} | {100 * (r['core'] / r['direct'] - 1):+.0f} % | "
            f"{r['check']:.2f} | {r['solves']} | {r['d_direct']:.5f} / {r['d_wrap']:.5f} | "
            f"{r['worst_direct']:.6f} / {r['worst']:.6f} |")
    core = [r["core"] / r["direct"] - 1 for r in rows]
    full = [r["wrapper"] / r["direct"] - 1 for r in rows]
    def verdict(x: list[float]) -> str:
        met = "meets" if max(x) < 0.2 else "does NOT meet"
        return f"{met} it (from {100 * min(x):+.0f} % to {100 * max(x):+.0f} %)"

    out += ["", f"Aim, overhead under 20 %: the single-solve core {verdict(core)}; the full "
            f"wrapper {verdict(full)}: the dense check and the re-solve it triggers are "
            "the difference, work that the direct call does not do (its result is not "
            "checked between gridpoints).", "", "### Warm start of the collocation", ""]
    out += warm
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args(argv)
    text = report(bench(args.repeats), warm_start(), args.repeats)
    print(text)
    if not args.no_write:
        write_section("bench_retime", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
