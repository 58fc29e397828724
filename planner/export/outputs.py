"""Everything a plan writes into its output folder, all or nothing.

``write_outputs`` writes ``trajectory.csv``, ``trajectory.json``, ``trajectory.npz``,
``report.txt`` and ``report.png`` (unless ``report`` is false), ``ipopt.log`` and (when
the visualisation module is installed and ``animation`` is true) ``animation.html`` into
a staging folder next to the target, then moves them into place. ``report.png`` is drawn
in a forked child process (:mod:`planner.export.background`) while the others are written.
"""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planner.errors import InputError, NoSolutionError
from planner.export import background
from planner.export.folder import Staging, absolute
from planner.geometry.motion import clearance_meta
from planner.geometry.records import obstacle_mapping
from planner.io.trajectory_files import (
    rows_problem,
    trajectory_document,
    write_csv,
    write_json,
    write_npz,
)
from planner.options import spec_of
from planner.problem import Problem
from planner.result import PlanResult
from planner.trajectory import LimitUsage

if TYPE_CHECKING:
    from planner.export.render import Renderer

OUTPUT_FILES = ("trajectory.csv", "trajectory.json", "trajectory.npz", "report.txt",
                "report.png", "ipopt.log", "animation.html")


def write_outputs(result: PlanResult, out_dir: str | Path, *, animation: bool = True,
                  rate: float | None = None, report: bool = True,
                  timings: dict[str, float | None] | None = None,
                  renderer: Renderer | None = None) -> list[Path]:
    """Write a successful result's files into ``out_dir``.

    Args:
        result: a result with ``success`` True and a trajectory.
        out_dir: the target folder (created with its parents when missing).
        animation: also write ``animation.html``.
        rate: samples per second [1/s]; default the problem's output rate.
        report: also write ``report.txt`` and ``report.png``.
        timings: phase wall times [s] the caller measured (e.g. ``{'load': ...}``);
            :func:`planner.report.phase_timings` fills in the others (``write``
            included), in place; they go into ``meta.timings`` and ``report.txt``.
        renderer: a child process started for this problem
            (:func:`planner.export.render.start_renderer`) that draws ``report.png``;
            without it the figure is drawn in a child forked now. ``animation.html`` is
            written here either way, while the figure is drawn.

    Returns:
        The paths written, sorted.

    Raises:
        NoSolutionError: the result is not a solution (nothing is written).
        InputError: the folder cannot be written (nothing is changed there).
    """
    if not result.success or result.trajectory is None:
        raise NoSolutionError(result.message or "the plan did not succeed", result)
    problem, traj = result.problem, result.trajectory
    rate = float(rate if rate is not None else problem.output_rate)
    wrong = spec_of(Problem, "output_rate").problem(rate) or rows_problem(traj.duration, rate)
    if wrong:
        raise InputError(wrong, file=problem.source or None, key="output.rate")
    usage = result.limit_usage or traj.limit_usage(problem.limits)
    samples = traj.sample_uniform(rate)
    names = traj.joint_names
    rates = {}  # jerks and effort rates of the samples, for plans under such limits
    if problem.limits.has_rates:
        from planner.jerk.usage import sample_rates

        rates = sample_rates(traj, problem.limits, samples)
    from planner import report as report_module

    timings = report_module.phase_timings(result, timings)
    t_write = time.perf_counter()
    with Staging(out_dir, OUTPUT_FILES) as stage:
        folder = stage.path
        # the figure is drawn in a child process while this one writes the other files
        # (the animation too: it needs no matplotlib, and the child's import of it and
        # its figure are the longer part)
        if renderer is not None and report:
            figure = renderer.render(traj, folder / "report.png", None)
        else:
            figure = background.start(report_module.write_figure, result,
                                      folder / "report.png") if report else None
        try:
            write_csv(folder / "trajectory.csv", samples, names)
            write_npz(folder / "trajectory.npz", samples, names, problem.limits,
                      traj.node_times, rates)
            log = result.log or f"(no solver log: method {result.method})\n"
            (folder / "ipopt.log").write_text(log, encoding="utf-8")
            if animation:
                from planner.viz import write_animation

                write_animation(traj, folder / "animation.html", robot=problem.robot,
                                problem=problem)
        finally:
            if figure is not None:
                figure.wait()
        # written last, they say how long writing the others took
        timings["write"] = time.perf_counter() - t_write
        meta = trajectory_meta(result, usage, stage.out_dir, rate)
        meta["timings"] = dict(timings)
        write_json(folder / "trajectory.json", trajectory_document(
            samples, names, meta, {f"{k}s": v for k, v in rates.items()}))
        if report:
            (folder / "report.txt").write_text(
                report_module.summary_text(result, usage, timings=timings) + "\n",
                encoding="utf-8")
        return stage.commit()


def relative_to(path: str, folder: Path) -> str:
    """``path`` relative to ``folder`` when the two share a folder below the file
    system's root, else absolute; '' stays ''."""
    if not path:
        return ""
    target = absolute(path)
    try:
        common = Path(os.path.commonpath([target, folder]))
    except ValueError:  # another drive
        return str(target)
    if common.parent == common:
        return str(target)
    return os.path.relpath(target, folder)


def trajectory_meta(result: PlanResult, usage: LimitUsage, out_dir: Path,
                    rate: float) -> dict[str, Any]:
    """The ``meta`` object of ``trajectory.json`` (paths relative to ``out_dir``)."""
    problem, traj = result.problem, result.trajectory
    model = problem.robot.model
    return {
        "robot": {"name": model.name, "file": relative_to(model.source, out_dir),
                  "sha256": model.file_hash,
                  "payload": {"mass": model.payload.mass,
                              "position": list(model.payload.position)}},
        "scenario": relative_to(problem.source, out_dir),
        "name": problem.name,
        "objective": {"kind": problem.objective.kind, "value": result.objective,
                      "time_weight": problem.objective.time_weight,
                      "torque_weight": problem.objective.torque_weight},
        "duration": traj.duration,
        "method": result.method,
        "solver": {"status": result.status, "iterations": result.iterations,
                   "solve_time": result.solve_time, "build_time": result.build_time},
        "collocation": {"scheme": result.scheme or traj.scheme,
                        "solver": problem.collocation.solver if result.method == "collocation"
                        else None,
                        "intervals": result.intervals if result.intervals is not None
                        else traj.intervals,
                        "nodes": len(traj.node_times)},
        "limit_usage": usage.as_dict(traj.joint_names),
        "limits": problem.limits.per_joint(traj.joint_names),
        "scales": None if problem.scales is None else (problem.limits.scale_dict()
                                                       or dataclasses.asdict(problem.scales)),
        "tool_limits": tool_limits_meta(problem),
        "baseline": result.baseline,
        "target_times": list(result.target_times),
        "verification": result.verification,
        "notes": list(result.notes),
        "output_rate": rate,
        "obstacles": [obstacle_mapping(ob) for ob in problem.obstacles],
        "obstacles_out_of_reach": len(problem.far_obstacles),
        "clearance": clearance_meta(problem, traj),
    }


def tool_limits_meta(problem) -> dict:
    """``{"tool_speed": [m/s] or None, "tool_tilt": {"axis", "angle" [rad]} or None}``."""
    tool = problem.tool_limits
    tilt = tool.tool_tilt
    return {"tool_speed": tool.tool_speed,
            "tool_tilt": None if tilt is None else {"axis": tilt.unit_axis.tolist(),
                                                    "angle": tilt.angle}}


__all__ = ["OUTPUT_FILES", "relative_to", "trajectory_meta", "write_outputs"]
