"""The collocation method object: one solve of one problem, and everything it owns.

:class:`CollocationSolve` holds the problem, the built NLP, the guess, the fractions of
the limits enforced at each collocation point (:class:`~planner.collocation.bounds.PointFactors`)
and every IPOPT attempt. Its surface:

- :meth:`~CollocationSolve.build`: the NLP of the problem's structure (from the cache
  when this process built it before) and its IPOPT solver;
- :meth:`~CollocationSolve.attempt`: one IPOPT solve under the current bounds (the
  first from the guess, later ones warm from the previous attempt);
- :meth:`~CollocationSolve.tighten`, :meth:`~CollocationSolve.resolve`: what the check
  between points (:func:`planner.check.check_and_resolve`) calls on a method;
- :meth:`~CollocationSolve.verify`: the verification record of the final solution;
- :meth:`~CollocationSolve.explain_failure`: why the last attempt failed, in words;
- :meth:`~CollocationSolve.run`: all of the above, returning a
  :class:`~planner.result.PlanResult` whether or not a solution was found.

:func:`solve` is ``CollocationSolve(problem, ...).run()``.

**Solving the same problem again.** A successful plan leaves its final IPOPT point, its
multipliers, the tightened fractions of the limits and the mesh it ended on in the
bounded cache ``collocation.solutions``, keyed by the NLP (its structure) and every
number of the problem in it (bounds and parameters, the limits enforced in full). When
the same problem is planned again in the process (a replanning loop, a notebook cell run
twice), the first solve starts there, warm, with those multipliers and fractions, on that
mesh: IPOPT confirms the optimum in a few iterations instead of solving from the guess,
and the check between points, the verification and the certificate run as always. The
result is the cold solve's within IPOPT's tolerance; if that warm solve fails, the plan
is solved from the guess as if nothing was remembered. Only plans without a given guess
or mesh are remembered (not the ways around obstacles, nor FATROP's stage form).

**Solving a nearby problem.** The same end (:class:`Remembered`) is the successful
result's ``solver_end``. Given as ``warm_from`` (``planner.plan(problem,
warm_from=previous)``: a replanning loop whose goal moved, another limit), a problem
with the same NLP structure (the same arm, targets' kinds, constraints and mesh size)
starts its first solve there: IPOPT from that point and its multipliers, on that mesh,
with the limits enforced in full (the fractions the check tightened for the other
problem are not carried). The check between points, the verification, the refinement
and the certificate run as on any plan, and if that solve fails the problem is solved
from the guess. An end of another structure is not used (a note says so).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner import caches
from planner.check import MARGIN, Check
from planner.collocation import ik, warm
from planner.collocation.bounds import (
    NumericNLP,
    PointFactors,
    numeric_nlp,
    objective_scale,
    uniform_fractions,
)
from planner.collocation.diagnose import OUT_OF_REACH, failure_message
from planner.collocation.guess import Motion, default_guess, initial_point, trajectory_guess
from planner.collocation.ipopt import SUCCESS, run, solver_for, status_of
from planner.collocation.nlp import BuiltNLP, build_nlp, is_built, structure_of
from planner.collocation.nlp.clearance import (
    clearance_row_values,
    left_row_shortfall,
    obstacle_row_shortfall,
    rows_still_left_out,
    screened_rows,
)
from planner.collocation.nlp.constraints import tighten_constraints
from planner.collocation.nlp.transcription import lay_out
from planner.collocation.settings import setting
from planner.collocation.solution import Solution, pack, to_trajectory, unpack
from planner.collocation.validate import validate
from planner.collocation.verify import defects, integration_error, point_efforts
from planner.limits import Limits
from planner.problem import Problem
from planner.result import (
    FAIL,
    PlanResult,
    Status,
    exported_position_excess,
    exported_position_usage,
    verification_record,
)
from planner.solve import MethodSolve
from planner.trajectory import Trajectory


@dataclass
class Attempt:
    """One IPOPT solve and what came out of it."""

    status: str
    success: bool
    iterations: int
    x: np.ndarray
    g: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    solution: Solution
    numeric: NumericNLP
    log: str
    wall: float
    objective_scale: float


@dataclass(frozen=True, eq=False)
class Remembered:
    """The end of a successful plan, to start the same problem's next solve from.

    Attributes:
        structure: the NLP structure of the problem on its own mesh (the memory's key).
        mesh: the mesh the plan ended on (None: the problem's own uniform mesh);
            refinements: how many refinements led there.
        x, lam_x, lam_g: IPOPT's final point and multipliers on that mesh.
        factors: the fractions of the limits enforced at the end (tightened by the
            check between points).
        objective_scale, phase_guess: the objective's scale and the guessed phase
            durations (the weights of the smoothing term) of that solve.
    """

    structure: object
    mesh: Mesh | None
    refinements: int
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    factors: PointFactors
    objective_scale: float
    phase_guess: np.ndarray


_SOLUTIONS = caches.cache("collocation.solutions", 8)


class CollocationSolve(MethodSolve):
    """One collocation solve of ``problem`` (method 'collocation'), a
    :class:`~planner.solve.MethodSolve`.

    Args:
        problem: the problem; checked at once (:class:`~planner.errors.InputError`).
        guess: a trajectory to start from (e.g. TOPPRA's); default: a smooth quintic
            guess with durations from the limits.
        progress: called with {'iteration', 'objective', 'inf_pr', 'inf_du', 'elapsed'}
            after each IPOPT iteration.
        near_start: the guess is close to the optimum (a solution of a nearby problem):
            the first solve starts with a small barrier parameter, as on a refined mesh
            (:data:`planner.collocation.ipopt.NEAR_OPTIONS`).
        left_out: indices into ``problem.obstacles`` of obstacles whose rows are left
            out of the NLP (far from every guess: see
            :func:`planner.collocation.avoidance.far_obstacles`). After every solve their
            rows are evaluated on the solution
            (:func:`~planner.collocation.nlp.clearance.obstacle_row_shortfall`); an
            obstacle whose rows do not all hold is taken into the NLP and the problem
            solved again from the guess, so a solution returned meets every obstacle's
            rows. The check between points checks every obstacle.
        screen: '' (every clearance row in the NLP), 'rows' or 'pairs': the clearance
            rows far from active at the start of the first solve are left out of the
            NLP (:func:`~planner.collocation.nlp.clearance.screened_rows`: by row, or by
            link shape-obstacle and self pair) and evaluated on every solution by the
            kernels the NLP's rows are; where one falls short of its bound, the rows of
            the left-out ones within SCREEN of active there are taken in and the
            problem solved again from that solution (a near start), until every one
            holds. 'rows' suits a start near the optimum (a solution of a nearby
            problem), 'pairs' a path search's guess (along which the motion's timing
            shifts).
        warm_from: the end of a nearby problem's plan (a result's ``solver_end``): the
            first solve starts there when the structures match (see the module
            docstring).

    Attributes:
        problem, limits: the problem and its effective limits.
        built: the built NLP (after :meth:`build`).
        factors: the fractions of the limits enforced at each collocation point.
        attempts: every IPOPT solve, in order.
        fractions: (N,) each interval's share of its phase (after :meth:`build`).
        notes: what was done, for the result.
        build_time: the wall time of the build [s] (0 when the NLP was cached).
    """

    solver_name = "IPOPT"  # as the result's message names it

    def __init__(self, problem: Problem, *, guess: Trajectory | None = None,
                 progress: Callable[[dict], None] | None = None,
                 mesh: Mesh | None = None, guess_phases: np.ndarray | None = None,
                 motion: Motion | None = None, near_start: bool = False,
                 left_out: tuple[int, ...] = (), screen: str = "",
                 warm_from: Remembered | None = None) -> None:
        validate(problem)
        super().__init__(problem, progress)
        self.left_out = tuple(sorted(left_out))
        self.screen = screen
        self._start_motion: Motion | None = None
        self._nlp_problem: Problem | None = None
        self.near_start = near_start  # the guess is close to this problem's optimum
        self.mesh = mesh
        self.guess_phases = guess_phases
        self.limits: Limits = problem.limits
        self.guess = guess
        self.motion = motion  # a ready guessed motion (the avoidance guess), else None
        self.built: BuiltNLP | None = None
        self.factors: PointFactors | None = None
        self.attempts: list[Attempt] = []
        self.fractions: np.ndarray | None = None
        self._phase_guess: np.ndarray | None = None
        self._trajectory: Trajectory | None = None
        self.refinements = 0  # mesh refinements before this object's mesh
        self.interval_error: np.ndarray | None = None  # per interval, after verify()
        # its position part (relative to the largest joint step), after verify()
        self.interval_error_position: np.ndarray | None = None
        self.last_check: Check | None = None
        self.remembered: Remembered | None = None  # where the first solve starts, if set
        self.warm_from = warm_from  # a nearby problem's end, offered by the caller
        self.neighbour = False  # self.remembered is that nearby problem's end
        # the previous mesh's end, whose multipliers start the first solve (refine())
        self.carried: warm.MeshEnd | None = None
        self.final: CollocationSolve = self  # the solve on the last mesh (after refine)
        self.meshes: list[list[int]] = []  # IPOPT iterations per solve, per mesh (refine)

    # -- the steps ------------------------------------------------------------------
    @property
    def nlp_problem(self) -> Problem:
        """The problem as the NLP holds it: without the obstacles :attr:`left_out`."""
        if not self.left_out:
            return self.problem
        if self._nlp_problem is None:
            kept = tuple(o for i, o in enumerate(self.problem.obstacles)
                         if i not in self.left_out)
            self._nlp_problem = dataclasses.replace(self.problem, obstacles=kept)
        return self._nlp_problem

    def build(self) -> BuiltNLP:
        """The NLP of the problem's structure (built once per process and structure),
        with its cold-start IPOPT solver; the limits enforced in full at every point."""
        structure = structure_of(self.nlp_problem)
        if self.mesh is not None:
            structure = dataclasses.replace(structure,
                                            phase_intervals=self.mesh.phase_intervals)
        t0 = time.perf_counter()
        left = self._screened(structure) if self.screen else ()
        fresh = not is_built(structure, left)
        self.built = build_nlp(structure, left)
        if fresh:
            solver_for(self.built, "cold")  # making the IPOPT solver is part of the build
            self.build_time = time.perf_counter() - t0
            self.notes += self.built.notes
        self.factors = PointFactors.ones(self.built.layout, self.built.structure)
        for c in self.built.structure.constraints:  # e.g. the clearance at a given point
            self.notes += c.start_notes(self.nlp_problem, self.built.layout, self.factors)
        self.fractions = self._fractions(self.built.layout)
        return self.built

    def _fractions(self, lay) -> np.ndarray:
        return uniform_fractions(lay) if self.mesh is None \
            else np.asarray(self.mesh.fractions, float)

    def _screened(self, structure) -> tuple[int, ...]:
        """The clearance rows of ``structure`` to leave out (:attr:`screen`), judged at
        the first solve's start with the margin in full."""
        laid = lay_out(structure)
        lay = laid.layout
        if not lay.clearance_rows:
            return ()
        fractions = self._fractions(lay)
        motion = self._guess_motion()
        x0 = initial_point(lay, laid.kernels.scales, motion, fractions)
        num = numeric_nlp(self.nlp_problem, laid, factors=PointFactors.ones(lay, structure),
                          fractions=fractions, phase_guess=motion.phase_durations,
                          regularization=setting(self.problem, "regularization"))
        return screened_rows(laid, x0, num.p, num.lbg, self.screen)

    def attempt(self) -> Attempt:
        """One IPOPT solve under the current bounds: the first from the guess; later ones
        warm from the previous attempt, slowed down into the tightened bounds. With
        obstacles :attr:`left_out`, each one whose rows do not hold on the solution is
        taken into the NLP and the solve started again from this object's guess (which
        avoids every obstacle; the solution may run through the one taken in), until all
        hold. With clearance rows screened out (:attr:`screen`), those that fall short
        on the solution are taken in and the solve repeated from it; a failed solve
        (not one its progress callable stopped) is repeated from the guess with every
        row in, as without screening."""
        att = self._attempt()
        if self.built.left and not att.success and att.status != "User_Requested_Stop":
            self._take_in_every_row()  # as the solve without screening would have gone
            att = self._attempt(fresh=True)
        while att.success:
            late = self._uncertified(att) if self.left_out else ()
            if late:
                self._take_in(late)
                att = self._attempt(fresh=True)
                continue
            short = left_row_shortfall(self.built, att.g, att.numeric.lbg)
            if not len(short):
                break
            self._take_in_rows(att, short)
            att = self._solve(att.x, None, near=True)
            self._record(att)
        return att

    def _uncertified(self, att: Attempt) -> tuple[int, ...]:
        """The obstacles left out whose rows do not all hold at ``att``'s solution."""
        return tuple(i for i in self.left_out if obstacle_row_shortfall(
            self.built, att.x, self.fractions, self.problem.obstacles[i],
            self.problem.clearance, self.factors.clearance) > 0.0)

    def _take_in(self, late: tuple[int, ...]) -> None:
        """Put the obstacles ``late`` (indices) into the NLP: build it anew, keeping the
        fractions of the limits and the raised clearance margins."""
        from planner.geometry.clearance import obstacle_label  # geometry sits above

        factors = self.factors
        names = ", ".join(obstacle_label(self.problem.obstacles[i], i) for i in late)
        self.left_out = tuple(i for i in self.left_out if i not in late)
        self._nlp_problem = None
        self.build()
        self.factors = factors
        self.notes.append(f"clearance: {names} taken into the NLP (its rows, left out as "
                          "far from the guess, did not all hold on a solution); solved "
                          "again from the guess")

    def _take_in_rows(self, att: Attempt, short: np.ndarray) -> None:
        """Put into the NLP the screened-out rows that are within SCREEN of their bound
        at ``att``'s solution (``short`` among them, which fall short there): build it
        anew without the others, keeping the fractions of the limits and the margins."""
        left = rows_still_left_out(self.built, att.g, att.numeric.lbg, short)
        t0 = time.perf_counter()
        fresh = not is_built(self.built.structure, left)
        self.built = build_nlp(self.built.structure, left)
        if fresh:
            solver_for(self.built, "near")
            self.build_time += time.perf_counter() - t0
        self.notes.append(
            f"clearance: {len(short)} clearance rows left out of the NLP (far from active "
            "at the start) fell short on a solution: taken in with the left-out rows near "
            f"active there ({len(self.built.left)} still left out), and solved again from "
            "that solution")

    def _take_in_every_row(self) -> None:
        """Put every screened-out row into the NLP (after a failed solve)."""
        t0 = time.perf_counter()
        fresh = not is_built(self.built.structure)
        self.built = build_nlp(self.built.structure)
        if fresh:
            self.build_time += time.perf_counter() - t0
        self.notes.append("clearance: the solve with the rows far from active left out of "
                          "the NLP failed; solved again from the guess with every row in")

    def _record(self, att: Attempt) -> None:
        self.attempts.append(att)
        self._trajectory = to_trajectory(self.problem.robot, self.built.kernels.scheme,
                                         att.solution, self.problem) if att.success else None

    def _attempt(self, fresh: bool = False) -> Attempt:
        """One solve (see :meth:`attempt`); ``fresh``: from the guess, whatever came
        before."""
        built, lay = self.built, self.built.layout
        scales = built.kernels.scales
        previous = self.attempts[-1] if self.attempts and not fresh else None
        if previous is None and self.remembered is not None and not fresh:
            memo = self.remembered  # the same problem's last solution, warm
            if self.neighbour:  # another problem's: this one's limits in full, own weights
                self._phase_guess = default_guess(self.problem).phase_durations
            else:
                self.factors = copy.deepcopy(memo.factors)
                self._phase_guess = memo.phase_guess
            x = np.asarray(memo.x, float)  # a nearby problem's: clipped into these bounds
            start = Attempt("remembered", True, 0, x, None, memo.lam_x, memo.lam_g,
                            None, None, "", 0.0, memo.objective_scale)
            att = self._solve(x, start)
            self._record(att)
            return att
        if previous is None:
            motion = self._guess_motion()
            if not fresh:
                self.notes += motion.notes
            self._phase_guess = motion.phase_durations
            x0 = initial_point(lay, scales, motion, self.fractions)
            if self.carried is not None and not fresh:  # a refined mesh, warm from the last
                previous = self._carried_start(x0)
        else:
            x0 = pack(lay, scales, slowed_start(previous.solution, self.factors, self.limits))
        att = self._solve(x0, previous)
        self._record(att)
        return att

    def _guess_motion(self) -> Motion:
        """The motion the first solve starts from (made once)."""
        if self._start_motion is None:
            if self.motion is not None:
                motion = self.motion
            elif self.guess is not None and self.guess_phases is not None:
                motion = resampled_guess(self.guess, self.guess_phases, *(
                    [] if self.refinements else ["guess: a solution of a nearby problem"]))
            elif self.guess is not None:
                motion = trajectory_guess(self.problem, self.guess)
            else:
                motion = default_guess(self.problem)
            self._start_motion = motion
        return self._start_motion

    def _numbers(self, scale: float) -> NumericNLP:
        """The bounds and parameters of the next solve, with the objective scaled by
        ``scale``."""
        return numeric_nlp(self.nlp_problem, self.built, factors=self.factors,
                           fractions=self.fractions, phase_guess=self._phase_guess,
                           regularization=setting(self.problem, "regularization"),
                           objective_scale=scale)

    def _carried_start(self, x0: np.ndarray) -> Attempt:
        """The warm start of the first solve on a refined mesh: the previous mesh's
        multipliers on this mesh (:mod:`planner.collocation.warm`) and, with
        ``refine_start`` 'multipliers_and_limits', its tightened fractions of the limits
        (:attr:`factors`), with that solve's objective scale."""
        end, lay = self.carried, self.built.layout
        scheme = self.built.kernels.scheme
        if setting(self.problem, "refine_start") == "multipliers_and_limits":
            self.factors = warm.carried_factors(end, lay, self.fractions)
        lam_x, lam_g = warm.mapped_multipliers(end, lay, self.fractions, scheme)
        num = self._numbers(end.objective_scale)
        x = np.clip(x0, num.lbx, num.ubx)
        fixed_t = bool(np.all(num.lbx[lay.t_interval] == num.ubx[lay.t_interval]))
        lam_g = warm.chain_multipliers(self.built.nlp, lay, x, num.p, lam_x, lam_g, fixed_t)
        return Attempt("carried", True, 0, x, None, lam_x, lam_g, None, None, "", 0.0,
                       end.objective_scale)

    def _solve(self, x0: np.ndarray, warm: Attempt | None,
               near: bool | None = None) -> Attempt:
        """One IPOPT solve from ``x0`` (warm: with ``warm``'s multipliers); ``near``
        (default: on a refined mesh or with :attr:`near_start`) starts a cold one with
        the near start's options. The rows a screened NLP leaves out are evaluated on
        the solution (the attempt's g holds them)."""
        problem, built = self.problem, self.built
        if warm is not None:
            scale = warm.objective_scale
        elif setting(problem, "scale_objective"):
            scale = objective_scale(built, x0, self._numbers(1.0).p)
        else:
            scale = 1.0
        num = self._numbers(scale)
        args = {"x0": np.clip(x0, num.lbx, num.ubx), "p": num.p, "lbx": num.lbx,
                "ubx": num.ubx, "lbg": num.lbg, "ubg": num.ubg}
        if warm is not None:
            args.update(lam_x0=warm.lam_x, lam_g0=warm.lam_g)
        # the first solve on a refined mesh starts near the optimum (the previous mesh's)
        if near is None:
            near = self.refinements or self.near_start
        if warm is not None:
            start = "refined" if warm.status == "carried" else "warm"
            if self.neighbour:  # another problem's end: the refined mesh's barrier 1e-6
                start = "refined"
        else:
            start = "near" if near else "cold"
        sol, stats, log, wall = run(built, start, args, self.progress, scale)
        status = str(stats.get("return_status", "unknown"))
        solution = unpack(sol["x"], built.layout, built.kernels.scales, self.fractions)
        if built.left:
            left = np.asarray(built.left, int)
            sol["g"][left] = clearance_row_values(built.laid, sol["x"], num.p, left)[left]
        return Attempt(status, status in SUCCESS, int(stats.get("iter_count", 0)), sol["x"],
                       sol["g"], sol["lam_x"], sol["lam_g"], solution, num, log, wall, scale)

    # -- what the check between points calls ----------------------------------------
    @property
    def trajectory(self) -> Trajectory | None:
        """The trajectory of the last successful attempt (None after a failure)."""
        return self._trajectory

    def tighten(self, check: Check) -> str:
        """Lower the bounds at the collocation points of every interval where ``check``
        found an excess (see :meth:`PointFactors.tighten`)."""
        lay = self.built.layout
        count = self.factors.tighten(check, lay.midpoints, MARGIN)
        words = [f"{count} interval bounds"] if count else []
        words += tighten_constraints(self.problem, self.built.structure, self.factors,
                                     check, MARGIN, lay.midpoints)  # each constraint's
        return ", ".join(words)

    def resolve(self) -> bool:
        """Solve again (warm) under the tightened bounds; whether that solve succeeded."""
        return self.first_solve()

    # -- the outcome ----------------------------------------------------------------
    def plan_status(self, status: str) -> Status:
        """The plan status of a failed attempt's solver status."""
        return status_of(status)

    def objective_value(self, sol: Solution) -> float:
        """The problem's objective (without any smoothing term) at ``sol``."""
        problem = self.problem
        w = problem.objective
        value = w.time_weight * sol.duration
        if w.torque_weight:
            tau, tau_mid = point_efforts(problem.robot, sol)
            load = np.sum((tau / self.limits.effort) ** 2, axis=1)
            load_mid = np.sum((tau_mid / self.limits.effort) ** 2, axis=1) \
                if tau_mid is not None else 0.0
            scheme = self.built.kernels.scheme
            value += w.torque_weight * float(np.sum(scheme.quadrature(
                load[:-1], load_mid, load[1:], np.diff(sol.t))))
        return float(value)

    def verify(self, check: Check, resolves: int) -> dict:
        """The verification record of the last attempt's solution, whose check between
        points is ``check`` (see :func:`planner.result.verification_record`)."""
        t0 = time.perf_counter()
        scheme = self.built.kernels.scheme
        sol = self.attempts[-1].solution
        d = defects(scheme, sol)
        ie = integration_error(self.problem.robot, scheme, sol)
        self.interval_error = ie["per_interval"]
        self.interval_error_position = ie["per_interval_position"]
        weight = setting(self.problem, "regularization") \
            if self.built.structure.regularized else 0.0
        lim = self.limits
        exported = exported_position_usage(self.trajectory, lim.lower, lim.upper,
                                           self.problem.output_rate)
        h = np.diff(sol.t)
        mesh = {"intervals": int(len(h)), "min_interval": float(h.min()),
                "max_interval": float(h.max()), "refinements": self.refinements}
        measured = dict(max_defect=max(d.values()), max_defect_position=d["q"],
                        max_defect_velocity=d["qd"], defect_tolerance=DEFECT_TOLERANCE,
                        max_integration_error=ie["position"],
                        max_integration_error_velocity=ie["velocity"],
                        integration_error_relative=ie["relative"],
                        accuracy_tolerance=self.problem.collocation.accuracy,
                        integration_note=ie["reason"], exported_position_usage=exported,
                        mesh=mesh, regularization=weight)
        return verification_record(check, resolves, time=time.perf_counter() - t0, **measured)

    def explain_failure(self) -> str:
        """Why the last attempt failed, in words (see :mod:`planner.collocation.diagnose`)."""
        return failure_message(self.nlp_problem, self.built, self.attempts[-1])

    def refine(self, result: PlanResult) -> PlanResult:
        """While the accuracy or the check between points fails, refine the mesh where
        the error is and solve again from the previous solution (see
        :func:`refined_mesh`): the last result, solved or not."""
        current = self
        rounds = setting_or(self.problem, "mesh_rounds")
        history = [result]
        solves = [self]
        while (not result.success and result.status in REFINABLE
               and current.refinements < rounds and current.trajectory is not None):
            mesh = refined_mesh(current, result)
            if mesh is None:
                result.notes.append(
                    f"mesh: cannot refine past {current.built.layout.N} intervals "
                    f"(collocation.max_intervals {self.problem.collocation.max_intervals})")
                break
            sol = current.attempts[-1].solution
            nxt = CollocationSolve(self.problem, guess=current.trajectory,
                                   progress=self.progress, mesh=mesh,
                                   guess_phases=sol.durations, left_out=current.left_out)
            nxt.refinements = current.refinements + 1
            start = setting(self.problem, "refine_start")
            if start != "near":
                nxt.carried = current.mesh_end()
            nxt.notes = list(result.notes) + [
                f"mesh: round {nxt.refinements}, {current.built.layout.N} -> "
                f"{mesh.intervals} intervals ({why_refined(result)}); solved again from the "
                "previous solution" + CARRIED_WORDS[start]]
            if mesh.capped:
                nxt.notes.append(f"mesh: round {nxt.refinements} stopped at {mesh.capped}; "
                                 "the intervals still above the accuracy wait for the next "
                                 "round, the worst split first")
            result = nxt.run_mesh()
            history.append(result)
            solves.append(nxt)
            current = nxt
        self.final = current
        self.meshes = [[a.iterations for a in s.attempts] for s in solves]
        if len(history) > 1:
            result.iterations = sum(r.iterations for r in history)
            result.build_time = sum(r.build_time for r in history)
            result.solve_time = sum(r.solve_time for r in history)
            result.log = "\n".join(r.log for r in history)
            if result.success:
                result.message = solved_message(result, self.solver_name, len(history))
        if result.trajectory is not None and result.verification:
            m = result.verification["mesh"]
            result.notes.append(
                f"mesh: {m['intervals']} intervals after {m['refinements']} refinement(s), "
                f"interval lengths {m['min_interval']:.4g} to {m['max_interval']:.4g} s")
        return result

    def mesh_end(self) -> warm.MeshEnd:
        """The end of the last solve on this mesh, for a refined mesh's warm start."""
        att = self.attempts[-1]
        return warm.MeshEnd(self.built.layout, np.asarray(self.fractions, float),
                            np.asarray(att.solution.durations, float),
                            np.asarray(att.lam_x, float).ravel(),
                            np.asarray(att.lam_g, float).ravel(), att.numeric.lbx,
                            att.numeric.ubx, copy.deepcopy(self.factors),
                            float(att.objective_scale))

    # -- solving the same problem again ---------------------------------------------
    def _remembers(self) -> bool:
        """Whether this solve is one the memory serves: the problem's own start and
        mesh, IPOPT."""
        return (type(self) is CollocationSolve and self.guess is None and self.motion is None
                and self.mesh is None and self.refinements == 0 and not self.near_start)

    def memory_key(self) -> tuple:
        """The problem as the solve sees it (after :meth:`build`): the structure, a
        digest of every bound and parameter with the limits enforced in full, and what
        steers the solve and its verdict besides (the collocation options: accuracy,
        mesh rounds, re-solves, ...; the output rate of the exported rows' check)."""
        lay = self.built.layout
        num = numeric_nlp(self.nlp_problem, self.built,
                          factors=PointFactors.ones(lay, self.built.structure),
                          fractions=self.fractions, phase_guess=np.ones(lay.P),
                          regularization=setting(self.problem, "regularization"))
        digest = hashlib.sha256()
        for part in (num.lbx, num.ubx, num.lbg, num.ubg, num.p):
            digest.update(np.ascontiguousarray(part, float).tobytes())
        digest.update(repr((self.problem.collocation, float(self.problem.output_rate),
                            self.problem.method)).encode())
        return (self.built.structure, digest.hexdigest())

    def run(self) -> PlanResult:
        """:meth:`MethodSolve.run`, from the remembered end of the same problem's last
        successful plan when there is one (see the module docstring)."""
        if not self._remembers():
            return super().run()
        self.build()
        key = self.memory_key()
        memo = _SOLUTIONS.get(key)
        neighbour = memo is None and self._usable(self.warm_from, key)
        if neighbour:
            memo = self.warm_from
        if memo is None:
            return self._remember(key, self.refine(self.run_once()))
        again = CollocationSolve(self.problem, progress=self.progress, mesh=memo.mesh)
        again.refinements = memo.refinements
        again.remembered = memo
        again.neighbour = neighbour
        again.build_time = self.build_time
        result = again.refine(again.run_once()) if neighbour else again.run_once()
        if result.success:
            result.notes.append(
                "start: the solution of the nearby problem given as warm_from, with its "
                "multipliers (solved warm, this problem's limits in full)" if neighbour
                else "start: the last solution of this same problem, with its "
                     "multipliers and tightened limits (solved again warm)")
            return again._remember(key, result)
        fresh = CollocationSolve(self.problem, progress=self.progress)
        fresh.notes.append(
            "start: the nearby problem's solution (warm_from) did not lead to a solution; "
            "solved from the guess" if neighbour else
            "start: the remembered solution of this problem did not solve again; solved "
            "from the guess")
        return fresh._remember(key, fresh.refine(fresh.run_once()))

    def _usable(self, end: Remembered | None, key: tuple) -> bool:
        """Whether ``end`` (a ``warm_from``) can start this problem: an IPOPT end of
        the same NLP structure; a note says why not otherwise."""
        if end is None:
            return False
        if not isinstance(end, Remembered):
            raise TypeError("warm_from: expected a result's solver_end, got "
                            f"{type(end).__name__}")
        if end.structure != key[0]:
            self.notes.append("start: the result given as warm_from is of another NLP "
                              "structure (arm, targets, constraints or mesh size); solved "
                              "from the guess")
            return False
        return True

    def _remember(self, key: tuple, result: PlanResult) -> PlanResult:
        """Keep the end of ``result`` (this solve's, after :meth:`refine`) under ``key``
        when it succeeded, and give it to the result as its ``solver_end``; returns
        ``result``."""
        end = self.final
        if result.success and end.attempts and end._phase_guess is not None:
            att = end.attempts[-1]
            result.solver_end = Remembered(
                key[0], end.mesh, end.refinements, np.array(att.x, float).ravel(),
                np.array(att.lam_x, float).ravel(), np.array(att.lam_g, float).ravel(),
                copy.deepcopy(end.factors), float(att.objective_scale),
                np.asarray(end._phase_guess, float))
            _SOLUTIONS.put(key, result.solver_end)
        return result

    # -- the steps of MethodSolve.run ------------------------------------------------
    @property
    def max_resolves(self) -> int:
        return setting(self.problem, "refine_rounds")

    def prepare(self) -> bool:
        self.build()
        return True

    def first_solve(self) -> bool:
        return self.attempt().success

    def outcome(self, refinement, solve_time: float) -> PlanResult:
        """The result on this object's mesh (see :meth:`_result`)."""
        if refinement is not None:
            self.notes += refinement.notes
        if any(a.status == "Solved_To_Acceptable_Level" for a in self.attempts):
            self.notes.append("IPOPT stopped at its acceptable tolerance in at least one solve")
        return self._result(refinement, solve_time)

    # one mesh only: build, solve, check between points, verify (tests and the mesh
    # refinement call it)
    run_mesh = MethodSolve.run_once

    def _result(self, refinement, solve_time: float) -> PlanResult:
        problem, att = self.problem, self.attempts[-1]
        scheme = self.built.kernels.scheme
        iterations = sum(a.iterations for a in self.attempts)
        # what CasADi printed while making the guess goes into the log, not the terminal
        log = "\n".join([*filter(None, [ik.take_messages()]), *(a.log for a in self.attempts)])
        common = dict(problem=problem, method="collocation", iterations=iterations,
                      build_time=self.build_time, solve_time=solve_time, scheme=scheme.name,
                      intervals=self.built.layout.N, log=log,
                      notes=self.notes, solver_status=att.status)
        if not att.success:
            last = to_trajectory(problem.robot, scheme, att.solution, problem)
            message = self.explain_failure()
            status = Status.UNREACHABLE if OUT_OF_REACH in message \
                else self.plan_status(att.status)
            return PlanResult(success=False, status=status, message=message, trajectory=last,
                              **common)
        check = refinement.check
        traj = self.trajectory
        record = self.verify(check, refinement.resolves)
        self.last_check = check
        common.update(trajectory=traj, objective=self.objective_value(att.solution),
                      limit_usage=check.limit_usage(), verification=record)
        verdict = record["checks"]
        if not refinement.passed or verdict["positions"] == FAIL or verdict["limits"] == FAIL:
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS,
                              message=limits_message(check, record, traj, self.limits,
                                                     problem.output_rate), **common)
        if verdict["accuracy"] == FAIL or verdict["defects"] == FAIL:
            return PlanResult(success=False, status=Status.INACCURATE,
                              message=accuracy_message(record), **common)
        reached = tuple(float(traj.node_times[self.built.layout.target_node(i)])
                        for i in range(len(problem.via) + 1))
        result = PlanResult(success=True, status=Status.SOLVED, message="",
                            target_times=reached, **common)
        result.message = solved_message(result, self.solver_name)
        return result


