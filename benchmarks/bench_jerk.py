"""Jerk limits: solve time and duration against the plans without them, in one process,
and the same motion smoothed the dynamics-blind way (Ruckig) with its effort usage.

The collocation rows are ``planner.plan`` on the reference problem with jerk (and
effort-rate) limits as constraints of the one transcription, against the same call
without them; the retiming rows are the jerk-limited timing of a spline against TOPPRA's.

Run once: ``.venv/bin/python benchmarks/bench_jerk.py``; it replaces the ``bench_jerk``
section of RESULTS.md. Timings are wall times on a shared machine: compare the ratios.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import ruckig
from results import machine, write_section

import planner
from planner.jerk.usage import trajectory_jerk_usage
from planner.limits import Limits
from planner.retime import retime_waypoints
from planner.retime.jerk.timing import retime_jerk
from planner.retime.path import build_path

ROOT = Path(__file__).resolve().parent.parent
JERK = np.array([500.0, 800.0, 200.0, 2000.0, 2000.0])
GOAL = np.array([1.5, -1.0, -0.15, 1.0, 0.5])
SCENARIO_PAIRS = (("reference", "reference_jerk"), ("pick_and_place", "pick_and_place_jerk"),
                  ("retime", "retime_jerk"))
PATH = [np.zeros(5), [0.4, -0.6, -0.05, 0.2, 0.3], [1.0, -0.3, -0.12, 0.6, 0.6], GOAL]


def timed(fn):
    """``fn()`` and its wall time, with no remembered solution to start from (each call
    solves; ``planner.collocation.solutions`` would serve a problem planned before)."""
    planner.caches.clear("collocation.solutions")
    started = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - started


def ruckig_motion(robot, limits: Limits, q0, q1, rate: float = 1000.0):
    """Ruckig's time-optimal synchronised rest-to-rest motion (no dynamics), sampled."""
    n = robot.n
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.target_position = list(q0), list(q1)
    inp.max_velocity = list(limits.velocity)
    inp.max_acceleration = list(limits.acceleration)
    inp.max_jerk = list(JERK)
    traj = ruckig.Trajectory(n)
    ruckig.Ruckig(n).calculate(inp, traj)
    t = np.append(np.arange(0.0, traj.duration, 1.0 / rate), traj.duration)
    q, qd, qdd = (np.array(x) for x in zip(*(traj.at_time(tk) for tk in t), strict=True))
    tau = robot.rnea_batch(q, qd, qdd)
    return traj.duration, np.max(np.abs(tau), axis=0) / limits.effort


