"""``planner plan SCENARIO [--out DIR]``: solve a scenario and write its files.

The output folder (default ``out/<scenario name>/``) is checked before solving, and
what killed runs left there is removed; the files are written into a staging folder on
its file system and moved into place only when all are complete, so a failure or an
interruption leaves an earlier result untouched. Options of the other method
(``--gridpoints`` for collocation, ``--intervals``/``--scheme`` for retime) are errors.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from planner import interrupts
from planner.errors import InputError, NoSolutionError
from planner.export import OUTPUT_FILES, check_output_folder, write_outputs
from planner.export.baseline import EarlyBaseline, start_baseline
from planner.export.folder import clean_stale
from planner.export.render import start_renderer
from planner.io.scenario import load_scenario, with_options
from planner.planning import plan
from planner.problem import SCHEMES, SOLVERS
from planner.progress import Progress
from planner.report import summary_text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario file (YAML)")
    parser.add_argument("--out", metavar="DIR",
                        help="output folder (default: out/<scenario name>/)")
    parser.add_argument("--quiet", "-q", action="store_true",
                        help="print nothing but errors")
    parser.add_argument("--no-animation", action="store_true",
                        help="do not write animation.html")
    parser.add_argument("--no-report", action="store_true",
                        help="do not write report.txt and report.png")
    parser.add_argument("--intervals", type=int, metavar="N",
                        help="collocation mesh intervals (replaces the scenario's)")
    parser.add_argument("--scheme", choices=SCHEMES,
                        help="collocation scheme (replaces the scenario's)")
    parser.add_argument("--solver", choices=SOLVERS,
                        help="collocation NLP solver (replaces the scenario's; fatrop: "
                             "trapezoidal scheme, joint-space targets)")
    parser.add_argument("--gridpoints", type=int, metavar="N",
                        help="retime gridpoints (replaces the scenario's)")
    parser.add_argument("--rate", type=float, metavar="HZ",
                        help="output samples per second (replaces the scenario's)")


# the options that only one method uses
_METHOD_OPTIONS = (("intervals", "--intervals", "collocation"),
                   ("scheme", "--scheme", "collocation"),
                   ("solver", "--solver", "collocation"),
                   ("gridpoints", "--gridpoints", "retime"))


def run(args: argparse.Namespace) -> int:
    started = time.perf_counter()
    problem = load_scenario(args.scenario)
    for attr, flag, method in _METHOD_OPTIONS:
        if getattr(args, attr) is not None and problem.method != method:
            raise InputError(f"applies to method {method} only; {args.scenario} uses method "
                             f"{problem.method}", key=flag)
    problem = with_options(problem, intervals=args.intervals, scheme=args.scheme,
                           gridpoints=args.gridpoints, rate=args.rate,
                           solver=args.solver)
    if (problem.method == "collocation" and problem.collocation.solver == "fatrop"
            and (args.solver or args.scheme)):  # a flag's choice: the error names the flag
        from planner.methods import check_supported

        check_supported(problem,
                        solver_key="--solver" if args.solver else "collocation.solver",
                        scheme_key="--scheme" if args.scheme else "collocation.scheme")
    timings = {"load": time.perf_counter() - started}
    out_dir = Path(args.out) if args.out else Path("out") / problem.name
    clean_stale(check_output_folder(out_dir), OUTPUT_FILES)  # what killed runs left

    # while this process solves, one child computes the TOPPRA baseline (toppra and
    # scipy, which the plan itself does not need) and another, which draws report.png,
    # imports matplotlib (this one writes animation.html while the child draws)
    early = start_baseline(problem)
    renderer = start_renderer(problem) if not args.no_report else None
    try:
        _plan_and_write(args, problem, out_dir, timings, renderer, early)
    finally:
        if renderer is not None:
            renderer.close()
        if early is not None:
            early.close()
    return 0


def _plan_and_write(args, problem, out_dir, timings, renderer,
                    early: EarlyBaseline | None) -> list[Path]:
    progress = Progress(quiet=args.quiet)
    from planner.collocation.nlp import compiled

    compiled.COMPILE_LISTENERS.append(progress.note)
    try:
        result = plan(problem, progress=progress, baseline=early is None)
    except InputError as exc:
        if exc.file is None:  # found by a solver's own checks: say which file it is about
            exc.file = problem.source or args.scenario
        raise
    finally:
        compiled.COMPILE_LISTENERS.remove(progress.note)
        progress.finish()
    interrupts.check()  # a signal lost inside CasADi ends the command here
    if not result.success:
        if getattr(args, "debug", False) and result.log:
            print(result.log, file=sys.stderr)
        raise NoSolutionError(result.message or f"the solver stopped: {result.status}", result)
    if early is not None:
        result.baseline = early.finish(result)
    files = write_outputs(result, out_dir, animation=not args.no_animation,
                          report=not args.no_report, timings=timings, renderer=renderer)
    if not args.quiet:
        print(summary_text(result, timings=timings))
        print()
        print(f"wrote {len(files)} files to {_shown(out_dir)}/: "
              + ", ".join(f.name for f in files))
    return files


def _shown(path: Path) -> str:
    return str(path).rstrip("/") or "."
