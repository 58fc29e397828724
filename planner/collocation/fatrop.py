"""FATROP, the structure-exploiting interior-point solver, behind the collocation method.

With ``collocation.solver: fatrop`` the collocation is transcribed in the stage form
of :mod:`planner.collocation.stage` (the free duration a state with zero derivative, the
acceleration's increment the control) and solved by FATROP through CasADi
(``casadi.nlpsol(..., 'fatrop', ...)``, structure detection ``auto``). The solution is
read back into the same :class:`~planner.collocation.solution.Solution` and trajectory
(the trapezoidal scheme's interpolant: the stage form's linear acceleration is that
scheme's), goes through the same check between points
(:func:`planner.check.check_and_resolve`: the node bounds are tightened per interval by
:class:`~planner.collocation.bounds.PointFactors` and the NLP solved again from the
previous solution, slowed down), and gets the same verification record and statuses.

What FATROP is offered for: the trapezoidal scheme, minimum time, minimum torque and
weighted objectives, a joint-space or tool goal, obstacles (through the ways around them,
:func:`planner.collocation.avoidance.solve_avoiding`) and every constraint of
:mod:`planner.constraints` (jerk, effort rate, tool speed and tilt, a script's own), whose
rows, numbers and tightening are those of the IPOPT transcription placed per stage. Not
offered, as an :class:`~planner.errors.InputError` naming the option and why
(:func:`planner.methods.fatrop_refusals`): Hermite–Simpson (in stage form FATROP took 142
to 304 iterations and failed at N = 100 where IPOPT took 35 to 42,
``benchmarks/RESULTS.md``), and via points (one duration state for the uniform stages).

FATROP has no warm start through CasADi: every re-solve starts from the previous
solution (primal only). Its printout is captured into the result's log (FATROP prints on
the process's standard output, which is redirected to a file during the solve). CasADi's
FATROP interface calls no iteration callback, so progress is reported from that
printout, one report per iteration, when the solve returns (not while it runs).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import casadi as ca
import numpy as np

from planner import caches, interrupts
from planner.collocation import stage as st
from planner.collocation.bounds import PointFactors
from planner.collocation.diagnose import gravity_overloads
from planner.collocation.guess import default_guess, trajectory_guess
from planner.collocation.ipopt import native_output_captured
from planner.collocation.method import (
    REFINABLE,
    Attempt,
    CollocationSolve,
    setting_or,
    slowed_start,
)
from planner.collocation.nlp.constraints import fill_constraint_numbers
from planner.collocation.nlp.structure import target_kind
from planner.collocation.schemes import get_scheme
from planner.collocation.settings import setting
from planner.collocation.validate import validate
from planner.methods import check_supported
from planner.problem import Problem
from planner.result import PlanResult, Status
from planner.trajectory import Trajectory

TOLERANCE = 1e-6  # FATROP tol (absolute, on the unscaled NLP; see the module docstring)
MAX_ITERATIONS = 1000

# CasADi's unified return statuses of a failed solve, as plan statuses
_STATUS = {
    "SOLVER_RET_LIMITED": Status.ITERATION_LIMIT,
    "SOLVER_RET_INFEASIBLE": Status.INFEASIBLE,
}
# FATROP's own return flags (its IpSolverReturnFlag), for the messages
FLAG_WORDS = {
    0: "success", 1: "maximum iterations exceeded", 2: "stopped at a tiny step",
    3: "stopped at an acceptable point", 4: "local infeasibility",
    5: "feasible point found", 6: "diverging iterates", 7: "error in the step computation",
    8: "invalid option", 9: "internal error",
}




def status_text(stats: dict) -> str:
    """FATROP's outcome as one word group: 'FATROP <flag> (<words>)'."""
    flag = stats.get("return_status")
    words = FLAG_WORDS.get(flag, str(stats.get("unified_return_status", "unknown")))
    return f"FATROP {flag} ({words})"


class _StageView:
    """The stage NLP seen through the attributes :class:`CollocationSolve`'s shared
    steps, and the constraint and clearance functions of the IPOPT transcription, read
    of a built NLP (its scheme, mesh size, smoothing flag, the rows and parameters of
    the constraints and the clearance, notes)."""

    class _Kernels:
        def __init__(self, scheme):
            self.scheme = scheme

    class _Layout:
        midpoints = False

        def __init__(self, stage: st.StageNLP):
            self.N, self.n = stage.structure.N, stage.n
            self.constraint_rows = stage.constraint_rows
            self.p_constraint = stage.p_constraint
            self.clearance_rows = stage.clearance_rows
            self.p_obstacle = stage.p_obstacle
            goal = stage.constraint_rows.get("tool_targets", {})  # the goal's, if a tool
            self.rows_target = [np.concatenate([r.ravel() for r in goal.values()])
                                if goal else np.zeros(0, int)]
            self.p_target = [stage.p_constraint.get("tool_targets")]

        def target_node(self, i: int) -> int:
            return self.N  # no via points: the goal is the last node

    class _Structure:
        def __init__(self, s: st.StageStructure):
            self.regularized = s.smooth
            self.model, self.scheme, self.constraints = s.model, s.scheme, s.constraints

    def __init__(self, stage: st.StageNLP) -> None:
        self.stage = stage
        self.kernels = self._Kernels(get_scheme(stage.structure.scheme))
        self.layout = self._Layout(stage)
        self.structure = self._Structure(stage.structure)
        self.notes: list[str] = []


