r"""The tool speed limit ``|v_tool| <= V`` (``limits.tool_speed`` [m/s]): the speed of the
tool frame's origin in the base frame, everywhere along the motion (a collaborative
arm's reduced speed near people, e.g. 0.25 m/s in ISO/TS 15066 practice).

``v_tool = J_v(q) qd`` with ``J_v`` the linear rows of the geometric Jacobian of the
tool origin (the derivative of the forward kinematics' position).

- Collocation: one row ``|v_tool|^2 / V^2 <= f^2`` at every collocation point, with
  ``1 / V^2`` a parameter; between the points the check between points measures it on
  the dense grid and tightens ``f`` where it is exceeded.
- Retiming: along a fixed path ``v_tool = J_v(q) q'(s) sd``, so the limit is the
  bound ``sd^2 <= (f V)^2 / |J_v q'|^2`` of TOPPRA's ``x`` at every gridpoint.
"""

from __future__ import annotations

import numpy as np

from planner import caches
from planner.constraints.base import Constraint, register_constraint


def tool_velocity_expr(model, q, qd):
    """The tool origin's velocity in the base frame [m/s], a CasADi (3, 1)."""
    import casadi as ca

    from planner.dynamics import tool_transform_expr

    qs, direction = ca.SX.sym("q", model.n), ca.SX.sym("d", model.n)
    position = tool_transform_expr(model, qs)[:3, 3]
    # the directional derivative on fresh symbols, then applied to the arguments
    fn = ca.Function("tool_velocity", [qs, direction], [ca.jtimes(position, qs, direction)])
    return fn(q, qd)


@caches.memoize("constraints.tool_velocity", 16)
def tool_velocity_function(model):
    """``(q, qd) -> v_tool`` (3,), a casadi.Function built once per model."""
    import casadi as ca

    q, qd = ca.SX.sym("q", model.n), ca.SX.sym("qd", model.n)
    return ca.Function("tool_velocity", [q, qd], [tool_velocity_expr(model, q, qd)])


def tool_speeds(robot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """``|v_tool|`` [m/s] of many states, shape (N,)."""
    (v,) = robot.evaluate_batch(tool_velocity_function(robot.model), q, qd)
    return np.linalg.norm(v, axis=1)


def _bound(problem) -> float | None:
    tool = getattr(problem, "tool_limits", None)
    return None if tool is None else tool.tool_speed


class ToolSpeedLimit(Constraint):
    name = "tool_speed"
    unit_word = "tool speed limit"
    per_joint = False
    key = "limits.tool_speed"
    place = "point"
    between = "checked"
    bounds_path_speed = True

    def applies(self, ctx):
        return ctx.problem is not None and _bound(ctx.problem) is not None

    def items(self, ctx):
        return ("tool",)

    def usage(self, samples, ctx, grid=None):
        return (tool_speeds(ctx.robot, samples.q, samples.qd) / _bound(ctx.problem))[:, None]

    def parameter_size(self, model):
        return 1

    def parameters(self, problem):
        return np.array([1.0 / _bound(problem) ** 2])

    def point_rows(self, model, q, qd, qdd, p):
        import casadi as ca

        return ca.sumsqr(tool_velocity_expr(model, q, qd)) * p[0]

    def row_items(self, model, scheme):
        return np.zeros(1, int)

    def row_bounds(self, problem, factor):
        f = np.asarray(factor, float)
        return np.full(f.shape, -np.inf), f ** 2

    def guess_slowdown(self, problem, q, qd):
        return max(1.0, float(np.max(tool_speeds(problem.robot, q, qd))) / _bound(problem))

    def path_speed_bound(self, problem, q, qs, factor):
        speed = tool_speeds(problem.robot, q, qs)  # |J_v q'| per unit of s
        with np.errstate(divide="ignore"):
            return np.where(speed > 0, (factor * _bound(problem) / speed) ** 2, np.inf)

    def report_line(self, problem, worst):
        return (f"tool speed: at most {worst * _bound(problem):.4g} m/s on the check's grid, "
                f"limit {_bound(problem):g} m/s (usage {worst:.4f})")


TOOL_SPEED = register_constraint(ToolSpeedLimit())
