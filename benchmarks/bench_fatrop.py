"""IPOPT against FATROP on the same stage-structured NLP of the reference problem, and
what IPOPT+MUMPS options are worth on the planner's own NLP.

Part 1 (``stage``): the reference scenario (``scenarios/reference.yaml``, read with
``planner.load_scenario``) written in the stage form FATROP's structure detection needs
(built by ``planner.collocation.stage``, the library's one copy of the formulation):
variables ordered x0, u0, x1, u1, ..., xN with the state x_k = (q, qd, qdd, T) scaled by
the model's scales (the free duration T a state with T_{k+1} = T_k), the control u_k the
acceleration's increment over the interval (trapezoidal: piecewise-linear acceleration,
the exact triple integral of a constant jerk) or the midpoint acceleration and the
increment (Hermite–Simpson: the quadratic acceleration through node, midpoint and node,
integrated exactly), constraints ordered stage by stage: the dynamics gap x_{k+1} -
F(x_k, u_k), the start conditions (stage 0), then the stage's path constraints (efforts
rnea(q, qd, qdd) / effort limit in [-1, 1] at the node and, Hermite–Simpson, at the
midpoint, with the midpoint's velocity and acceleration); the goal and the last node's
efforts close the list. Both solvers get this one NLP (CasADi SX, expanded, exact
Hessian) and tolerance 1e-8, from the same guess (a cubic rest-to-rest motion over 1 s).
*Cold*: build + first solve in the process; *warm*: the same solve again with the solver
built (median of 2); *hot*: the goal of the first joint moved by 0.01 rad, solved from
the previous solution and its multipliers (IPOPT with its warm-start options and barrier
1e-9; FATROP, which has no warm-start option through CasADi, from the same ``x0``,
``lam_x0``, ``lam_g0`` with barrier 1e-5), one solve. Bounds hold at the points only (no
check between points).

Part 2 (``ipopt``): the planner's own NLP (``planner.plan``, N = 100, Hermite–Simpson)
with one IPOPT option changed at a time from ``planner.collocation.ipopt.BASE_OPTIONS``;
the cold solve (first in the process after ``clear_cache``) and the warm one (median of
3 more ``plan`` calls, NLP reused); the check between points and its re-solves included.

Part 3 (``--planner``): the planner's own path, ``planner.collocation.solve`` with
``collocation.solver`` ipopt and fatrop on the shipped joint-space scenarios
(trapezoidal; IPOPT also with the scenarios' Hermite–Simpson), cold and warm.

Part 5 (``--rockit``): re-solves of the reference problem at N = 100 against rockit
(multiple shooting) with FATROP (``ocp_rockit.py``), in one process: rockit's
``ocp.solve()`` again, the planner's ``planner.plan`` of the same problem again (from its
remembered solution) and with that memory emptied (warm NLP, IPOPT from the guess);
then a nearby problem, the goal of the first joint moved by 0.01 rad: rockit from its
solution and multipliers of the first problem (the goal is its OCP's parameter), the
planner with ``warm_from`` the first plan's result, and the planner from the guess.

Part 4 (``--jerk``): the same on the jerk reference problem
(``scenarios/reference_jerk.yaml``, trapezoidal), whose jerk limit is interval rows of
the constraint list in both transcriptions.

Run ``python benchmarks/bench_fatrop.py`` (``--no-write`` to only print; ``--planner``,
``--aim`` or ``--jerk`` for those parts alone); each replaces its own section of
``benchmarks/RESULTS.md``. Each case runs in a fresh process.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
from results import machine, write_section

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "reference.yaml"
CONVERGED = 0.620196  # Hermite–Simpson, mesh-converged (bench_ocp.py, N = 400)
MESHES = (50, 100, 200)
SCHEMES = ("trapezoidal", "hermite_simpson")
TOL = 1e-8


def forget() -> None:
    """Empty the planner's remembered solutions (``collocation.solutions``): the warm
    solves below are of the built NLP from its guess, as before that memory existed
    (``--rockit`` measures the remembered re-solve)."""
    from planner import caches

    caches.clear("collocation.solutions")


# -- the stage-form NLP (planner.collocation.stage, the one copy of the formulation) ---

def stage_nlp(problem, N: int, scheme: str) -> dict:
    """The stage-form NLP of ``planner.collocation.stage`` for ``problem`` with the
    limits in full at the points, no torque term, no smoothing term, no interior bounds:
    {'nlp', 'x0', 'p', 'lbx', 'ubx', 'lbg', 'ubg', 'equality', 'T', 'goal_rows'} where
    'T' picks the duration from the solution vector. The guess: a cubic rest-to-rest
    motion over 1 s (for Hermite–Simpson, midpoints at the nodes' values)."""
    from planner.collocation import stage as st

    model, lim, n = problem.robot.model, problem.limits, problem.robot.n
    structure = st.StageStructure(model, N, scheme, torque=False, smooth=False,
                                  fixed_duration=False, interior=False)
    nlp = st.build(structure)
    q_start = np.asarray(problem.start.positions, float)
    q_goal = np.asarray(problem.goal.positions, float)
    num = st.numbers(nlp, lower=lim.lower, upper=lim.upper, velocity=lim.velocity,
                     acceleration=lim.acceleration, effort=lim.effort,
                     start=(q_start, np.zeros(n)), goal=(q_goal, np.zeros(n)),
                     duration=None, fixed=False, weights=(1.0, 0.0))
    s = np.linspace(0.0, 1.0, N + 1)[:, None]
    d = q_goal - q_start
    q, qd, qdd = q_start + d * (3 * s**2 - 2 * s**3), d * (6 * s - 6 * s**2), d * (6 - 12 * s)
    mid = (q[:-1], qd[:-1], qdd[:-1]) if scheme == "hermite_simpson" else None
    x0 = st.point(nlp, 1.0, q, qd, qdd, mid)
    goal = nlp.rows["goal"].ravel()
    return {"nlp": nlp.nlp, "x0": x0, "p": num.p, "lbx": num.lbx, "ubx": num.ubx,
            "lbg": num.lbg, "ubg": num.ubg, "equality": nlp.equality,
            "T": int(nlp.x_index[0, 3 * n]), "goal_rows": slice(int(goal[0]), int(goal[0]) + n)}


def make_solver(stage: dict, solver: str, hot: bool = False) -> ca.Function:
    opts: dict = {"expand": True, "print_time": False, "error_on_fail": False}
    if solver == "ipopt":
        opts.update({"ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": TOL})
        if hot:
            opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-9,
                         "ipopt.warm_start_bound_push": 1e-9,
                         "ipopt.warm_start_slack_bound_push": 1e-9,
                         "ipopt.warm_start_mult_bound_push": 1e-9})
    else:
        opts.update({"structure_detection": "auto", "equality": stage["equality"],
                     "fatrop.print_level": 0, "fatrop.tol": TOL})
        if hot:
            opts.update({"fatrop.mu_init": 1e-5})
    return ca.nlpsol(f"stage_{solver}", solver, stage["nlp"], opts)


