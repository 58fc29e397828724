"""One result contract for both methods: a closed set of statuses, the same verification
record, and failed results (not exceptions) for well-formed problems without a solution."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from planner.check import PER_INTERVAL, TOLERANCE
from planner.planning import METHODS, plan
from planner.problem import CollocationOptions, JointTarget, Problem
from planner.result import VERIFICATION_KEYS, PlanResult, Status

Q0 = np.zeros(5)
Q1 = np.array([1.0, -0.5, -0.1, 0.5, 0.2])


@pytest.fixture(scope="module")
def both(chula2):
    col = plan(Problem(chula2, JointTarget(Q0), JointTarget(Q1),
                       collocation=CollocationOptions(intervals=20)))
    ret = plan(Problem(chula2, JointTarget(Q0), JointTarget(Q1), method="retime"))
    return col, ret


def test_both_methods_give_the_same_record(both):
    for r in both:
        assert r.success and r.status is Status.SOLVED and r.solver_status
        assert tuple(r.verification) == VERIFICATION_KEYS
        v = r.verification
        assert v["passed"] and v["per_interval"] == PER_INTERVAL and v["tolerance"] == TOLERANCE
        assert set(v["worst_usage"]) >= {"position", "velocity", "acceleration", "effort"}
        assert v["worst_limit_usage"] == pytest.approx(max(v["worst_usage"].values()))
        assert v["worst_limit_usage"] <= 1 + TOLERANCE
        # the per-joint usage and the record agree: one check, one grid
        assert r.limit_usage.samples_per_interval == PER_INTERVAL
        assert r.limit_usage.worst == pytest.approx(v["worst_limit_usage"])
        json.dumps({k: x for k, x in v.items()})  # serialisable as it is
    col, ret = both
    assert col.verification["max_defect"] < 1e-6
    assert all(ret.verification[k] is None for k in
               ("max_defect", "max_integration_error", "regularization"))
    assert json.dumps(col.status) == '"solved"' and f"{ret.status}" == "solved"


def test_the_status_set_is_closed(chula2):
    problem = Problem(chula2, JointTarget(Q0), JointTarget(Q1))
    with pytest.raises(ValueError):
        PlanResult(success=False, status="failed", message="", problem=problem,
                   method="collocation")
    assert {s.value for s in Status} == {"solved", "infeasible", "limits_between_points",
                                         "inaccurate", "unreachable", "iteration_limit",
                                         "solver_failed"}
    assert set(METHODS) == {"collocation", "retime"}


def test_no_solution_is_a_result_for_both_methods(chula2):
    """Gravity alone needs more than d3's effort limit: no motion exists, and both
    methods say so in a failed result naming d3 (the retiming without an exception)."""
    problem = Problem(chula2, JointTarget(Q0), JointTarget(Q1),
                      collocation=CollocationOptions(intervals=10))
    lim = problem.limits
    effort = lim.effort.copy()
    effort[2] = 15.0
    weak = dataclasses.replace(lim, effort=effort)
    for method in ("collocation", "retime"):
        r = plan(dataclasses.replace(problem, limits=weak, method=method))
        assert not r.success and r.status in (Status.INFEASIBLE, Status.SOLVER_FAILED), (
            method, r.status)
        assert "d3" in r.message, (method, r.message)
