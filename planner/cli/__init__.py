"""The ``planner`` command line: parse arguments, call the library, report.

Each subcommand lives in its own module of this package with two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Errors are turned into exit statuses
here: 0 success, 2 wrong input (:class:`~planner.errors.InputError`), 3 no solution
(:class:`~planner.errors.NoSolutionError`), 1 an internal error (a bug), 130 on SIGINT
and 143 on SIGTERM (at any phase; nothing half-written is left); a one-line message, no
traceback unless ``--debug``.

The help texts below are what users read in a terminal: plain text, one example each.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import textwrap
import traceback

from planner import __version__, interrupts
from planner.errors import InputError, NoSolutionError, PlannerError
from planner.quick_exit import skip_collection_at_exit

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_NO_SOLUTION = 3
EXIT_INTERNAL = 1

# (command word, module in this package, one-line help)
COMMANDS = (
    ("plan", "plan", "solve a scenario and write its trajectory files"),
    ("check", "check", "validate model, scenario or sweep files without solving"),
    ("info", "info", "print a model's joints, limits, inertias and tool frame"),
    ("view", "view", "write an offline HTML animation of an exported trajectory"),
    ("export-c", "export_c", "write C code of a model's rnea, fk and mass matrix"),
    ("export-urdf", "export_urdf", "write a model as a URDF (for ROS, RViz, Pinocchio)"),
    ("sweep", "sweep", "plan a scenario over a grid of values, tabulate the results"),
)

# What each command word does, in a few lines, and one example (from the repository root),
# shown by 'planner WORD --help'.
DETAILS = {
    "plan": ("Solve a scenario and write its files into the output folder: trajectory.csv, "
             "trajectory.json, trajectory.npz, report.txt, report.png (the summary figure), "
             "ipopt.log and animation.html (opens from disk in a browser). --intervals, "
             "--scheme, --gridpoints and --rate replace the scenario's values for this run; "
             "exit status 3 when the problem has no solution, with the reason.",
             "planner plan scenarios/reference.yaml --out out/reference",
             "solve the default scenario; then open out/reference/animation.html"),
    "check": ("Validate model, scenario or sweep files without solving: each good file "
              "gets an 'ok' line, each wrong one file:line:column: key: what is wrong; "
              "every file is checked. A scenario is also checked for a tool target out of "
              "reach and for failures known before solving; a sweep, every case of it.",
              "planner check scenarios/reference.yaml models/chula2.yaml",
              "check a scenario and a model file"),
    "info": ("Print a robot model (YAML or URDF) as tables: its DH parameters (or, for a "
             "URDF, each joint's origin and axis), joint limits, link masses, centres of "
             "mass and inertias, the tool frame and the collision shapes.",
             "planner info models/chula2.yaml",
             "the tables of the Chula 2 arm"),
    "view": ("Write an offline HTML animation of a trajectory.json written by 'planner "
             "plan'. The robot is rebuilt from the model file the JSON names unless "
             "--model is given.",
             "planner view out/reference/trajectory.json --out out/replay.html",
             "rebuild the animation of an exported plan"),
    "export-c": ("Write C source and header of a model's inverse dynamics (rnea), forward "
                 "kinematics, mass matrix and gravity, for an arm's controller.",
                 "planner export-c models/chula2.yaml --out out/chula2-c",
                 "write chula2_dynamics.c and chula2_dynamics.h into out/chula2-c/"),
    "export-urdf": ("Write any model (a DH table, a URDF, a model file wrapping one) as a "
                    "URDF whose leaf link 'tool' is the tool frame, with the joint limits, "
                    "friction and link inertias, to load in ROS, RViz, MoveIt or Pinocchio. "
                    "What URDF cannot hold (armature, acceleration limits, the approach "
                    "axis) is noted.",
                    "planner export-urdf models/chula2.yaml --out out/chula2.urdf",
                    "write out/chula2.urdf"),
    "sweep": ("Plan one scenario over a grid of values (a sweep file names the base scenario "
              "and the keys to vary) on local worker processes or a Dask cluster "
              "(--scheduler tcp://HOST:PORT), and write results.csv (one row per case) and "
              "sweep.png; a rerun into the same folder plans only the missing cases.",
              "planner sweep scenarios/sweeps/payload_sweep.yaml --intervals 20",
              "four payloads of the reference motion, on a coarse mesh"),
}

DESCRIPTION = """\
Plan minimum-time or minimum-effort motions of a robot arm described by a DH
table: write a scenario (YAML: robot, start, goal, limits, objective), plan it,
and get a trajectory (CSV, JSON, NPZ), a report and an animation that opens
from disk in a browser."""

EPILOG = """\
example:
  planner plan scenarios/reference.yaml
      solve the default scenario and write its files to out/reference/

