"""The ``planner`` command line: parse arguments, call the library, report.

Each subcommand lives in its own module of this package with two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Errors are turned into exit statuses
here: 0 success, 2 wrong input (:class:`~planner.errors.InputError`), 3 no solution
(:class:`~planner.errors.NoSolutionError`), 1 an internal error (a bug); a one-line
message, no traceback unless ``--debug``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback

from planner.errors import InputError, NoSolutionError, PlannerError

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_NO_SOLUTION = 3
EXIT_INTERNAL = 1

# (command word, module in this package, one-line help)
COMMANDS = (
    ("plan", "plan", "solve a scenario and write its trajectory files"),
    ("check", "check", "validate a model or scenario file without solving"),
    ("info", "info", "print a model's DH table, limits and inertias"),
    ("view", "view", "write an offline HTML animation of an exported trajectory"),
    ("export-c", "export_c", "write C code of a model's rnea, fk and mass matrix"),
    ("sweep", "sweep", "plan a scenario over a grid of values and tabulate the results"),
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="planner", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for word, module, help_text in COMMANDS:
        mod = importlib.import_module(f"planner.cli.{module}")
        p = sub.add_parser(word, help=help_text, description=help_text)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show tracebacks")
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print("planner: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if args.debug:
            traceback.print_exc()
        status, line = describe(exc)
        print(f"planner: {line}", file=sys.stderr)
        return status


def describe(exc: Exception) -> tuple[int, str]:
    """The exit status of an exception and the one line that says what went wrong."""
    if isinstance(exc, InputError):
        return EXIT_INPUT, f"error: {exc.message}"
    if isinstance(exc, NoSolutionError):
        return EXIT_NO_SOLUTION, f"no solution: {exc.reason}"
    if isinstance(exc, PlannerError):
        return EXIT_INPUT, f"error: {exc}"
    if isinstance(exc, OSError):
        where = f" {exc.filename}" if exc.filename else ""
        return EXIT_INPUT, f"error:{where}: {exc.strerror or exc}"
    # a bug, not a user's mistake: say so in one line
    return EXIT_INTERNAL, (f"internal error: {type(exc).__name__}: {exc} (run with --debug "
                           "for the traceback, and please report it)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