def stage_case(scheme: str, N: int, solver: str) -> dict:
    import planner

    problem = planner.load_scenario(SCENARIO)
    t0 = time.perf_counter()
    stage = stage_nlp(problem, N, scheme)
    try:
        S = make_solver(stage, solver)
    except RuntimeError as exc:
        return {"error": str(exc).strip().splitlines()[-1][:300]}
    build = time.perf_counter() - t0
    args = {k: stage[k] for k in ("x0", "p", "lbx", "ubx", "lbg", "ubg")}

    def once(fn, a):
        t = time.perf_counter()
        sol = fn(**a)
        wall = time.perf_counter() - t
        st = fn.stats()
        x = np.array(sol["x"]).ravel()
        g = np.array(sol["g"]).ravel()
        viol = max(np.max(np.maximum(a["lbg"] - g, g - a["ubg"]), initial=0),
                   np.max(np.maximum(a["lbx"] - x, x - a["ubx"]), initial=0))
        return sol, {"wall": wall, "iterations": int(st.get("iter_count", -1)),
                     "status": str(st.get("return_status")), "success": bool(st["success"]),
                     "duration": float(x[stage["T"]]), "violation": float(viol),
                     "eval": float(sum(v for k, v in st.items()
                                       if k.startswith("t_wall_nlp") and k != "t_wall_nlp")
                                   )}

    sol, cold = once(S, args)
    warm = [once(S, args)[1] for _ in range(2)]
    out = {"build": build, "cold": cold, "warm": statistics.median(r["wall"] for r in warm),
           "warm_iterations": warm[0]["iterations"],
           "warm_eval": statistics.median(r["eval"] for r in warm)}
    H = make_solver(stage, solver, hot=True)
    # a nearby problem: the goal of the first joint moved by 0.01 rad
    lbg, ubg = args["lbg"].copy(), args["ubg"].copy()
    lbg[stage["goal_rows"].start] += 0.01
    ubg[stage["goal_rows"].start] += 0.01
    hot_args = dict(args, lbg=lbg, ubg=ubg, x0=np.array(sol["x"]).ravel(),
                    lam_x0=np.array(sol["lam_x"]).ravel(), lam_g0=np.array(sol["lam_g"]).ravel())
    hot = [once(H, hot_args)[1]]
    out["hot"] = statistics.median(r["wall"] for r in hot)
    out["hot_iterations"] = hot[0]["iterations"]
    out["hot_duration"] = hot[0]["duration"]
    out["hot_success"] = hot[0]["success"]
    return out


