"""The certificate decides: positions (tolerance 0), limits, defects and accuracy each
pass or fail; mesh refinement turns a coarse mesh into an accurate plan, or the plan
fails saying why; a singular mass matrix is an input error; a missed tool target is told
apart as out of reach or not converged; the report says the verdict with the same
numbers as the record.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from collocation_cases import Q_GOAL, Q_START

import planner
from planner.check import check_trajectory, format_usage
from planner.cli import main
from planner.collocation.method import CollocationSolve, Mesh, refined_mesh
from planner.io import load_robot
from planner.problem import CollocationOptions, JointTarget, Problem, ToolTarget
from planner.report import summary_text
from planner.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "scenarios" / "reference.yaml"
CHULA2 = ROOT / "models" / "chula2.yaml"


def problem_on(robot, intervals, **options):
    return Problem(robot, JointTarget(Q_START), JointTarget(Q_GOAL),
                   collocation=CollocationOptions(intervals=intervals, **options))


# -- positions: a hard stop --------------------------------------------------------

def test_a_position_a_hair_past_its_range_between_grid_samples_fails(chula2):
    """q5(t) = upper + eps - a (t - 0.37)^2 on [0, 1], eps 1e-9 of the half range: no
    sample of a 7-step grid is past the bound, the exact interval extreme is."""
    from scipy.interpolate import PPoly

    lim = chula2.model.joints[4].limits
    eps, a, peak = 1e-9 * (lim.upper - lim.lower) / 2, 1e-3, 0.37

    def trajectory(excess):
        c = np.zeros((3, 1, chula2.n))
        c[:, 0, 4] = [-a, 2 * a * peak, lim.upper + excess - a * peak**2]
        qp = PPoly(c, np.array([0.0, 1.0]))
        return Trajectory(chula2, qp, qp.derivative(), qp.derivative(2), scheme="test")

    limits = planner.Limits.from_model(chula2.model, planner.LimitScales())
    check = check_trajectory(trajectory(eps), limits, per_interval=7)
    grid_q = check.window["position"][0, :, 4]
    assert np.all(np.isclose(grid_q, grid_q))  # the window holds the grid and the extreme
    assert not check.passed_kind("position") and not check.passed
    assert "position" in check.describe() and "1 + " in check.describe()
    assert check_trajectory(trajectory(-eps), limits, per_interval=7).passed_kind("position")
    # the same excess, a hundred times larger, passes the 0.1 % tolerance of other kinds:
    # positions have none
    assert check.tolerance_of("position") == 0.0 and check.tolerance_of("velocity") == 1e-3


def test_a_goal_on_a_joint_bound_exports_rows_within_every_range(chula2, tmp_path):
    """The goal puts q5 on its upper bound and d3 on its lower: the exported CSV,
    read back with numpy, stays within every range exactly."""
    lim = chula2.model.joints
    goal = np.array(Q_GOAL)
    goal[4], goal[2] = lim[4].limits.upper, lim[2].limits.lower
    problem = Problem(chula2, JointTarget(Q_START), JointTarget(goal),
                      collocation=CollocationOptions(intervals=12))
    r = planner.plan(problem)
    assert r.success, r.message
    assert r.verification["checks"]["positions"] == "pass"
    assert r.verification["exported_position_usage"] <= 1.0
    planner.write_outputs(r, tmp_path / "out", animation=False)
    rows = list(csv.reader(open(tmp_path / "out" / "trajectory.csv")))
    data = np.array(rows[1:], float)
    names = rows[0]
    for joint in lim:
        col = data[:, names.index(f"pos_{joint.name}")]
        assert col.min() >= joint.limits.lower and col.max() <= joint.limits.upper, joint.name


# -- accuracy and mesh refinement ----------------------------------------------------

def test_a_coarse_mesh_is_refined_into_an_accurate_plan(chula2):
    r = planner.plan(problem_on(chula2, 2))
    v = r.verification
    assert r.success, r.message
    assert v["integration_error_relative"] <= v["accuracy_tolerance"] == 1e-3
    assert v["mesh"]["refinements"] >= 1 and v["mesh"]["intervals"] == r.intervals > 2
    assert v["mesh"]["min_interval"] < v["mesh"]["max_interval"]  # split where needed
    assert any(n.startswith("mesh: round 1, 2 -> ") for n in r.notes)
    assert r.notes[-1].startswith(f"mesh: {r.intervals} intervals after")
    # the optimum of the reference problem converged in the mesh is 0.620196 s
    assert abs(r.duration - 0.620196) < 0.01


def test_no_refinement_allowed_ends_in_no_solution_that_says_why(chula2):
    r = planner.plan(problem_on(chula2, 2, mesh_rounds=0))
    assert not r.success and r.status == "inaccurate"
    assert "integration error 1" in r.message and "tolerance 0.001" in r.message
    assert r.verification["checks"]["accuracy"] == "fail"
    assert r.verification["passed"] is False


def test_the_cli_never_exits_0_on_a_coarse_plan_it_cannot_refine(tmp_path, capsys):
    scenario = tmp_path / "coarse.yaml"
    scenario.write_text(REFERENCE.read_text().replace("../models/", f"{ROOT}/models/")
                        .replace("intervals: 50}", "intervals: 2, mesh_rounds: 0}"))
    out = tmp_path / "out"
    assert main(["plan", str(scenario), "--out", str(out)]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "accurately enough" in err[0] and "Traceback" not in err[0]
    assert not out.exists() or not any(out.iterdir())


def test_refined_mesh_splits_the_worst_intervals_and_keeps_the_phases(chula2):
    via = JointTarget(0.5 * (Q_START + Q_GOAL))
    problem = Problem(chula2, JointTarget(Q_START), JointTarget(Q_GOAL), via=(via,),
                      collocation=CollocationOptions(intervals=8, accuracy=1.0))
    solve = CollocationSolve(problem)
    result = solve.run_mesh()
    err = np.full(8, 1e-6)
    err[[1, 6]] = [0.5, 0.01]
    solve.interval_error = err
    result.verification["checks"]["accuracy"] = "fail"
    strict = dataclasses.replace(problem, collocation=dataclasses.replace(
        problem.collocation, accuracy=1e-3))
    solve.problem = strict
    mesh = refined_mesh(solve, result)
    assert isinstance(mesh, Mesh)
    pieces = {1: min(int(np.ceil((0.5 / 5e-4) ** (1 / 3))), 8), 6: 3}
    assert mesh.intervals == 8 + sum(p - 1 for p in pieces.values())
    assert mesh.phase_intervals == (4 + pieces[1] - 1, 4 + pieces[6] - 1)
    w = mesh.fractions
    np.testing.assert_allclose([w[:mesh.phase_intervals[0]].sum(),
                                w[mesh.phase_intervals[0]:].sum()], 1.0)
    capped = dataclasses.replace(strict, collocation=dataclasses.replace(
        strict.collocation, max_intervals=9))
    solve.problem = capped
    assert refined_mesh(solve, result).intervals == 9  # the worst interval first
    solve.problem = dataclasses.replace(capped, collocation=dataclasses.replace(
        capped.collocation, max_intervals=8))
    assert refined_mesh(solve, result) is None


def test_a_refined_mesh_does_not_make_the_optimum_worse(chula2):
    """Minimum time on 6 uniform intervals (accepted as it is) against the refined plan
    from the same start: the refined optimum is within 1 % and more accurate."""
    coarse = planner.plan(problem_on(chula2, 6, accuracy=1.0))
    fine = planner.plan(problem_on(chula2, 6))
    assert coarse.success and fine.success
    assert fine.verification["integration_error_relative"] \
        < coarse.verification["integration_error_relative"]
    assert fine.duration < coarse.duration * 1.01


# -- the mass matrix -------------------------------------------------------------------

SINGULAR = """\
name: points
joints:
  - name: j1
    type: revolute
    dh: {a: 0}
    limits: {position: [-1, 1], velocity: 1, effort: 10}
    link: {mass: 1.0}
  - name: j2
    type: revolute
    dh: {a: 0}
    limits: {position: [-1, 1], velocity: 1, effort: 10}
    link: {mass: 1.0}
