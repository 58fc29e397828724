"""Retiming failures name the joint and the place; and the retimed line is never faster
than the collocation optimum."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from retime_cases import Q_GOAL, Q_START, limits_with, oracle

from planner.collocation import solve as solve_collocation
from planner.errors import InputError
from planner.limits import Limits
from planner.problem import CollocationOptions, JointTarget, Problem, RetimeOptions
from planner.result import Status
from planner.retime import retime_waypoints, straight_line
from planner.retime.path import build_path
from planner.robot import Robot

# -- failures say why ------------------------------------------------------------------------

def no_timing(result, pattern: str):
    """``result`` is a failed plan (no exception: a problem without a timing is well
    formed) whose status is infeasible and whose message matches ``pattern``."""
    assert not result.success and result.status == Status.INFEASIBLE, result.status
    assert re.search(pattern, result.message), result.message
    return result


def test_gravity_beyond_the_effort_limit_names_d3(chula2):
    """The quill carries links 3-5 (1.9 kg, 18.6 N): with d3's limit at 15 N no timing
    exists, whether or not d3 moves."""
    base = Limits.from_model(chula2.model)
    effort = base.effort.copy()
    effort[2] = 15.0
    limits = limits_with(base, effort=effort)
    for goal in (Q_GOAL, np.array([1.0, 0, 0, 0, 0])):
        res = no_timing(straight_line(chula2, Q_START, goal, limits),
                        r"d3.*above its effort limit 15 N")
        assert "s = 0.0000" in res.message


def test_gravity_failure_part_way_names_the_place(chula2):
    """q5 lifts link 5 (0.4 kg, 0.04 m): its holding effort grows as q5 goes from 1.5 to
    0. With its limit at 0.1 N m the error must name q5 and the first place where
    Pinocchio's gravity torque exceeds the limit (to within one gridpoint)."""
    base = Limits.from_model(chula2.model)
    effort = base.effort.copy()
    effort[4] = 0.1
    limits = limits_with(base, effort=effort)
    q0 = np.array([0.3, 0.2, -0.1, 0.4, 1.5])
    q1 = np.array([0.3, 0.2, -0.1, 0.4, 0.0])
    res = no_timing(straight_line(chula2, q0, q1, limits, RetimeOptions(gridpoints=101)),
                    "joint q5")
    s_reported = float(re.search(r"s = ([0-9.]+)", res.message).group(1))
    pm, data = oracle(chula2)
    s = np.linspace(0, 1, 2001)
    g5 = [abs(pin.computeGeneralizedGravity(pm, data, q0 + si * (q1 - q0))[4]) for si in s]
    s_first = s[np.argmax(np.array(g5) > 0.1)]
    assert 0.2 < s_first < 0.9
    assert s_first - 1e-12 <= s_reported <= s_first + 0.01


def test_friction_above_the_effort_limit_names_the_joint(chula2):
    """Coulomb friction of q1 above its effort limit: q1 cannot start to move (and a
    path that leaves q1 still is unaffected)."""
    joints = tuple(replace(j, coulomb=13.0 if j.name == "q1" else 0.0)
                   for j in chula2.model.joints)
    robot = Robot(replace(chula2.model, joints=joints))
    limits = Limits.from_model(robot.model)
    no_timing(straight_line(robot, Q_START, Q_GOAL, limits), r"s = 0\.0000.*effort limit of q1")
    q1_still = Q_GOAL * np.array([0, 1, 1, 1, 1])
    assert straight_line(robot, Q_START, q1_still, limits).success


def test_end_speed_out_of_reach_names_the_binding_limit(chula2):
    limits = Limits.from_model(chula2.model, acceleration_scale=0.01)
    no_timing(straight_line(chula2, Q_START, Q_GOAL, limits, RetimeOptions(end_speed=1.9)),
              "acceleration limit of q1")
    no_timing(straight_line(chula2, Q_START, Q_GOAL, limits, RetimeOptions(start_speed=5.0)),
              "velocity limit 3")


def test_malformed_paths_are_input_errors(chula2):
    limits = Limits.from_model(chula2.model)
    with pytest.raises(InputError, match="zero length"):
        straight_line(chula2, Q_GOAL, Q_GOAL, limits)
    with pytest.raises(InputError, match=r"waypoint 1 puts joint q1 at 3.*outside"):
        retime_waypoints(chula2, [Q_START, [3.0, 0, 0, 0, 0], Q_GOAL], limits)
    with pytest.raises(InputError, match="5 positions"):
        straight_line(chula2, Q_START, Q_GOAL[:4], limits)
    with pytest.raises(InputError, match="shape"):
        retime_waypoints(chula2, [Q_START], limits)
    with pytest.raises(InputError, match="start_speed"):
        straight_line(chula2, Q_START, Q_GOAL, limits, RetimeOptions(start_speed=-1.0))


# -- against the collocation ------------------------------------------------------------------

def test_retimed_line_is_never_faster_than_the_collocation_optimum(chula2):
    """The collocation optimises over every path, the retiming over one: its minimum time
    can only be longer (to within the collocation's discretisation)."""
    problem = Problem(chula2, JointTarget(Q_START), JointTarget(Q_GOAL),
                      collocation=CollocationOptions(intervals=20))
    optimum = solve_collocation(problem)
    assert optimum.success, optimum.message
    base = straight_line(chula2, Q_START, Q_GOAL, problem.limits)
    assert base.duration >= optimum.duration * (1 - 1e-3)


def test_a_spline_leaving_the_joint_range_is_a_failed_result(chula2):
    """d3 climbs to -0.002 m twice, 2 mm under its upper bound 0: the spline between
    the two bulges over the bound. The result fails (no exception) and names the place;
    the height it reports is the spline's own at that s, above the bound."""
    limits = Limits.from_model(chula2.model)
    wp = np.zeros((4, 5))
    wp[:, 2] = [-0.2, -0.002, -0.002, -0.2]
    wp[:, 0] = [0.0, 0.5, 1.0, 1.5]
    res = no_timing(retime_waypoints(chula2, wp, limits),
                    r"joint d3 to [0-9.]+ at s = 0\.5000 \(between waypoints 1 and 2\)")
    height = float(re.search(r"d3 to ([0-9.]+)", res.message).group(1))
    path, _ = build_path(wp, limits, chula2.joint_names)
    assert height == pytest.approx(path(np.array([0.5]))[0, 2], rel=1e-5) and height > 0
    assert res.trajectory is None and res.verification == {}