# -- IPOPT options on the planner's NLP -----------------------------------------------

IPOPT_VARIANTS = (
    ("planner's options (mu_strategy monotone, mu_init 1e-2, tol 1e-5)", {}),
    ("mu_strategy adaptive", {"ipopt.mu_strategy": "adaptive"}),
    ("mumps_pivtol 1e-4", {"ipopt.mumps_pivtol": 1e-4}),
    ("mumps_pivtol 1e-8", {"ipopt.mumps_pivtol": 1e-8}),
    ("mumps_permuting_scaling 0 (no column permutation/scaling)",
     {"ipopt.mumps_permuting_scaling": 0}),
    ("mumps_scaling 0 (no MUMPS scaling)", {"ipopt.mumps_scaling": 0}),
    ("mumps_pivot_order 0 (AMD ordering)", {"ipopt.mumps_pivot_order": 0}),
    ("mumps_pivot_order 2 (AMF ordering)", {"ipopt.mumps_pivot_order": 2}),
    ("mumps_pivot_order 6 (QAMD ordering)", {"ipopt.mumps_pivot_order": 6}),
    ("nlp_scaling_method none", {"ipopt.nlp_scaling_method": "none"}),
    ("hessian_approximation limited-memory", {"ipopt.hessian_approximation": "limited-memory"}),
)


def ipopt_case(index: int, N: int = 100) -> dict:
    import planner
    from planner.collocation import clear_cache, ipopt
    from planner.scenario import with_options

    name, extra = IPOPT_VARIANTS[index]
    ipopt.BASE_OPTIONS.update(extra)
    problem = with_options(planner.load_scenario(SCENARIO), intervals=N,
                           scheme="hermite_simpson")
    clear_cache()
    t0 = time.perf_counter()
    r = planner.plan(problem)
    cold = time.perf_counter() - t0
    warm = []
    for _ in range(3):
        forget()  # a warm solve of the built NLP, not a remembered solution
        w = planner.plan(problem)
        warm.append(w.solve_time)
    return {"name": name, "success": r.success, "status": r.status,
            "duration": r.duration if r.success else None, "iterations": r.iterations,
            "cold": cold, "cold_solve": r.solve_time, "warm": statistics.median(warm),
            "warm_iterations": w.iterations}


# -- the aim: a warm re-solve at N = 100 within 0.01 % in at most 0.1 s ----------------

def aim_case(what: str, scheme: str, N: int = 100, reps: int = 5) -> dict:
    """Warm solves (solver built, same problem, same start) timed by the wall clock and
    by this process's CPU time (what the machine's load does not inflate as much)."""
    import planner

    if what == "planner":
        from planner.scenario import with_options

        problem = with_options(planner.load_scenario(SCENARIO), intervals=N, scheme=scheme)
        r = planner.plan(problem)
        walls, cpus = [], []
        for _ in range(reps):
            forget()
            c0 = time.process_time()
            r = planner.plan(problem)
            cpus.append(time.process_time() - c0)  # the whole plan call
            walls.append(r.solve_time)
        return {"duration": r.duration, "iterations": r.iterations, "success": r.success,
                "wall": min(walls), "wall_median": statistics.median(walls),
                "cpu_plan": min(cpus)}
    if what == "solve":  # the collocation solve alone (no baseline), as a re-solve
        from planner.collocation import solve
        from planner.scenario import with_options

        problem = with_options(planner.load_scenario(SCENARIO), intervals=N, scheme=scheme)
        r = solve(problem)
        walls, cpus = [], []
        for _ in range(reps):
            forget()
            c0, t0 = time.process_time(), time.perf_counter()
            r = solve(problem)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        return {"duration": r.duration, "iterations": r.iterations, "success": r.success,
                "wall": min(walls), "wall_median": statistics.median(walls), "cpu": min(cpus),
                "solve_time": min(r.solve_time for r in [r])}
    problem = planner.load_scenario(SCENARIO)
    stage = stage_nlp(problem, N, scheme)
    S = make_solver(stage, what)
    args = {k: stage[k] for k in ("x0", "p", "lbx", "ubx", "lbg", "ubg")}
    S(**args)
    walls, cpus = [], []
    for _ in range(reps):
        c0, t0 = time.process_time(), time.perf_counter()
        sol = S(**args)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    st = S.stats()
    return {"duration": float(np.array(sol["x"]).ravel()[stage["T"]]),
            "iterations": int(st["iter_count"]), "success": bool(st["success"]),
            "wall": min(walls), "wall_median": statistics.median(walls), "cpu": min(cpus)}