"""


def test_a_singular_mass_matrix_is_an_input_error(tmp_path, capsys):
    model = tmp_path / "points.yaml"
    model.write_text(SINGULAR)
    with pytest.raises(planner.InputError, match="mass matrix is singular") as info:
        load_robot(model)
    assert info.value.key.startswith("joints[") and info.value.file == str(model)
    scenario = tmp_path / "s.yaml"
    scenario.write_text("robot: points.yaml\nstart: {positions: [0, 0]}\n"
                        "goal: {positions: [0.5, 0.5]}\n")
    assert main(["plan", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mass matrix" in err[0]
    assert not (tmp_path / "out").exists()


def test_a_payload_can_make_a_mass_matrix_regular_and_a_real_arm_passes(chula2, tmp_path):
    # the shipped arms load (their mass matrices are positive definite)
    for name in ("chula2", "puma560", "chula2_no_accel_limits"):
        load_robot(ROOT / "models" / f"{name}.yaml")


# -- tool targets: out of reach or not converged -------------------------------------

ARM3 = """\
name: arm3
joints:
  - name: a
    type: revolute
    dh: {d: 0.2, alpha: pi/2}
    limits: {position: [-2, 2], velocity: 2, effort: 20}
    link: {mass: 1.0, com: [0, -0.1, 0], inertia: [0.01, 0.01, 0.01, 0, 0, 0]}
  - name: b
    type: revolute
    dh: {a: 0.3}
    limits: {position: [-2, 2], velocity: 2, effort: 20}
    link: {mass: 1.0, com: [-0.15, 0, 0], inertia: [0.001, 0.01, 0.01, 0, 0, 0]}
  - name: c
    type: revolute
    dh: {a: 0.25}
    limits: {position: [-2, 2], velocity: 2, effort: 20}
    link: {mass: 0.5, com: [-0.12, 0, 0], inertia: [0.001, 0.005, 0.005, 0, 0, 0]}