def solved_message(result: PlanResult, solver: str = "IPOPT", meshes: int = 1) -> str:
    """The message of a solved ``result``: objective kind, duration, objective value and
    the solver's iterations (over how many meshes, when more than one)."""
    kind = result.problem.objective.kind.replace("_", " ")
    over = f" over {meshes} meshes" if meshes > 1 else ""
    return (f"{kind}: {result.duration:.6g} s, objective {result.objective:.6g}, "
            f"{result.iterations} {solver} iterations{over}")


# What the refinement's note adds per collocation.refine_start.
CARRIED_WORDS = {"near": "", "multipliers": " and its multipliers",
                 "multipliers_and_limits": ", its multipliers and tightened limits"}
# Statuses a finer mesh may cure.
REFINABLE = (Status.INACCURATE, Status.LIMITS_BETWEEN_POINTS)
DEFECT_TOLERANCE = 1e-6  # largest accepted residual of the scheme's equations [rad, m, /s]
# The assumed order of the relative local error in the interval length, per scheme (the
# measured rates are 3 to 4 for Hermite–Simpson, 2 for the trapezoidal rule; lower is
# the safer guess: more pieces).
ERROR_ORDER = {"hermite_simpson": 3.0, "trapezoidal": 2.0}
MAX_SPLIT = 8  # most pieces one interval is split into per round
# The most a round may multiply the intervals by (or add ROUND_MIN_ADDED, when more): a
# round's solve costs about its intervals times its iterations, and splits beyond this
# wait for the next round (the worst intervals first; the round's note says so).
ROUND_GROWTH = 2.0
ROUND_MIN_ADDED = 50