def aim_report() -> str:
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [machine(["casadi", "numpy"]), "",
             f"Load average {load_start} at the start. Warm solves at N = 100, 5 each after "
             "one untimed solve; min and median wall [s], min CPU [s] of the process "
             "(planner: CPU of the whole `plan` call, check between points and "
             "verification included; its wall column is `solve_time`).", "",
             "| NLP | solver | scheme | iterations | duration [s] | vs 0.620196 | "
             "warm wall min / median [s] | CPU min [s] |", "|---|---|---|---:|---:|---:|---:|---:|"]
    for what, nlp in (("planner", "planner's"), ("ipopt", "stage form"),
                      ("fatrop", "stage form")):
        for scheme in SCHEMES:
            r = run("aim", what, scheme)
            if "error" in r:
                lines.append(f"| {nlp} | {what} | {scheme} | error: {r['error']} | | | | |")
            else:
                ok = "" if r["success"] else " (failed)"
                cpu = r.get("cpu", r.get("cpu_plan"))
                lines.append(f"| {nlp} | {'ipopt' if what == 'planner' else what}{ok} | "
                             f"{scheme} | {r['iterations']} | {r['duration']:.6f} | "
                             f"{pct(r['duration'])} | {r['wall']:.3f} / "
                             f"{r['wall_median']:.3f} | {cpu:.3f} |")
            print(lines[-1], flush=True)
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines += ["", f"Load average at the end: {load_end}."]
    return "\n".join(lines) + "\n"