def main() -> None:
    header = machine(["casadi", "toppra", "ruckig"])
    robot = planner.load_robot(ROOT / "models" / "chula2.yaml")
    L = Limits.from_model(robot.model)
    scenario = planner.load_scenario(ROOT / "scenarios" / "reference.yaml")

    def with_limits(problem, N, scheme, jerk=JERK, rate=None):
        limits = dataclasses.replace(problem.limits, jerk=jerk, effort_rate=rate)
        return dataclasses.replace(problem, limits=limits, collocation=dataclasses.replace(
            problem.collocation, intervals=N, scheme=scheme))

    planner.plan(with_limits(scenario, 50, "hermite_simpson"))  # untimed: compiles kernels
    rows = []
    for N, scheme in ((50, "hermite_simpson"), (100, "hermite_simpson"), (50, "trapezoidal")):
        free = dataclasses.replace(scenario, collocation=dataclasses.replace(
            scenario.collocation, intervals=N, scheme=scheme))
        ref, t_ref = timed(lambda p=free: planner.plan(p))
        res, t_jerk = timed(lambda N=N, sc=scheme: planner.plan(with_limits(scenario, N, sc)))
        assert res.success, res.message
        rows.append((f"collocation, {scheme}", N, "jerk", res.duration, ref.duration,
                     res.iterations, res.intervals, t_jerk, t_ref))
        if N == 100:
            traj = res.trajectory
    usage = trajectory_jerk_usage(traj, JERK, np.ones(5))
    rate = np.round(0.6 * usage.peak["effort_rate"], 1)
    free = dataclasses.replace(scenario, collocation=dataclasses.replace(
        scenario.collocation, intervals=50))
    ref, t_ref = timed(lambda: planner.plan(free))
    # untimed: compiles the effort-rate rows' kernel (once per model, into the cache)
    planner.plan(with_limits(scenario, 50, "hermite_simpson", rate=rate))
    res, t_rate = timed(lambda: planner.plan(with_limits(scenario, 50, "hermite_simpson",
                                                         rate=rate)))
    assert res.success, res.message
    rows.append(("collocation, hermite_simpson", 50, "jerk + effort rate", res.duration,
                 ref.duration, res.iterations, res.intervals, t_rate, t_ref))
    L = Limits.from_model(robot.model)
    path, _ = build_path(np.vstack(PATH), L, robot.joint_names)
    top, t_top = timed(lambda: retime_waypoints(robot, np.vstack(PATH), L))
    for N in (50, 100):
        (_, st), t_rj = timed(lambda N=N: retime_jerk(
            robot, path, L.lower, L.upper, L.velocity, L.acceleration, L.effort, JERK,
            intervals=N))
        rows.append(("retime (3-segment spline)", N, "jerk", st.duration, top.duration,
                     st.iterations, st.intervals, t_rj, t_top))
    r_dur, r_use = ruckig_motion(robot, L, np.zeros(5), GOAL)
    plans = []  # the shipped scenarios through planner.plan, without and with jerk limits
    for base, smooth in SCENARIO_PAIRS:
        b, t_b = timed(lambda s=base: planner.plan(ROOT / "scenarios" / f"{s}.yaml"))
        j, t_j = timed(lambda s=smooth: planner.plan(ROOT / "scenarios" / f"{s}.yaml"))
        assert b.success and j.success, (base, smooth)
        plans.append((base, smooth, b.duration, j.duration, t_b, t_j,
                      j.verification["worst_usage"]["jerk"]))

    lines = [header, "", "Chula 2, jerk limits [500, 800, 200, 2000, 2000] (rad/s^3, m/s^3),"
             " nominal velocity, acceleration and effort limits; rest to rest with zero "
             "acceleration. Baselines in the same process: `planner.plan` on the reference "
             "scenario without the jerk limits on the same scheme and first mesh (compiled "
             "kernels, the TOPPRA baseline included in both) and TOPPRA's retiming of the "
             "same spline. Wall times of whole calls, each after an untimed plan that "
             "compiled the kernels; `intervals` is the final mesh (after refinement) for the "
             "collocation, the timing's N for the retiming.", "",
             "| method | N | limits | duration [s] | baseline duration [s] | duration ratio "
             "| iterations | intervals | time [s] | baseline time [s] | time ratio |",
             "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for m, N, what, d, bd, it, so, t, bt in rows:
        lines.append(f"| {m} | {N} | {what} | {d:.6f} | {bd:.6f} | {d / bd:.4f} | {it} | {so} "
                     f"| {t:.2f} | {bt:.2f} | {t / bt:.1f} |")
    lines += ["", "Effort-rate limits of the 'jerk + effort rate' row: 0.6 of the peaks of the "
              f"N = 100 jerk-limited plan without them, {rate.tolist()} N m/s (N/s for d3).",
              "", "The same rest-to-rest motion made smooth without dynamics (Ruckig, "
              "synchronised, same velocity, acceleration and jerk limits): "
              f"{r_dur:.6f} s, effort usage under the true dynamics "
              f"{', '.join(f'{robot.joint_names[j]} {100 * u:.0f} %' for j, u in enumerate(r_use))}"
              " (above 100 %: the arm cannot follow it). Ruckig's free version has no "
              "intermediate waypoints, so it cannot retime the bang-bang plan's own (curved) "
              "path: the straight joint line between the same ends is the closest it "
              "offers.",
              "", "The shipped scenarios through `planner.plan` (wall time of the whole call: "
              "reading, solving, the check between points and, for minimum-time "
              "collocation, the TOPPRA baseline), each without and with jerk limits, "
              "in the same process:", "",
              "| scenario | jerk-limited twin | duration [s] | jerk-limited [s] | duration "
              "ratio | time [s] | jerk-limited time [s] | time ratio | worst jerk usage |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for base, smooth, d, dj, t, tj, ju in plans:
        lines.append(f"| {base} | {smooth} | {d:.6f} | {dj:.6f} | {dj / d:.4f} | {t:.2f} "
                     f"| {tj:.2f} | {tj / t:.1f} | {ju:.4f} |")
    write_section("bench_jerk", "## Jerk limits (`benchmarks/bench_jerk.py`)\n\n"
                  + "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