@dataclass(frozen=True)
class Mesh:
    """A non-uniform mesh: intervals per phase, and each interval's share of its phase.

    Attributes:
        phase_intervals: intervals in each phase.
        fractions: (N,) each interval's share of its phase duration (summing to 1 per
            phase).
        capped: the cap that left splits out of this mesh ('' when none did): the
            refinement says so in its note.
    """

    phase_intervals: tuple[int, ...]
    fractions: np.ndarray
    capped: str = ""

    @property
    def intervals(self) -> int:
        return int(sum(self.phase_intervals))


def setting_or(problem: Problem, name: str):
    return getattr(problem.collocation, name)


def why_refined(result: PlanResult) -> str:
    v = result.verification
    if result.status == Status.INACCURATE:
        return (f"integration error {v['integration_error_relative']:.3g} above "
                f"{v['accuracy_tolerance']:g}")
    return "a limit exceeded between points"


def limits_message(check: Check, record: dict, trajectory: Trajectory | None = None,
                   limits=None, rate: float | None = None) -> str:
    """Why the limits failed: an exported row out of its position range (naming the
    joint, the row's time and the value when ``trajectory``, ``limits`` and ``rate`` are
    given), or the check between points."""
    if record["checks"]["positions"] == FAIL and check.passed_kind("position"):
        where = ""
        if trajectory is not None and limits is not None and rate is not None:
            where = exported_position_excess(trajectory, limits.lower, limits.upper, rate)
        return (f"an exported row leaves a position range{': ' + where if where else ''} "
                f"(usage {record['exported_position_usage']:.9f}, tolerance 0)")
    return ("the limits could not be met between the collocation points: "
            + check.describe() + "; try more intervals")