def structure_of(problem: Problem) -> st.StageStructure:
    """The stage-form structure of ``problem``."""
    from planner.collocation.nlp.clearance import KINDS
    from planner.constraints import active
    from planner.geometry import keeps_links_apart, obstacle_kind

    kind = problem.objective.kind
    model = problem.robot.model
    kinds = [obstacle_kind(o) for o in problem.obstacles]
    return st.StageStructure(
        model=model, N=problem.collocation.intervals,
        scheme=problem.collocation.scheme, torque=problem.objective.torque_weight > 0,
        smooth=kind == "minimum_time" and setting(problem, "regularization") > 0,
        fixed_duration=kind == "minimum_torque",
        interior=bool(setting(problem, "interior_bounds")),
        goal=target_kind(problem.goal),
        fixed_accelerations=tuple(end_acceleration(problem, t) is not None
                                  for t in (problem.start, problem.goal)),
        constraints=active(problem, every=True),  # the limits, then the tool goal, clearance
        obstacle_kinds=tuple((k, kinds.count(k)) for k in KINDS if k in kinds),
        clearance_between=bool(setting(problem, "clearance_between_points")),
        self_collision=keeps_links_apart(problem))


def end_acceleration(problem: Problem, target) -> np.ndarray | None:
    """The acceleration fixed at the start or goal ``target``: the given one, else zero
    under a jerk or effort-rate limit (an acceleration step is an infinite jerk), else
    None (free), as the IPOPT transcription fixes it
    (:func:`planner.collocation.bounds.numeric_nlp`)."""
    given = getattr(target, "accelerations", None)
    if given is not None:
        return np.asarray(given, float)
    return np.zeros(problem.robot.n) if problem.limits.has_rates else None


_BUILT = caches.cache("collocation.fatrop_nlp", 8)  # stage structure -> built stage NLP


def iterations_of(log: str) -> list[dict]:
    """FATROP's iteration lines in its printout: {'iteration', 'objective', 'inf_pr',
    'inf_du'} each."""
    out = []
    for line in log.splitlines():
        parts = line.split()
        if len(parts) >= 4 and parts[0].isdigit():
            try:
                out.append({"iteration": int(parts[0]), "objective": float(parts[1]),
                            "inf_pr": float(parts[2]), "inf_du": float(parts[3])})
            except ValueError:
                continue
    return out


# FATROP's initial barrier parameter for a first solve from a point near the optimum (a
# solution of a nearby problem: the points-only solve of the ways around obstacles); the
# default (0.1) pulls such a start far off and costs hundreds of iterations.
NEAR_MU_INIT = 1e-5


def _solver(stage: st.StageNLP, start: str = "cold"):
    """FATROP's solver of ``stage`` for a ``start`` 'cold' or 'near' (each made once per
    NLP)."""
    solver = stage.solvers.get(f"fatrop_{start}")
    if solver is None:
        opts = {"expand": True, "print_time": False, "error_on_fail": False,
                "structure_detection": "auto", "equality": stage.equality,
                "fatrop.tol": TOLERANCE, "fatrop.max_iter": MAX_ITERATIONS}
        if start == "near":
            opts["fatrop.mu_init"] = NEAR_MU_INIT
        with native_output_captured([]):  # FATROP may print on construction
            solver = ca.nlpsol(f"plc_fatrop_{start}", "fatrop", stage.nlp, opts)
        stage.solvers[f"fatrop_{start}"] = solver
    return solver


