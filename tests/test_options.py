"""Options declared on dataclass fields: one default, range and choices per option, checked
the same way from a file, from code and from the command line."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.collocation.schemes import get_scheme
from planner.errors import InputError
from planner.limits import Limits, LimitScales
from planner.options import check_fields, default_of, fields_with_spec, replace_checked, spec_of
from planner.problem import SCHEMES, CollocationOptions, JointTarget, Problem, RetimeOptions


def test_every_scheme_named_in_the_schema_is_implemented():
    assert spec_of(CollocationOptions, "scheme").choices == SCHEMES
    for name in SCHEMES:
        assert get_scheme(name).name == name
    with pytest.raises(ValueError):
        get_scheme("euler")


def test_defaults_live_on_the_field():
    assert CollocationOptions().intervals == default_of(CollocationOptions, "intervals") == 50
    assert default_of(Problem, "output_rate") == 100.0
    assert RetimeOptions().gridpoints is None


@pytest.mark.parametrize("cls, name, good, bad, reason", [
    (CollocationOptions, "intervals", 2000, 2001, "must be an integer from 2 to 2000, got 2001"),
    (CollocationOptions, "intervals", 2, 20.5, "must be an integer from 2 to 2000, got 20.5"),
    (CollocationOptions, "intervals", 50, True, "must be an integer from 2 to 2000, got True"),
    (CollocationOptions, "scheme", "trapezoidal", "trapezoid",
     "'trapezoid' is not one of hermite_simpson, trapezoidal; did you mean 'trapezoidal'?"),
    (RetimeOptions, "gridpoints", None, 1, "must be an integer from 2 to 20000, got 1"),
    (RetimeOptions, "start_speed", 0.0, -1.0, "must not be negative, got -1"),
    (Problem, "output_rate", 1e4, 0.0, "must be greater than zero, got 0"),
    (Problem, "output_rate", 1.0, float("nan"), "must be a finite number, got nan"),
    (Problem, "duration", None, 4000.0, "must be at most 3600, got 4000"),
    (LimitScales, "effort_scale", 1.0, 1.5, "must be at most 1, got 1.5"),
])
def test_one_check_per_option(cls, name, good, bad, reason):
    spec = spec_of(cls, name)
    assert spec.problem(good) is None
    assert spec.problem(bad) == reason


def test_replace_checked_names_the_flag_and_changes_nothing_on_error():
    options = CollocationOptions()
    changed = replace_checked(options, {"intervals": "--intervals"}, intervals=12,
                              scheme="trapezoidal")
    assert (changed.intervals, changed.scheme) == (12, "trapezoidal")
    with pytest.raises(InputError) as info:
        replace_checked(options, {"intervals": "--intervals"}, intervals=1)
    assert info.value.key == "--intervals" and "from 2 to 2000" in info.value.reason
    with pytest.raises(InputError) as info:
        replace_checked(options, scheme="euler")
    assert info.value.key == "collocation.scheme"
    assert options == CollocationOptions()


def test_check_fields_reports_the_scenario_key_and_file():
    check_fields(CollocationOptions())
    with pytest.raises(InputError) as info:
        check_fields(CollocationOptions(intervals=1), file="s.yaml")
    assert (info.value.file, info.value.key) == ("s.yaml", "collocation.intervals")


def test_every_scenario_key_is_documented():
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "scenario-format.md").read_text()
    from planner.limits import RateLimits, ToolLimits, ToolTilt

    for cls in (CollocationOptions, RetimeOptions, LimitScales, RateLimits, ToolLimits,
                ToolTilt, Problem):
        for spec in fields_with_spec(cls).values():
            if spec.key is not None:
                assert spec.name in doc, spec.key


def test_the_limits_in_force_follow_the_scales(chula2):
    m = chula2.model
    q0 = JointTarget(np.zeros(chula2.n))
    scales = LimitScales(velocity_scale=0.5, effort_scale=0.25)
    problem = Problem(chula2, q0, q0, scales=scales)
    np.testing.assert_array_equal(problem.limits.velocity, 0.5 * m.velocity_limits())
    np.testing.assert_array_equal(problem.limits.effort, 0.25 * m.effort_limits())
    np.testing.assert_array_equal(problem.limits.acceleration, m.acceleration_limits())
    assert Problem(chula2, q0, q0).scales == LimitScales()
    # replacing the scales derives the limits again
    slower = dataclasses.replace(problem, scales=LimitScales(velocity_scale=0.1))
    np.testing.assert_allclose(slower.limits.velocity, 0.1 * m.velocity_limits())
    np.testing.assert_array_equal(slower.limits.effort, m.effort_limits())
    # limits derived elsewhere bring their scales; limits given directly have none
    derived = Problem(chula2, q0, q0, limits=Limits.from_model(m, effort_scale=0.3))
    assert derived.scales == LimitScales(effort_scale=0.3)
    lim = Limits(m.lower(), m.upper(), m.velocity_limits() * 0.7, m.acceleration_limits(),
                 m.effort_limits())
    given = Problem(chula2, q0, q0, limits=lim)
    assert given.limits is lim and given.scales is None


@pytest.mark.parametrize("weights, reason", [
    ((1.0, 0.0), None),
    ((0.0, 2.5), None),
    ((-1.0, 0.0), "the time weight must not be negative, got -1"),
    ((1.0, float("inf")), "the torque weight must be a finite number, got inf"),
    ((2e6, 0.0), "the time weight must be at most 1e+06, got 2e+06"),
    ((0.0, 0.0), "at least one of the weights time and torque must be greater than zero"),
])
def test_objective_weights_have_one_check(weights, reason):
    from planner.problem import Objective

    assert Objective(*weights).problem() == reason