def accuracy_message(record: dict) -> str:
    mesh = record["mesh"]
    where = f" on {mesh['intervals']} intervals after {mesh['refinements']} mesh refinement(s)"
    if record["integration_note"]:
        return f"the accuracy could not be verified: {record['integration_note']}{where}"
    if record["checks"]["accuracy"] == FAIL:
        return (f"the planned efforts do not reproduce the motion accurately enough: local "
                f"integration error {record['integration_error_relative']:.3g} (relative), "
                f"tolerance {record['accuracy_tolerance']:g} (collocation.accuracy){where}; "
                "allow more intervals or mesh rounds, or a larger collocation.accuracy")
    return (f"the collocation equations are not met: largest defect "
            f"{record['max_defect']:.3g} above {record['defect_tolerance']:g}")


def refined_mesh(solve: CollocationSolve, result: PlanResult) -> Mesh | None:
    """The mesh of ``solve`` with its worst intervals split.

    An interval whose relative integration error ``e`` exceeds the tolerance ``A`` is
    split into ``ceil((e / (A / 2)) ** (1 / order))`` equal pieces (2 to
    :data:`MAX_SPLIT`); an interval where the check between points found a limit
    exceeded is split in two. ``e`` is the error the interval will have on the new mesh
    as far as the split itself decides it (:func:`predicted_errors`): the position part
    of the relative error is measured against the largest joint step of the whole
    motion, which shrinks when the interval holding it is split, so an interval left
    whole can rise above ``A`` by the split of another and is split in the same round.
    The worst intervals go first when ``collocation.max_intervals`` or the growth of one
    round (:data:`ROUND_GROWTH` times the intervals, or :data:`ROUND_MIN_ADDED` more)
    caps the total; the mesh's
    ``capped`` says which cap left splits out. None when nothing can be split.
    """
    lay = solve.built.layout
    opts = solve.problem.collocation
    N = lay.N
    pieces = np.ones(N, int)
    err = getattr(solve, "interval_error", None)
    score = None
    order = ERROR_ORDER.get(opts.scheme, 2.0)
    if err is not None and result.verification.get("checks", {}).get("accuracy") == FAIL:
        e = np.where(np.isfinite(err), err, 1e6)
        if not np.isfinite(err).all():  # the integrator stopped: split everywhere
            pieces[:] = 2
        else:
            position = getattr(solve, "interval_error_position", None)
            steps = joint_steps(solve.attempts[-1].solution) if solve.attempts else None
            pieces, e = accuracy_pieces(e, position, steps, opts.accuracy, order)
        score = e
    check = getattr(solve, "last_check", None)
    if check is not None:
        for kind in check.window:
            if not check.passed_kind(kind):
                bad = np.any(check.over(kind), axis=1)
                pieces = np.where(bad, np.maximum(pieces, 2), pieces)
    extra = pieces - 1
    if opts.max_intervals - N <= 0 or not extra.any():
        return None
    room, capped = opts.max_intervals - N, ""
    growth = max(int(np.ceil((ROUND_GROWTH - 1.0) * N)), ROUND_MIN_ADDED)
    if extra.sum() > min(room, growth):  # the worst intervals first
        capped = "collocation.max_intervals" if room <= growth else (
            f"one round's growth ({ROUND_GROWTH:g} times the intervals, or "
            f"{ROUND_MIN_ADDED} more)")
        room = min(room, growth)
        score = score if score is not None else extra.astype(float)
        keep = np.zeros(N, int)
        for j in np.argsort(-score, kind="stable"):
            take = min(extra[j], room - keep.sum())
            keep[j] = take
            if keep.sum() >= room:
                break
        extra = keep
        pieces = extra + 1
    w = np.repeat(solve.fractions / pieces, pieces)
    phase_of = np.repeat(lay.phase_of, pieces)
    counts = tuple(int(c) for c in np.bincount(phase_of, minlength=lay.P))
    return Mesh(counts, w, capped)