class FatropSolve(CollocationSolve):
    """One collocation solve of ``problem`` by FATROP on the stage-form NLP.

    The same surface as :class:`CollocationSolve` (build, attempt, tighten, resolve,
    verify, explain_failure, run); ``built`` presents the stage NLP to the shared steps.
    """

    solver_name = "FATROP"

    def __init__(self, problem: Problem, *, guess: Trajectory | None = None,
                 progress: Callable[[dict], None] | None = None, **given) -> None:
        validate(problem)
        check_supported(problem)  # what the stage form cannot do: planner.methods
        # ``given``: CollocationSolve's ``motion``, ``guess_phases`` and ``near_start``
        # (the ways around obstacles pass them; one phase, so ``guess_phases`` is the
        # guess's duration, and FATROP's first solve has no near-start option)
        super().__init__(problem, guess=guess, progress=progress, **given)
        self.stage: st.StageNLP | None = None

    def refine(self, result: PlanResult) -> PlanResult:
        """Like :meth:`CollocationSolve.refine`, but the stage form has uniform stages:
        while the accuracy or the check between points fails, the number of intervals is
        doubled (up to ``collocation.max_intervals``, at most ``collocation.mesh_rounds``
        times) and the problem solved again from the last trajectory."""
        current, rounds, history = self, setting_or(self.problem, "mesh_rounds"), [result]
        opts = self.problem.collocation
        while (not result.success and result.status in REFINABLE and len(history) <= rounds
               and current.trajectory is not None and opts.intervals < opts.max_intervals):
            n = min(2 * current.problem.collocation.intervals, opts.max_intervals)
            finer = dataclasses.replace(
                current.problem, collocation=dataclasses.replace(opts, intervals=n))
            nxt = FatropSolve(finer, guess=current.trajectory, progress=self.progress)
            nxt.notes = list(result.notes) + [
                f"mesh: round {len(history)}, {current.problem.collocation.intervals} -> {n} "
                "uniform intervals (the stage form is uniform); solved again from the "
                "previous solution"]
            result = nxt.run_mesh()
            history.append(result)
            current = nxt
            if n >= opts.max_intervals:
                break
        if len(history) > 1:
            result.iterations = sum(r.iterations for r in history)
            result.build_time = sum(r.build_time for r in history)
            result.solve_time = sum(r.solve_time for r in history)
            result.log = "\n".join(r.log for r in history)
        return result

    def build(self) -> _StageView:
        structure = structure_of(self.problem)
        t0 = time.perf_counter()
        fresh = structure not in _BUILT
        self.stage = _BUILT.get_or_make(structure, lambda: st.build(structure))
        _solver(self.stage)
        if fresh:
            self.build_time = time.perf_counter() - t0
        self.built = _StageView(self.stage)
        self.factors = PointFactors.ones(self.built.layout, self.built.structure)
        return self.built

    def _numbers(self, scale: float, phase_guess: float) -> st.StageNumbers:
        problem, lim = self.problem, self.limits
        N = self.stage.structure.N
        start, goal = problem.start, problem.goal
        w = problem.objective
        smoothing = None
        if self.stage.structure.smooth:
            # the smoothing term of the IPOPT transcription: eps * h_j * ||jump||^2
            smoothing = np.full(N, scale * setting(problem, "regularization")
                                * phase_guess / N)

        num = st.numbers(
            self.stage, lower=lim.lower, upper=lim.upper, velocity=lim.velocity,
            acceleration=lim.acceleration, effort=lim.effort, start=self._end(start),
            goal=self._end(goal), duration=problem.duration, fixed=w.kind == "minimum_torque",
            weights=(scale * w.time_weight, scale * w.torque_weight),
            smoothing=smoothing, node_factors=self.factors.node)
        # each constraint's numbers (the tool goal's and the clearance's included), as in
        # the IPOPT transcription
        fill_constraint_numbers(problem, self.built, self.factors, num.lbg, num.ubg, num.p)
        return num

    def attempt(self) -> Attempt:
        stage = self.stage
        previous = self.attempts[-1] if self.attempts else None
        if previous is None:
            if self.motion is not None:  # a ready guess (a way around the obstacles)
                motion = self.motion
            elif self.guess is not None:
                motion = trajectory_guess(self.problem, self.guess)
            else:
                motion = default_guess(self.problem)
            self.notes += motion.notes
            T = float(motion.phase_durations.sum())
            self._phase_guess = np.array([T])
            q, qd, qdd = motion.sample(np.linspace(0.0, T, stage.structure.N + 1))
            x0 = st.point(stage, T, q, qd, qdd)
        else:
            s = slowed_start(previous.solution, self.factors, self.limits)
            x0 = st.point(stage, s.duration, s.q, s.qd, s.qdd)
        att = self._solve_stage(x0, previous)
        self.attempts.append(att)
        self._trajectory = self._to_trajectory(att) if att.success else None
        return att

    def _to_trajectory(self, att: Attempt) -> Trajectory:
        from planner.collocation.solution import to_trajectory

        return to_trajectory(self.problem.robot, self.built.kernels.scheme, att.solution,
                             self.problem)

    def _solve_stage(self, x0: np.ndarray, warm: Attempt | None) -> Attempt:
        stage, T_guess = self.stage, float(self._phase_guess[0])
        # no objective scaling (``scale_objective`` is IPOPT's): FATROP's tolerance is
        # absolute on the dual infeasibility, which a scaled objective inflates (the
        # reference problem scaled to 100 at the guess stalls at 5e-7 and stops)
        scale = 1.0
        num = self._numbers(scale, T_guess)
        near = self.near_start and warm is None  # the first solve, near the optimum
        solver = _solver(stage, "near" if near else "cold")
        t0 = time.perf_counter()
        with interrupts.noted(), native_output_captured([]) as printed:
            sol = solver(x0=np.clip(x0, num.lbx, num.ubx), p=num.p, lbx=num.lbx,
                         ubx=num.ubx, lbg=num.lbg, ubg=num.ubg)
        wall = time.perf_counter() - t0
        stats = dict(solver.stats())
        log = "".join(printed)
        if self.progress is not None:  # after the solve (see the module's docstring)
            its = iterations_of(log)
            for i, it in enumerate(its):
                self.progress(dict(it, elapsed=wall * (i + 1) / len(its)))
        status = status_text(stats)
        out = {k: np.array(v).ravel() for k, v in sol.items()}
        solution = self._exact_ends(st.read(stage, out["x"]))
        numeric = _Numeric(num)
        return Attempt(status, bool(stats.get("success")), int(stats.get("iter_count", 0)),
                       out["x"], out["g"], out["lam_x"], out["lam_g"], solution, numeric,
                       log, wall, scale)

    def _end(self, target) -> tuple:
        """(positions, velocities, accelerations or None) of the start or goal: the
        velocities zero unless given, the positions zero for a tool target (unused)."""
        zero = np.zeros(self.problem.robot.n)
        v = getattr(target, "velocities", None)
        q = getattr(target, "positions", None)
        return (zero if q is None else np.asarray(q, float),
                zero if v is None else np.asarray(v, float),
                end_acceleration(self.problem, target))

    def _exact_ends(self, sol):
        """``sol`` with what the start and goal equalities fix set to their values:
        FATROP meets an equality to a rounding, where the IPOPT transcription's fixed
        variables are exact, and a start or goal on a limit (a range is a hard stop)
        would be past it by that rounding."""
        structure, N = self.stage.structure, self.stage.structure.N
        fix_start, fix_goal = structure.fixed_accelerations
        tool = structure.goal != "joint"
        arrays = (sol.q, sol.qd, sol.qdd)
        for target, node, first, fix in ((self.problem.start, 0, 0, fix_start),
                                         (self.problem.goal, N, int(tool), fix_goal)):
            values = self._end(target)
            for part in range(first, 3 if fix else 2):
                arrays[part][node] = values[part]
        return sol

    def plan_status(self, status: str) -> Status:
        """The plan status of a failed attempt's ``FATROP <flag> (<words>)``."""
        if "maximum iterations" in status:
            return Status.ITERATION_LIMIT
        if "infeasib" in status:
            return Status.INFEASIBLE
        return Status.SOLVER_FAILED

    def explain_failure(self) -> str:
        att = self.attempts[-1]
        reasons = gravity_overloads(self.problem)
        if not reasons:
            worst = _worst_violation(self.problem, self.stage, att)
            if worst:
                reasons.append(worst)
        return (f"{att.status} without a solution"
                + (": " + "; ".join(reasons) if reasons else "") + ".")


class _Numeric:
    """The bounds of one FATROP solve, with the names the shared steps read."""

    def __init__(self, num: st.StageNumbers) -> None:
        self.lbx, self.ubx, self.lbg, self.ubg, self.p = (num.lbx, num.ubx, num.lbg,
                                                          num.ubg, num.p)


def _worst_violation(problem: Problem, stage: st.StageNLP, att: Attempt) -> str:
    """The most violated effort limit at the last iterate, in words."""
    g, num = att.g, att.numeric
    viol = np.maximum(num.lbg - g, g - num.ubg)
    if viol.size == 0 or np.max(viol) <= 1e-6:
        return ""
    rows = stage.rows["effort"]
    worst = np.unravel_index(int(np.argmax(viol[rows])), rows.shape)
    if viol[rows][worst] < 0.5 * np.max(viol):
        return f"the largest constraint violation at the last iterate is {np.max(viol):.3g}"
    k, j = worst
    t = att.solution.t[k]
    name = problem.robot.joint_names[j]
    return (f"the effort limit of joint {name} is exceeded at t = {t:.3g} s by "
            f"{viol[rows][worst] * stage.scales.tau[j]:.3g} at the last iterate")