Run 'planner COMMAND --help' for the options of one command, with an example.
Exit status: 0 success, 2 wrong input (the message names the file, line and
key), 3 no solution (the message gives the reason), 1 an internal error,
130 / 143 interrupted (SIGINT / SIGTERM)."""


def _command_texts(word: str, help_text: str) -> tuple[str, str]:
    """The description and the epilog of one command's --help."""
    text, command, what = DETAILS.get(word, (help_text[0].upper() + help_text[1:] + ".", "", ""))
    description = textwrap.fill(text, 78)
    epilog = f"example:\n  {command}\n      {what}" if command else ""
    return description, epilog


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Measures the command words with their indentation: Python 3.11's argparse measures
    them without it, so the longest word (export-urdf) would wrap onto a line of its own
    in ``planner --help``."""

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if action.help is not argparse.SUPPRESS:
            for sub in self._iter_indented_subactions(action):  # (indents while it yields)
                width = len(self._format_action_invocation(sub)) + self._current_indent
                self._action_max_length = max(self._action_max_length, width)


def command_word(argv: list[str] | None) -> str | None:
    """The command word ``argv`` names (its first argument that is one), else None."""
    words = {word for word, _, _ in COMMANDS}
    return next((a for a in (sys.argv[1:] if argv is None else argv) if a in words), None)


def build_parser(argv: list[str] | None = None, *, every: bool = True) -> argparse.ArgumentParser:
    """The parser of every command; with ``every`` False and a command word in ``argv``,
    only that command's module is imported and its options added (the others are
    listed in the help but take no options: they will not run)."""
    formatter = _Formatter
    chosen = None if every else command_word(argv)
    parser = argparse.ArgumentParser(prog="planner", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=formatter)
    parser.add_argument("--version", action="version", version=f"planner {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for word, module, help_text in COMMANDS:
        description, epilog = _command_texts(word, help_text)
        p = sub.add_parser(word, help=help_text, description=description, epilog=epilog,
                           formatter_class=formatter)
        if chosen is not None and word != chosen:
            continue
        mod = importlib.import_module(f"planner.cli.{module}")
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show tracebacks")
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    skip_collection_at_exit()  # the process's exit leaves its objects to the system
    with interrupts.catching() as received:
        return _main(argv, received)


def _interrupted(received: list[int]) -> int:
    signum = received[-1] if received else signal.SIGINT
    print(f"planner: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
    return 128 + int(signum)


def _main(argv: list[str] | None, received: list[int]) -> int:
    """Run the command; SIGINT and SIGTERM raise KeyboardInterrupt (which unwinds every
    phase and removes a staging folder) and are noted in ``received``: a command that
    ends otherwise after a signal (its KeyboardInterrupt was lost inside CasADi, see
    planner.interrupts) is reported as interrupted all the same."""
    args = None
    try:
        # (imports the command's module only: a signal may come meanwhile)
        parser = build_parser(argv, every=False)
        args = parser.parse_args(argv)
        status = int(args._run(args) or 0)
    except KeyboardInterrupt:
        return _interrupted(received)
    except BrokenPipeError:  # the reader stopped early (planner info MODEL | head): not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the exit's flush does not complain
        return EXIT_OK
    except Exception as exc:
        if received:  # what a lost interruption led to
            return _interrupted(received)
        if getattr(args, "debug", False):
            traceback.print_exc()
        status, line = describe(exc)
        print(f"planner: {line}", file=sys.stderr)
        return status
    if received and status < 128:  # (a command that said it was interrupted: as it said)
        return _interrupted(received)
    return status


MAX_MESSAGE = 2000  # characters of a one-line message; the rest is counted, not printed


def bounded(text: str) -> str:
    """``text`` cut to MAX_MESSAGE characters (and one line), saying how much was left out."""
    text = " ".join(text.splitlines())
    if len(text) <= MAX_MESSAGE:
        return text
    return f"{text[:MAX_MESSAGE]} ... ({len(text) - MAX_MESSAGE} more characters)"


def describe(exc: Exception) -> tuple[int, str]:
    """The exit status of an exception and the one line that says what went wrong."""
    if isinstance(exc, InputError):
        from planner.io.yaml_reader import locate

        return EXIT_INPUT, bounded(f"error: {locate(exc).message}")
    if isinstance(exc, NoSolutionError):
        return EXIT_NO_SOLUTION, bounded(f"no solution: {exc.reason}")
    if isinstance(exc, PlannerError):
        return EXIT_INPUT, f"error: {exc}"
    if isinstance(exc, OSError):
        where = f" {exc.filename}:" if exc.filename else ""
        return EXIT_INPUT, f"error:{where} {exc.strerror or exc}"
    # a bug, not a user's mistake: say so in one line
    return EXIT_INTERNAL, (f"internal error: {type(exc).__name__}: {exc} (run with --debug "
                           "for the traceback, and please report it)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