def joint_steps(sol: Solution) -> np.ndarray:
    """The largest joint step |q_{j+1} - q_j| of each interval [rad or m], shape (N,)."""
    return np.max(np.abs(np.diff(sol.q, axis=0)), axis=1)


def predicted_errors(error: np.ndarray, position: np.ndarray | None,
                     steps: np.ndarray | None, pieces: np.ndarray) -> np.ndarray:
    r"""The relative error each interval of the current mesh would show, still whole,
    once the intervals are split into ``pieces``: the position part ``position`` (N,)
    of ``error`` (N,) grows by the factor the largest joint step shrinks,
    :math:`\max_j s_j / \max_j (s_j / p_j)` with the steps ``steps`` (N,) (a piece of
    an interval is taken to move its share of the step, which can only overstate the
    factor); the velocity part is over the largest joint speed, which more nodes can
    only raise. Without the parts (``position`` or ``steps`` None) ``error`` as it is.
    """
    if position is None or steps is None or len(position) != len(error):
        return error
    largest = float(np.max(steps))
    after = float(np.max(steps / pieces))
    if largest <= 0.0 or after <= 0.0:
        return error
    pos = np.minimum(np.where(np.isfinite(position), position, error), error)
    # the velocity part is the rest of the maximum: where the position part is smaller,
    # the error is the velocity part
    vel = np.where(pos < error, error, 0.0)
    return np.maximum(pos * (largest / after), vel)