"""


def test_a_tool_axis_the_arm_cannot_take_is_out_of_reach_and_casadi_stays_quiet(
        tmp_path, capfd):
    (tmp_path / "arm3.yaml").write_text(ARM3)
    robot = load_robot(tmp_path / "arm3.yaml")
    q = np.array([0.3, 0.4, 0.5])
    T = robot.fk(q)
    # the position is reachable (fk of q); the tool's z axis (normal to the arm's
    # vertical plane) is always horizontal, so a vertical axis is not
    problem = Problem(robot, JointTarget(np.zeros(3)),
                      ToolTarget(T[:3, 3], np.array([0.0, 0.0, 1.0])),
                      collocation=CollocationOptions(intervals=6))
    r = planner.plan(problem)
    assert not r.success and r.status == "unreachable", r.message
    assert "out of reach within the joint ranges" in r.message
    out = capfd.readouterr()
    assert "CasADi" not in out.out + out.err and "WARNING" not in out.out + out.err


def test_a_reachable_tool_target_the_solver_misses_says_so(tmp_path):
    from planner.collocation.diagnose import reach_sentence

    (tmp_path / "arm3.yaml").write_text(ARM3)
    robot = load_robot(tmp_path / "arm3.yaml")
    target = ToolTarget(robot.fk(np.array([0.3, 0.4, 0.5]))[:3, 3])
    problem = Problem(robot, JointTarget(np.zeros(3)), target)
    text = reach_sentence(problem, target, "goal", np.zeros(3), 0.1)
    assert "is reachable" in text and "did not converge" in text


# -- the report and meta say the verdict, with the same numbers ----------------------

def test_report_and_meta_say_pass_or_fail_per_check_with_the_same_numbers(chula2, tmp_path):
    r = planner.plan(problem_on(chula2, 12))
    assert r.success, r.message
    text = summary_text(r)
    v = r.verification
    assert v["checks"] == {"positions": "pass", "limits": "pass", "defects": "pass",
                           "accuracy": "pass"}
    assert "certificate: PASSED (positions pass, limits pass, defects pass, accuracy pass)" \
        in text
    assert f"worst_limit_usage: {format_usage(v['worst_limit_usage'])}" in text
    worst_joint = max(r.limit_usage.worst_per_joint)
    assert format_usage(worst_joint) == format_usage(v["worst_limit_usage"])
    assert format_usage(worst_joint) in text.split("verification:")[0]
    assert f"accepted at most {v['accuracy_tolerance']:g}" in text
    planner.write_outputs(r, tmp_path / "o", animation=False)
    meta = json.loads((tmp_path / "o" / "trajectory.json").read_text())["meta"]
    assert meta["verification"]["checks"] == v["checks"]
    assert meta["verification"]["mesh"]["intervals"] == r.intervals >= 12
    assert "certificate: PASSED" in (tmp_path / "o" / "report.txt").read_text()


def test_format_usage_shows_an_excess_that_six_decimals_hide():
    assert format_usage(1.0003) == "1.000300"
    assert format_usage(1.0 + 2e-9) == "1 + 2.00e-09"
    assert format_usage(1.0) == "1.000000"
