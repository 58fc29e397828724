"""IPOPT through CasADi: options, the captured log, and per-iteration progress.

IPOPT prints nothing on the terminal; its full log goes to a file per solver object
(IPOPT's ``output_file``), from which each solve's part is read back into the result.
Progress reports come from an iteration callback that is always installed but does
nothing unless a ``progress`` callable is set for the solve.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from planner import interrupts
from planner.collocation.nlp.transcription import BuiltNLP
from planner.result import Status

# IPOPT's return statuses that count as a solution, and the plan status of the others
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
_STATUS = {
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": Status.ITERATION_LIMIT,
    "Maximum_WallTime_Exceeded": Status.ITERATION_LIMIT,
    # a progress callable asked to stop (a cap on iterations, see IterationCallback)
    "User_Requested_Stop": Status.ITERATION_LIMIT,
}
DUAL_REFRESH = 0.2  # [s]: the dual infeasibility reported is recomputed this often


def status_of(ipopt_status: str) -> Status:
    """The plan status of an IPOPT return status."""
    if ipopt_status in SUCCESS:
        return Status.SOLVED
    return _STATUS.get(ipopt_status, Status.SOLVER_FAILED)

BASE_OPTIONS = {
    "print_time": False,
    "error_on_fail": False,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.file_print_level": 5,
    # Durations within about 1e-5 of the NLP's optimum (far below the discretisation
    # error); a tighter tolerance costs five to ten more iterations.
    "ipopt.tol": 1e-5,
    # A stop at IPOPT's "acceptable" level counts as a solution: require it to satisfy
    # the (scaled) constraints as tightly as a converged solve does, not IPOPT's 1e-2.
    "ipopt.acceptable_constr_viol_tol": 1e-6,
    # The guess is made to be a fair start (and the objective scaled at it): a smaller
    # initial barrier than IPOPT's 0.1 keeps the first iterates near it.
    "ipopt.mu_init": 1e-2,
    "ipopt.max_iter": 3000,
    "ipopt.mu_strategy": "monotone",
    # MUMPS's default reserve of 1000 % extra workspace is allocated at every
    # factorization; 100 % suffices here and saves a little time per iteration.
    "ipopt.mumps_mem_percent": 100,
}
# Re-solves from a nearby solution with its multipliers: stay at the active bounds and
# start with the barrier where the previous solve ended (a larger barrier parameter or
# push off the bounds makes IPOPT retrace the whole central path, as many iterations as
# a cold start).
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-9,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}

# A solve on a refined mesh starts from the previous mesh's solution, resampled, without
# multipliers: close to the optimum, but not to the central path of a large barrier
# parameter. From IPOPT's usual start (barrier 1e-2, the point pushed 1 % into its
# bounds) it retraces that path: 100 to 200 iterations where 10 to 30 suffice from a
# small barrier (measured on the obstacle benchmark's ball, 30 -> 31 intervals: 207
# iterations at 1e-2, 21 at 1e-4, 8 at 1e-6). The same start serves a solve from a
# nearby problem's solution (the avoidance's points-only solve); over the benchmark's
# balls, the thin pin, the pillar and the two shipped obstacle scenarios 1e-4 took the
# fewest iterations in all (1197, against 1787 at 1e-5 and 2232 from the cold start).
NEAR_OPTIONS = {
    "ipopt.mu_init": 1e-4,
    "ipopt.bound_push": 1e-6,
    "ipopt.bound_frac": 1e-6,
    # From near the optimum IPOPT meets its optimality tolerance within a few iterations,
    # before the equations are met as tightly as a long cold solve ends up meeting them
    # (pick_and_place: defects of 1.9e-6 against the certificate's 1e-6): ask for that.
    "ipopt.constr_viol_tol": 1e-8,
}

_LOG_DIR: list[Path] = []


def _flush_c_stdio() -> None:
    import ctypes

    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def native_output_captured(sink: list[str]):
    """Send what CasADi and IPOPT print (CasADi's warnings go through Python's
    ``sys.stdout``/``sys.stderr``, C code writes to file descriptors 1 and 2) into
    ``sink`` (one text appended on exit) instead of the terminal."""
    sys.stdout.flush()
    sys.stderr.flush()
    text_io = io.StringIO()
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            with contextlib.redirect_stdout(text_io), contextlib.redirect_stderr(text_io):
                yield sink
        finally:
            try:
                sys.stdout.flush()
                sys.stderr.flush()
                _flush_c_stdio()  # C++ solvers (FATROP) may print through C's buffered stdout
            finally:
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
                os.close(saved[0])
                os.close(saved[1])
            tmp.seek(0)
            text = text_io.getvalue() + tmp.read().decode("utf-8", "replace")
            if text.strip():
                sink.append(text)


def _log_dir() -> Path:
    if not _LOG_DIR:
        path = Path(tempfile.mkdtemp(prefix="planner-ipopt-"))
        atexit.register(shutil.rmtree, path, True)
        _LOG_DIR.append(path)
    return _LOG_DIR[0]


class IterationCallback(ca.Callback):
    """CasADi iteration callback that forwards IPOPT's iterates to ``target``.

    ``target`` receives {'iteration', 'objective', 'inf_pr', 'inf_du', 'elapsed'}:
    the objective in the problem's units (without the NLP's scale factor, smoothing
    term included), the primal infeasibility as the largest violation of a constraint or
    variable bound of the (scaled) NLP, the dual one as the largest entry of the
    Lagrangian's gradient. The dual one costs a gradient and a Jacobian of the whole NLP,
    as much as a quarter of an iteration with obstacles: it is recomputed at the first
    iteration and then at most every DUAL_REFRESH seconds (the latest value in between).
    A ``target`` that returns True stops IPOPT (``requested`` is then set; the solve
    ends with status User_Requested_Stop, an iteration limit).
    """

    def __init__(self, built: BuiltNLP) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng, self.np = built.nlp.nx, built.nlp.ng, built.nlp.np
        self.grad_f, self.jac_g = built.nlp.grad_f, built.nlp.jac_g
        self.target: Callable[[dict], None] | None = None
        self.bounds: tuple = ()
        self.p = np.zeros(self.np)
        self.count = 0
        self.started = 0.0
        self.error: Exception | None = None
        self.requested = False
        self.interrupted = False
        self.construct("plc_iteration", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        size = {"x": self.nx, "f": 1, "g": self.ng, "lam_x": self.nx, "lam_g": self.ng,
                "lam_p": self.np}[ca.nlpsol_out(i)]
        return ca.Sparsity.dense(size, 1)

    def start(self, target, bounds, p, objective_scale: float = 1.0) -> None:
        self.target, self.bounds, self.p = target, bounds, p
        self.objective_scale = objective_scale
        self.count = 0
        self.started = time.perf_counter()
        self.error: Exception | None = None
        self.requested = False
        self.interrupted = False
        self._dual = (-1.0, 0.0)  # (when, value)

    def eval(self, arg):
        try:
            return self._eval(arg)
        except Exception as exc:  # a bug: told apart from an interruption (see run)
            self.error = exc
            raise

    def interrupt(self) -> None:
        """Stop IPOPT at its next iteration (a signal came: see planner.interrupts)."""
        self.interrupted = True

    def _eval(self, arg):
        if self.interrupted:
            self.requested = False  # an interruption, not a progress callable's stop
            return [1]
        if self.target is None:
            return [0]
        x = np.array(arg[0]).ravel()
        g = np.array(arg[2]).ravel()
        lbx, ubx, lbg, ubg = self.bounds
        viol = max(np.max(np.maximum(lbg - g, g - ubg), initial=0.0),
                   np.max(np.maximum(lbx - x, x - ubx), initial=0.0))
        now = time.perf_counter()
        if self.count == 0 or now - self._dual[0] >= DUAL_REFRESH:
            _, grad = self.grad_f(x, self.p)
            _, J = self.jac_g(x, self.p)
            lag = (np.array(grad).ravel() + np.array(J.T @ arg[4]).ravel()
                   + np.array(arg[3]).ravel())
            self._dual = (now, float(np.max(np.abs(lag), initial=0.0)))
        stop = self.target({
            "iteration": self.count,
            "objective": float(arg[1]) / self.objective_scale,
            "inf_pr": float(viol),
            "inf_du": self._dual[1],
            "elapsed": now - self.started,
        })
        self.count += 1
        self.requested = stop is True
        return [1 if self.requested else 0]  # a progress callable returning True stops IPOPT


# The first solve on a refined mesh from the previous mesh's solution with its multipliers
# carried over (planner.collocation.warm; collocation.refine_start 'multipliers'): warm,
# with a barrier of 1e-6, and the equations met as tightly as after a near start. Over
# the eleven refining cases of benchmarks/RESULTS.md 1e-6 took 562 IPOPT iterations in
# all, 1e-5 577 (the near start: 578); 1e-4 and 1e-9 took more on four of them (1e-9
# crawls when the coarse optimum is far from the fine one: 55 iterations, 2 -> 16).
REFINED_OPTIONS = dict(WARM_OPTIONS, **{"ipopt.mu_init": 1e-6,
                                        "ipopt.constr_viol_tol": 1e-8})

START_OPTIONS = {"cold": {}, "warm": WARM_OPTIONS, "near": NEAR_OPTIONS,
                 "refined": REFINED_OPTIONS}


def solver_for(built: BuiltNLP, start: str) -> tuple[ca.Function, IterationCallback, Path]:
    """The IPOPT solver of ``built`` for a ``start`` of :data:`START_OPTIONS`: 'cold',
    'warm' (from a solution with its multipliers) or 'near' (from a point close to the
    optimum, without multipliers); with its iteration callback and its log file (each
    made once per built NLP)."""
    entry = built.solvers.get(start)
    if entry is None:
        cb = IterationCallback(built)
        fd, name = tempfile.mkstemp(prefix=f"{start}-", suffix=".log", dir=_log_dir())
        os.close(fd)
        opts = dict(BASE_OPTIONS, **START_OPTIONS[start])
        opts["ipopt.output_file"] = name
        opts["iteration_callback"] = cb
        entry = (built.make_solver(start, opts), cb, Path(name))
        built.solvers[start] = entry
    return entry


def run(built: BuiltNLP, start: str, args: dict, progress=None,
        objective_scale: float = 1.0) -> tuple[dict, dict, str, float]:
    """Solve once.

    Args:
        built: the NLP.
        start: 'cold', 'warm' (``args`` then carries the multipliers) or 'near' (see
            :func:`solver_for`).
        args: nlpsol inputs (x0, p, lbx, ubx, lbg, ubg[, lam_x0, lam_g0]), the rows'
            in the layout's numbering (a screened NLP takes those it holds).
        progress: optional per-iteration callable.
        objective_scale: the factor on the objective in ``args['p']`` (progress reports
            the objective without it).

    Returns:
        (solution as numpy arrays, IPOPT stats, this solve's log text, wall time [s]);
        g and lam_g over the layout's rows (a row a screened NLP leaves out: g NaN,
        multiplier 0).
    """
    solver, cb, path = solver_for(built, start)
    offset = path.stat().st_size if path.exists() else 0
    if built.rows is not None:  # a screened NLP: its g holds some of the layout's rows
        args = dict(args, **{k: built.nlp_rows(args[k]) for k in ("lbg", "ubg", "lam_g0")
                             if k in args})
    cb.start(progress, (args["lbx"], args["ubx"], args["lbg"], args["ubg"]), args["p"],
             objective_scale)
    t0 = time.perf_counter()
    native: list[str] = []
    try:
        # a signal stops IPOPT at its next iteration and is raised again after the solve
        # (raised inside IPOPT it would become a return status: see planner.interrupts)
        with interrupts.noted(cb.interrupt), native_output_captured(native):
            sol = solver(**args)
    finally:
        cb.target = None
    elapsed = time.perf_counter() - t0
    if solver.stats().get("return_status") == "User_Requested_Stop" and not cb.requested:
        # the progress callable did not ask to stop: the callback raised, and CasADi
        # turned that into this status. A progress callable's error is raised again; else
        # a signal's handler (SIGINT, or SIGTERM as set by planner.cli) raised: the
        # interruption goes on
        if cb.error is not None:
            raise cb.error
        raise KeyboardInterrupt("interrupted inside IPOPT")
    with open(path, encoding="utf-8", errors="replace") as fh:
        fh.seek(offset)
        log = fh.read()
    if native:
        log += "\n--- printed by CasADi or IPOPT during this solve ---\n" + "".join(native)
    out = {k: np.array(v).ravel() for k, v in sol.items()}
    if built.rows is not None:
        out["g"] = built.layout_rows(out["g"], np.nan)
        out["lam_g"] = built.layout_rows(out["lam_g"])
    return out, dict(solver.stats()), log, elapsed