def accuracy_pieces(error: np.ndarray, position: np.ndarray | None,
                    steps: np.ndarray | None, accuracy: float, order: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """How many pieces each interval is split into for the accuracy ``accuracy``, and the
    predicted errors they were chosen from (:func:`refined_mesh`): until no interval's
    predicted error (:func:`predicted_errors`, with the splits chosen so far) exceeds
    ``accuracy`` unless it is split, each one above is split into
    ``ceil((e / (accuracy / 2)) ** (1 / order))`` pieces (2 to :data:`MAX_SPLIT`)."""
    pieces = np.ones(len(error), int)
    e = error
    for _ in range(MAX_SPLIT * len(error)):  # pieces only grow, to MAX_SPLIT at most
        e = predicted_errors(error, position, steps, pieces)
        want = np.ceil((e / (0.5 * accuracy)) ** (1.0 / order))
        new = np.where(e > accuracy, np.clip(want, 2, MAX_SPLIT), 1).astype(int)
        new = np.maximum(new, pieces)
        if np.array_equal(new, pieces):
            break
        pieces = new
    return pieces, e


def resampled_guess(traj: Trajectory, phase_durations: np.ndarray,
                    note: str = "guess: the previous mesh's solution") -> Motion:
    """A solved trajectory as the guess on a finer mesh of the same phases: its phase
    durations, and its interpolant sampled at the new points."""
    def sample(t: np.ndarray):
        s = traj.evaluate(np.clip(np.asarray(t, float), 0.0, traj.duration))
        return s.q, s.qd, s.qdd

    pts = traj.evaluate(np.concatenate([[0.0], np.cumsum(phase_durations)])
                        .clip(0.0, traj.duration)).q
    return Motion(np.asarray(phase_durations, float), sample, pts, [note])


def slowed_start(sol: Solution, factors: PointFactors, limits: Limits,
                 margin: float = MARGIN) -> Solution:
    """``sol`` slowed down uniformly in time so that its velocities and accelerations
    keep the tightened bounds at every point, with a small margin.

    Slowing by a factor ``lam`` (durations times ``lam``, velocities over ``lam``,
    accelerations over ``lam^2``) keeps every collocation equation satisfied, so the
    re-solve starts from a point that satisfies the equations and lies inside the
    tightened velocity and acceleration bounds (efforts, whose gravity part does not
    scale, nearly so) instead of one pushed onto those bounds.
    """
    lam = 1.0
    for pts_v, pts_a, f in ((sol.qd, sol.qdd, factors.node), (sol.qd_mid, sol.qdd_mid,
                                                                factors.mid)):
        if not len(pts_v):
            continue
        lam = max(lam, float(np.max(np.abs(pts_v) / (limits.velocity * f["velocity"]))))
        acc = np.where(np.isfinite(limits.acceleration), limits.acceleration, np.inf)
        lam = max(lam, float(np.sqrt(np.max(np.abs(pts_a) / (acc * f["acceleration"])))))
    lam *= 1.0 + margin
    return Solution(sol.durations * lam, sol.t * lam, sol.t_mid * lam, sol.q, sol.qd / lam,
                    sol.qdd / lam**2, sol.q_mid, sol.qd_mid / lam, sol.qdd_mid / lam**2)


def solve(problem: Problem, *, guess: Trajectory | None = None,
          progress: Callable[[dict], None] | None = None,
          warm_from: Remembered | None = None) -> PlanResult:
    """Plan ``problem`` by direct collocation: ``CollocationSolve(...).run()``;
    ``warm_from``: a nearby problem's result's ``solver_end`` to start from (IPOPT,
    without obstacles: see the module docstring).

    Returns:
        The result; ``success`` is False (with a status and a message saying what failed)
        when no trajectory within the limits was found.

    Raises:
        InputError: the problem is wrong as given.
    """
    if problem.obstacles and guess is None:  # by either solver
        from planner.collocation.avoidance import solve_avoiding

        result = solve_avoiding(problem, progress=progress)
        if warm_from is not None:
            result.notes.append("start: warm_from is not used with obstacles (the ways "
                                "around them are searched anew)")
        return result
    cls = solve_class(problem)
    if cls is not CollocationSolve:
        result = cls(problem, guess=guess, progress=progress).run()
        if warm_from is not None:
            result.notes.append(f"start: warm_from is not used by {cls.solver_name}")
        return result
    return cls(problem, guess=guess, progress=progress, warm_from=warm_from).run()


def solve_class(problem: Problem) -> type[CollocationSolve]:
    """The method object of ``problem``'s ``collocation.solver``: :class:`CollocationSolve`
    (IPOPT), or the stage form's :class:`~planner.collocation.fatrop.FatropSolve`."""
    if problem.collocation.solver == "fatrop":
        from planner.collocation.fatrop import FatropSolve

        return FatropSolve
    return CollocationSolve
