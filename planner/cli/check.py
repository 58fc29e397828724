"""``planner check FILE...``: validate model or scenario files without solving.

A file with a ``joints`` list is read as a robot model, one with a ``robot`` key as a
scenario. A scenario is also checked for what can be told without solving: a tool
target out of the arm's reach (exit status 3). The first wrong file stops the check.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planner.errors import InputError, NoSolutionError
from planner.geometry import model_link_shapes
from planner.geometry.records import describe_obstacle
from planner.io.model_file import load_model
from planner.io.scenario import is_scenario, read_scenario
from planner.io.yaml_reader import load_yaml
from planner.planning import gravity_hint, reach_failure
from planner.problem import ToolTarget


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help="model or scenario file (YAML)")
    parser.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")


def run(args: argparse.Namespace) -> int:
    for name in args.files:
        line, warning = check_file(Path(name))
        if not args.quiet:
            print(line)
            if warning:
                print(f"planner: warning: {name}: {warning}", file=sys.stderr)
    return 0


def check_file(path: Path) -> tuple[str, str]:
    """Validate one file; returns (the 'ok' line, a warning or '').

    Raises:
        InputError: the file is wrong.
        NoSolutionError: a scenario's tool target is out of reach.
    """
    data = load_yaml(path)
    if isinstance(data, dict) and "joints" in data and "robot" not in data:
        model = load_model(path)
        joints = ", ".join(f"{j.name} {j.type}" for j in model.joints)
        shapes = model_link_shapes(model)
        return (f"ok: {path}: model '{model.name}' with {model.n} joints ({joints}), "
                f"{len(shapes)} collision shapes ({_shape_summary(shapes)})"), ""
    if not is_scenario(data):
        raise InputError("is neither a robot model (it would list 'joints') nor a scenario "
                         "(it would name its 'robot')", file=str(path))
    problem = read_scenario(data, path)
    unreachable = reach_failure(problem)
    if unreachable:
        raise NoSolutionError(unreachable)
    goal = "tool target" if isinstance(problem.goal, ToolTarget) else "joint positions"
    how = (f"{problem.collocation.scheme}, {problem.collocation.intervals} intervals"
           if problem.method == "collocation" else "TOPPRA")
    line = (f"ok: {path}: scenario '{problem.name}' for robot {problem.robot.name}: "
            f"{problem.objective.kind} by {problem.method} ({how}), goal {goal}, "
            f"{len(problem.via)} via points, output {problem.output_rate:g} Hz")
    if problem.obstacles:
        line += (f"; {len(problem.obstacles)} obstacles kept {problem.clearance:g} m clear: "
                 + "; ".join(describe_obstacle(ob) for ob in problem.obstacles))
    return line, gravity_hint(problem)


def _shape_summary(shapes) -> str:
    return ", ".join(f"{s.name} r {s.radius:g}" for s in shapes)