def jit_case(solver: str, scheme: str, N: int) -> dict:
    """The stage-form NLP with its functions compiled (CasADi ``jit``, gcc -O1): build
    and first solve, then the warm solve's min wall and CPU time over 3 (manual study:
    ``--one jit SOLVER SCHEME N``)."""
    import planner

    stage = stage_nlp(planner.load_scenario(SCENARIO), N, scheme)
    opts = {"expand": True, "print_time": False, "error_on_fail": False, "jit": True,
            "compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}}
    if solver == "ipopt":
        opts.update({"ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": TOL})
    else:
        opts.update({"structure_detection": "auto", "equality": stage["equality"],
                     "fatrop.print_level": 0, "fatrop.tol": TOL})
    t0 = time.perf_counter()
    S = ca.nlpsol("jit_" + solver, solver, stage["nlp"], opts)
    args = {k: stage[k] for k in ("x0", "p", "lbx", "ubx", "lbg", "ubg")}
    sol = S(**args)
    build = time.perf_counter() - t0
    walls, cpus = [], []
    for _ in range(3):
        c0, w0 = time.process_time(), time.perf_counter()
        sol = S(**args)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    st = S.stats()
    return {"solver": solver, "scheme": scheme, "N": N, "build+first": build,
            "iterations": st["iter_count"], "success": st["success"],
            "duration": float(np.array(sol["x"]).ravel()[stage["T"]]),
            "wall_min": min(walls), "cpu_min": min(cpus),
            "eval_wall_last": sum(v for k, v in st.items() if k.startswith("t_wall_nlp"))}


# -- the planner's own path: collocation.solver ipopt against fatrop ------------------

PLANNER_SCENARIOS = ("reference", "minimum_torque", "weighted", "payload")
PLANNER_RUNS = (("ipopt", "trapezoidal"), ("fatrop", "trapezoidal"),
                ("ipopt", "hermite_simpson"))


def planner_case(name: str, solver: str, scheme: str, reps: int = 3) -> dict:
    """``planner.collocation.solve`` on a shipped scenario (its mesh) with ``solver`` and
    ``scheme``: the cold solve (first in the process after ``clear_cache``: build, solve,
    check between points and its re-solves, verification) and warm ones (the NLP and
    solver built; median wall, min CPU of ``reps``)."""
    import planner
    from planner.collocation import clear_cache, solve
    from planner.scenario import with_options

    problem = with_options(planner.load_scenario(ROOT / "scenarios" / f"{name}.yaml"),
                           scheme=scheme, solver=solver)
    clear_cache()
    c0, t0 = time.process_time(), time.perf_counter()
    r = solve(problem)
    cold, cold_cpu = time.perf_counter() - t0, time.process_time() - c0
    walls, cpus, its = [], [], []
    for _ in range(reps):
        forget()
        c0, t0 = time.process_time(), time.perf_counter()
        w = solve(problem)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        its.append(w.iterations)
    return {"success": r.success, "status": str(r.status), "solver_status": r.solver_status,
            "iterations": r.iterations, "warm_iterations": its[0],
            "resolves": (r.verification or {}).get("resolves"),
            "duration": r.duration if r.success else None,
            "objective": r.objective if r.success else None, "intervals": r.intervals,
            "build": r.build_time, "cold": cold, "cold_cpu": cold_cpu,
            "warm": statistics.median(walls), "warm_cpu": min(cpus),
            "message": r.message[:160]}


def planner_report() -> str:
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [machine(["casadi", "numpy"]), "",
             f"Load average {load_start} at the start: the machine (2 cores) was shared with "
             "other engineers' runs; wall times are inflated and noisy, CPU times and "
             "iteration counts are the robust numbers. Each row is a fresh process: "
             "`planner.collocation.solve` on the scenario as shipped (its mesh) with "
             "`collocation.solver` and `collocation.scheme` replaced; *cold*: the first solve "
             "after `clear_cache()` (NLP and solver built; IPOPT's compiled kernels come "
             "from the disk cache), *warm*: 3 more solves of the same problem (median wall, "
             "min CPU); both include the check between points, its re-solves and the "
             "verification.", "",
             "| scenario | solver | scheme | N | status | iterations | re-solves | "
             "duration [s] | vs 0.620196 | objective | cold wall [s] | cold CPU [s] | "
             "warm wall [s] | warm CPU [s] |",
             "|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name in PLANNER_SCENARIOS:
        for solver, scheme in PLANNER_RUNS:
            r = run("planner", name, solver, scheme)
            if "error" in r:
                lines.append(f"| {name} | {solver} | {scheme} | | error: {r['error']} |"
                             + " |" * 9)
            elif not r["success"]:
                lines.append(f"| {name} | {solver} | {scheme} | {r['intervals']} | "
                             f"{r['status']}: {r['solver_status']} | {r['iterations']} | "
                             f"{r['resolves']} | – | – | – | {r['cold']:.3f} | "
                             f"{r['cold_cpu']:.3f} | {r['warm']:.3f} | {r['warm_cpu']:.3f} |")
            else:
                vs = pct(r["duration"]) if name == "reference" else "–"
                lines.append(f"| {name} | {solver} | {scheme} | {r['intervals']} | "
                             f"{r['status']} | {r['iterations']} | {r['resolves']} | "
                             f"{r['duration']:.6f} | {vs} | {r['objective']:.6f} | "
                             f"{r['cold']:.3f} | {r['cold_cpu']:.3f} | {r['warm']:.3f} | "
                             f"{r['warm_cpu']:.3f} |")
            print(lines[-1], flush=True)
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines += ["", f"Load average at the end: {load_end}."]
    return "\n".join(lines) + "\n"


# -- re-solves: the planner against rockit (multiple shooting) with FATROP ------------

NEARBY_MOVE = 0.01  # [rad]: the nearby problem's goal of the first joint, moved


def rockit_case(N: int = 100, reps: int = 5) -> dict:
    """One process, the reference problem at N = 100: rockit's OCP with FATROP
    (``ocp_rockit.py``) built and solved, then solved again (from its guess, and from
    its solution with its multipliers); the planner's
    ``planner.plan`` (Hermite–Simpson) planned, then planned again (*remembered*: the
    same problem starts from its own solution, ``planner.collocation.solutions``) and
    planned with that memory emptied first (*warm NLP*: NLP and solver built, IPOPT from
    the guess). The re-solves alternate, so that they meet the same load."""
    from ocp_rockit import rockit_reference

    import planner
    from planner import caches
    from planner.scenario import with_options

    problem = with_options(planner.load_scenario(SCENARIO), intervals=N,
                           scheme="hermite_simpson")
    t0 = time.perf_counter()
    first = planner.plan(problem)
    planner_first = time.perf_counter() - t0
    ocp, duration, build = rockit_reference(problem, N)
    t0 = time.perf_counter()
    sol = ocp.solve()
    rockit_first = time.perf_counter() - t0
    opti = ocp._method.opti  # rockit's CasADi Opti: its variables and multipliers
    x_opt, lam_opt = opti.value(opti.x), opti.value(opti.lam_g)
    x_guess = opti.value(opti.x, opti.initial())
    goal = np.array(problem.goal.positions, float)
    near_goal = goal + np.eye(len(goal))[0] * NEARBY_MOVE
    nearby = dataclasses.replace(problem, goal=dataclasses.replace(
        problem.goal, positions=tuple(near_goal)))
    # (warm_nlp plans the problem into the emptied memory, which serves remembered)
    walls = {"rockit": [], "rockit_warm": [], "warm_nlp": [], "remembered": [],
             "rockit_nearby": [], "nearby": [], "nearby_bare": [], "nearby_cold": []}
    cpus = {k: [] for k in walls}
    solve_times = {k: [] for k in walls if not k.startswith("rockit")}
    out = {}
    for _ in range(reps):
        for what in walls:
            if what in ("warm_nlp", "nearby", "nearby_bare", "nearby_cold"):
                caches.clear("collocation.solutions")
            ocp.set_value(ocp.goal, near_goal if what == "rockit_nearby" else goal)
            c0, w0 = time.process_time(), time.perf_counter()
            if what.startswith("rockit"):
                if what in ("rockit_warm", "rockit_nearby"):  # its solution and multipliers
                    opti.set_initial(opti.x, x_opt)
                    opti.set_initial(opti.lam_g, lam_opt)
                else:  # from the straight-line guess, as the first solve
                    opti.set_initial(opti.x, x_guess)
                    opti.set_initial(opti.lam_g, 0 * lam_opt)
                sol = ocp.solve()
            elif what == "nearby":
                r = planner.plan(nearby, warm_from=first)
            elif what == "nearby_bare":  # without the TOPPRA baseline, as rockit
                r = planner.plan(nearby, warm_from=first, baseline=False)
            elif what == "nearby_cold":
                r = planner.plan(nearby)
            else:
                r = planner.plan(problem)
            walls[what].append(time.perf_counter() - w0)
            cpus[what].append(time.process_time() - c0)
            if what.startswith("rockit"):
                out[what] = {"duration": float(sol.value(duration)),
                             "iterations": int(sol.stats["iter_count"]),
                             "success": bool(sol.stats["success"])}
            else:
                solve_times[what].append(r.solve_time)
                out[what] = {"duration": r.duration, "iterations": r.iterations,
                             "success": r.success, "status": str(r.status)}
    for what in walls:
        out[what].update(wall=min(walls[what]), wall_median=statistics.median(walls[what]),
                         cpu=min(cpus[what]))
        if what in solve_times:
            out[what]["solve_time"] = min(solve_times[what])
    out["first"] = {"planner": planner_first, "planner_duration": first.duration,
                    "rockit_build": build, "rockit_first": rockit_first}
    return out


def rockit_report() -> str:
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    r = run("rockit")
    lines = [machine(["casadi", "numpy", "rockit-meco"]), "",
             f"Load average {load_start} at the start. One process: the reference problem "
             "at N = 100, rockit (multiple shooting, RK4, FATROP, tol 1e-8, "
             "`benchmarks/ocp_rockit.py`) and the planner (`planner.plan`, "
             "Hermite–Simpson, its own tolerance, the check between points, the accuracy "
             "verification and the TOPPRA baseline included). Each was solved once, then "
             "the re-solves below ran 5 times each, alternating; min and median "
             "wall, min CPU of the call [s]. *Remembered*: `planner.plan` of the same "
             "problem again, started from its remembered solution; *warm NLP*: the "
             "same with that memory emptied first (NLP and IPOPT solver built, IPOPT "
             f"from the guess). *Nearby*: the goal of the first joint moved by "
             f"{NEARBY_MOVE} rad, each solver from the first problem's end (rockit: its "
             "solution and multipliers, the goal its OCP's parameter; the planner: "
             "`planner.plan(nearby, warm_from=first)`, the memory emptied), and the "
             "planner from the guess; their duration column compares with the "
             "planner's cold plan of the nearby problem, their last column with "
             "rockit's nearby solve.", ""]
    if "error" in r:
        return "\n".join(lines + [f"error: {r['error']}"]) + "\n"
    lines += ["| re-solve | success | iterations | duration [s] | vs 0.620196 | "
              "wall min / median [s] | CPU min [s] | IPOPT phase (`solve_time`) min [s] | "
              "wall min / rockit's on the same problem |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    base, near = r["rockit"]["wall"], r["rockit_nearby"]["wall"]
    names = {"rockit": "rockit + FATROP, `ocp.solve()` again",
             "rockit_warm": "rockit + FATROP from its solution and multipliers",
             "remembered": "planner, remembered", "warm_nlp": "planner, warm NLP",
             "rockit_nearby": f"nearby (q1 goal +{NEARBY_MOVE} rad): rockit + FATROP from "
                              "the first problem's solution and multipliers",
             "nearby": "nearby: planner, `warm_from` the first plan",
             "nearby_bare": "nearby: the same, `baseline=False` (no TOPPRA baseline)",
             "nearby_cold": "nearby: planner, warm NLP (from the guess)"}
    for what, label in names.items():
        x = r[what]
        st = f"{x['solve_time']:.3f}" if "solve_time" in x else "–"
        vs = pct(x["duration"])
        if "nearby" in what:  # against the nearby problem's own cold plan
            cold = r["nearby_cold"]["duration"]
            vs = f"{100 * (x['duration'] / cold - 1):+.4f} % of its cold plan's"
        lines.append(f"| {label} | {x['success']} | {x['iterations']} | "
                     f"{x['duration']:.6f} | {vs} | {x['wall']:.3f} / "
                     f"{x['wall_median']:.3f} | {x['cpu']:.3f} | {st} | "
                     f"{x['wall'] / (near if 'nearby' in what else base):.2f} |")
    f = r["first"]
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines += ["", f"First solves in that process: the planner's first `plan` "
              f"{f['planner']:.2f} s (kernels from the kernel cache); rockit's build "
              f"{f['rockit_build']:.2f} s and first solve {f['rockit_first']:.2f} s "
              f"(FATROP's structure detection and CasADi's expansion). Load average at "
              f"the end: {load_end}."]
    return "\n".join(lines) + "\n"


JERK_RUNS = (("ipopt", "trapezoidal"), ("fatrop", "trapezoidal"))


def jerk_report() -> str:
    """``collocation.solver`` ipopt against fatrop on ``scenarios/reference_jerk.yaml``
    (the jerk limit's interval rows; the scenario's mesh and accuracy, so both may refine)."""
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [machine(["casadi", "numpy"]), "",
             f"Load average {load_start} at the start: the machine (2 cores) was shared with "
             "other engineers' runs (loaded); wall times are inflated and noisy, CPU times "
             "and iteration counts are the robust numbers. As `--planner`: a fresh process "
             "per row, *cold* the first solve after `clear_cache()`, *warm* 3 more (median "
             "wall, min CPU), each with the check between points, its re-solves, the mesh "
             "refinement the scenario's accuracy asks for and the verification.", "",
             "| solver | scheme | N (final) | status | iterations | re-solves | duration [s] | "
             "cold wall [s] | cold CPU [s] | warm wall [s] | warm CPU [s] |",
             "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for solver, scheme in JERK_RUNS:
        r = run("planner", "reference_jerk", solver, scheme)
        if "error" in r:
            lines.append(f"| {solver} | {scheme} | | error: {r['error']} |" + " |" * 7)
        else:
            duration = f"{r['duration']:.6f}" if r["success"] else "–"
            lines.append(f"| {solver} | {scheme} | {r['intervals']} | {r['status']} | "
                         f"{r['iterations']} | {r['resolves']} | {duration} | "
                         f"{r['cold']:.3f} | {r['cold_cpu']:.3f} | {r['warm']:.3f} | "
                         f"{r['warm_cpu']:.3f} |")
        print(lines[-1], flush=True)
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines += ["", f"Load average at the end: {load_end}."]
    return "\n".join(lines) + "\n"


# -- driver -----------------------------------------------------------------------------

def run(*args: str) -> dict:
    cmd = [sys.executable, __file__, "--one", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=900)
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["?"])[-1][:300]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def pct(d: float | None) -> str:
    return "–" if d is None else f"{100 * (d / CONVERGED - 1):+.4f} %"


def report() -> str:
    load_start = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [machine(["casadi", "numpy"]), "",
             f"Load average {load_start} at the start: the machine (2 cores) was shared with "
             "several other engineers' runs; times are single measurements (warm, hot: "
             "median of 2) under that load.", "",
             "### IPOPT against FATROP on the same stage-form NLP", "",
             "| scheme | N | solver | status | iterations | duration [s] | vs 0.620196 | "
             "build [s] | cold solve [s] | warm solve [s] | hot iterations | hot solve [s] |",
             "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scheme in SCHEMES:
        for n in MESHES:
            for solver in ("ipopt", "fatrop"):
                r = run("stage", scheme, str(n), solver)
                if "error" in r:
                    lines.append(f"| {scheme} | {n} | {solver} | error: {r['error']} "
                                 "| | | | | | | | |")
                else:
                    c = r["cold"]
                    hot = "" if r["hot_success"] else " (failed)"
                    lines.append(
                        f"| {scheme} | {n} | {solver} | {c['status']} | {c['iterations']} | "
                        f"{c['duration']:.6f} | {pct(c['duration'])} | {r['build']:.3f} | "
                        f"{c['wall']:.3f} | {r['warm']:.3f} | {r['hot_iterations']}{hot} | "
                        f"{r['hot']:.4f} |")
                print(lines[-1], flush=True)
    lines += ["", "### IPOPT options on the planner's NLP (Hermite–Simpson, N = 100)", "",
              "| variant | status | iterations (cold) | duration [s] | vs 0.620196 | "
              "cold plan [s] | cold solve [s] | warm solve [s] |",
              "|---|---|---:|---:|---:|---:|---:|---:|"]
    for i in range(len(IPOPT_VARIANTS)):
        r = run("ipopt", str(i))
        if "error" in r:
            lines.append(f"| {IPOPT_VARIANTS[i][0]} | error: {r['error']} | | | | | | |")
        else:
            lines.append(f"| {r['name']} | {r['status']} | {r['iterations']} | "
                         f"{r['duration']:.6f} | {pct(r['duration'])} | {r['cold']:.3f} | "
                         f"{r['cold_solve']:.3f} | {r['warm']:.3f} |")
        print(lines[-1], flush=True)
    load_end = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    lines += ["", f"Load average at the end: {load_end}."]
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--no-write", action="store_true", help="print only")
    p.add_argument("--one", nargs="+", help=argparse.SUPPRESS)
    p.add_argument("--planner", action="store_true",
                   help="only the planner's path: collocation.solver ipopt against fatrop "
                        "on the shipped joint-space scenarios")
    p.add_argument("--aim", action="store_true",
                   help="only the warm N = 100 solves against the 0.1 s aim")
    p.add_argument("--rockit", action="store_true",
                   help="only the re-solves of the reference problem against rockit "
                        "(multiple shooting) with FATROP, in one process")
    p.add_argument("--jerk", action="store_true",
                   help="only collocation.solver ipopt against fatrop on the jerk reference "
                        "problem (scenarios/reference_jerk.yaml)")
    args = p.parse_args()
    if args.jerk:
        text = ("## IPOPT against FATROP under jerk limits (`benchmarks/bench_fatrop.py "
                "--jerk`)\n\n" + jerk_report())
        print(text)
        if not args.no_write:
            write_section("bench_fatrop_jerk", text)
        return
    if args.rockit:
        text = ("## Re-solves against rockit with FATROP (`benchmarks/bench_fatrop.py "
                "--rockit`)\n\n" + rockit_report())
        print(text)
        if not args.no_write:
            write_section("bench_fatrop_rockit", text)
        return
    if args.planner:
        text = ("## IPOPT against FATROP through the planner (`benchmarks/bench_fatrop.py "
                "--planner`)\n\n" + planner_report())
        print(text)
        if not args.no_write:
            write_section("bench_fatrop_planner", text)
        return
    if args.aim:
        text = ("## The warm N = 100 aim (`benchmarks/bench_fatrop.py --aim`)\n\n"
                + aim_report())
        print(text)
        if not args.no_write:
            write_section("bench_fatrop_aim", text)
        return
    if args.one:
        if args.one[0] == "jit":
            print(json.dumps(jit_case(args.one[1], args.one[2], int(args.one[3]))))
            return
        if args.one[0] == "planner":
            print(json.dumps(planner_case(*args.one[1:4])))
            return
        if args.one[0] == "rockit":
            print(json.dumps(rockit_case()))
            return
        if args.one[0] == "aim":
            print(json.dumps(aim_case(args.one[1], args.one[2])))
            return
        if args.one[0] == "stage":
            out = stage_case(args.one[1], int(args.one[2]), args.one[3])
        else:
            out = ipopt_case(int(args.one[1]))
        print(json.dumps(out))
        return
    text = ("## FATROP and IPOPT options (`benchmarks/bench_fatrop.py`)\n\n" + report())
    print(text)
    if not args.no_write:
        write_section("bench_fatrop", text)


if __name__ == "__main__":
    main()
