"""Coulomb friction: the smooth sign against its closed form (Pinocchio has no friction),
and plans of an arm with friction on every joint kind, from rest and through reversals.

The arm (tests/models/elbow_friction.yaml) has a revolute base, a revolute shoulder and a
prismatic slide, each with viscous and Coulomb friction.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.collocation import verify
from planner.collocation.method import CollocationSolve
from planner.dynamics import coulomb_term
from planner.io import load_robot
from planner.problem import CollocationOptions, JointTarget, Objective, Problem

ELBOW = Path(__file__).parent / "models" / "elbow_friction.yaml"
START = np.array([0.0, 0.0, 0.05])
GOAL = np.array([1.0, 0.6, 0.2])


@pytest.fixture(scope="module")
def elbow():
    return load_robot(ELBOW)


@pytest.fixture(scope="module")
def oracle(elbow):
    from collocation_cases import PinocchioOracle

    return PinocchioOracle(elbow)


def friction_closed_form(robot, qd):
    """viscous qd + coulomb tanh(qd / width), per joint, for qd of shape (m, n)."""
    j = robot.model.joints
    v = np.array([x.viscous for x in j])
    c = np.array([x.coulomb for x in j])
    w = np.array([x.coulomb_width for x in j])
    return v * qd + c * np.tanh(qd / w)


def test_smooth_coulomb_matches_its_closed_form_on_both_joint_kinds(elbow, oracle):
    rng = np.random.default_rng(7)
    lo = np.array([j.limits.lower for j in elbow.model.joints])
    hi = np.array([j.limits.upper for j in elbow.model.joints])
    q = rng.uniform(lo, hi, (20, 3))
    # velocities inside the width, at its edges and far beyond, of both signs
    qd = rng.choice([-1.0, 1.0], (20, 3)) * rng.choice([0.0, 1e-3, 0.05, 0.2, 1.5], (20, 3))
    qdd = rng.normal(size=(20, 3))
    mine = elbow.rnea_batch(q, qd, qdd)
    rigid = oracle.rnea(q, qd, qdd)  # Pinocchio: no friction
    np.testing.assert_allclose(mine - rigid, friction_closed_form(elbow, qd), atol=1e-9)
    assert {j.type for j in elbow.model.joints} == {"revolute", "prismatic"}


def test_the_smooth_sign_is_odd_bounded_and_near_the_sign_beyond_its_width(elbow):
    joint = elbow.model.joints[2]
    v = np.linspace(-1, 1, 2001)
    f = coulomb_term(joint, v)
    np.testing.assert_allclose(f, -coulomb_term(joint, -v), atol=0)
    assert np.all(np.abs(f) <= joint.coulomb) and np.all(np.abs(f[np.abs(v) < 0.1]) < joint.coulomb)
    far = np.abs(v) > 2.65 * joint.coulomb_width
    assert np.all(np.abs(f[far]) > 0.99 * joint.coulomb)
    assert coulomb_term(joint, np.array([0.0]))[0] == 0.0


def test_the_width_is_a_model_key(tmp_path):
    text = ELBOW.read_text().replace("coulomb: 3.0}", "coulomb: 3.0, coulomb_width: 0.002}")
    path = tmp_path / "narrow.yaml"
    path.write_text(text)
    assert load_robot(path).model.joints[2].coulomb_width == 0.002
    bad = tmp_path / "zero.yaml"
    bad.write_text(text.replace("coulomb_width: 0.002", "coulomb_width: 0"))
    with pytest.raises(planner.InputError, match="coulomb_width"):
        load_robot(bad)


def plan_checked(problem, oracle):
    """Plan; the certificate passes; the exported rows' efforts are Pinocchio's rigid
    inverse dynamics plus the same smooth friction."""
    r = planner.plan(problem)
    assert r.success, r.message
    assert r.verification["passed"] and set(r.verification["checks"].values()) == {"pass"}
    s = r.trajectory.sample_uniform(100.0)
    expected = oracle.rnea(s.q, s.qd, s.qdd) + friction_closed_form(problem.robot, s.qd)
    np.testing.assert_allclose(s.tau, expected, atol=1e-8)
    return r


@pytest.mark.parametrize("objective, duration", [(Objective.minimum_time(), None),
                                                 (Objective.minimum_torque(), 2.0)])
def test_plans_from_rest_with_coulomb_friction_on_every_joint(elbow, oracle, objective,
                                                              duration):
    problem = Problem(elbow, JointTarget(START), JointTarget(GOAL), objective=objective,
                      duration=duration, collocation=CollocationOptions(intervals=20))
    r = plan_checked(problem, oracle)
    qd = r.trajectory.evaluate(np.linspace(0, r.duration, 50)).qd
    assert np.all(np.abs(qd[0]) == 0) and np.all(np.max(np.abs(qd), axis=0) > 0.05)


def test_plans_out_and_back_through_velocity_reversals(elbow, oracle):
    via = JointTarget(np.array([0.8, 0.5, 0.25]))
    problem = Problem(elbow, JointTarget(START), JointTarget(START), via=(via,),
                      collocation=CollocationOptions(intervals=20))
    r = plan_checked(problem, oracle)
    qd = r.trajectory.evaluate(np.linspace(0, r.duration, 400)).qd
    for j in range(3):  # every joint goes out, then back
        assert qd[:, j].max() > 0.05 and qd[:, j].min() < -0.05


def test_the_integration_check_stops_at_its_step_and_time_limits(elbow):
    problem = Problem(elbow, JointTarget(START), JointTarget(GOAL),
                      collocation=CollocationOptions(intervals=10, accuracy=1.0))
    solve = CollocationSolve(problem)
    solve.run_mesh()
    scheme, sol = solve.built.kernels.scheme, solve.attempts[-1].solution
    out = verify.integration_error(elbow, scheme, sol, max_evaluations=3)
    assert not out["success"] and "limit of 3 evaluations" in out["reason"]
    assert out["relative"] == np.inf
    t0 = time.perf_counter()
    out = verify.integration_error(elbow, scheme, sol, max_wall=0.0)
    assert not out["success"] and "time limit" in out["reason"]
    assert time.perf_counter() - t0 < 30  # a bound on a hang, not a timing measurement


def test_a_stopped_integration_check_fails_the_plan_with_its_reason(elbow, monkeypatch):
    from planner.collocation import method

    def stopped(*args, **kw):
        return verify.integration_error(*args, **dict(kw, max_evaluations=1))

    monkeypatch.setattr(method, "integration_error", stopped)
    problem = Problem(elbow, JointTarget(START), JointTarget(GOAL),
                      collocation=dataclasses.replace(CollocationOptions(intervals=10),
                                                      mesh_rounds=0))
    r = planner.plan(problem)
    assert not r.success and r.status == "inaccurate"
    assert "the accuracy could not be verified" in r.message and "evaluations" in r.message
    assert r.verification["checks"]["accuracy"] == "fail"
