r"""The tool tilt limit (``limits.tool_tilt: {axis: [x, y, z], angle: A}``): the tool's
approach axis (the model's ``tool.approach_axis``, in the base frame) stays within the
angle ``A`` [rad] of the direction ``axis`` for the whole motion (carrying an open
container upright, say).

- Collocation: one row ``a(q) . axis >= cos(f A)`` at every collocation point (``axis``
  a parameter, normalised); between the points the check between points measures the
  angle on the dense grid and tightens ``f`` where it is exceeded.
- Retiming: the tilt depends on the path's geometry only, not on its timing: a path
  that leaves the cone on any sample of the check's grid of the path is refused
  before it is timed (:meth:`ToolTiltLimit.path_failure`: 41 samples on every piece of
  the path's spline; the timed trajectory is then checked between points as usual).

Usage is the angle between the approach axis and ``axis`` over ``A``.
"""

from __future__ import annotations

import numpy as np

from planner import caches
from planner.constraints.base import Constraint, register_constraint

PATH_SAMPLES = 41  # per path segment, both ends included, for the retiming's refusal


def approach_axis_expr(model, q):
    """The tool's approach axis in the base frame, a CasADi (3, 1) unit vector."""
    import casadi as ca

    from planner.dynamics import tool_transform_expr

    return tool_transform_expr(model, q)[:3, :3] @ ca.DM(model.tool_axis_vector)


@caches.memoize("constraints.approach_axis", 16)
def approach_axis_function(model):
    """``q -> a(q)`` (3,), a casadi.Function built once per model."""
    import casadi as ca

    q = ca.SX.sym("q", model.n)
    return ca.Function("approach_axis", [q], [approach_axis_expr(model, q)])


def tilt(problem):
    tool = getattr(problem, "tool_limits", None)
    return None if tool is None else tool.tool_tilt


def tilt_angles(robot, q: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The angle [rad] between the approach axis and the unit ``axis``, shape (N,)."""
    (a,) = robot.evaluate_batch(approach_axis_function(robot.model), q)
    return np.arccos(np.clip(a @ np.asarray(axis, float), -1.0, 1.0))


class ToolTiltLimit(Constraint):
    name = "tool_tilt"
    unit_word = "tool tilt limit"
    per_joint = False
    key = "limits.tool_tilt"
    place = "point"
    between = "checked"

    def applies(self, ctx):
        return ctx.problem is not None and tilt(ctx.problem) is not None

    def items(self, ctx):
        return ("tool",)

    def usage(self, samples, ctx, grid=None):
        t = tilt(ctx.problem)
        return (tilt_angles(ctx.robot, samples.q, t.unit_axis) / t.angle)[:, None]

    def parameter_size(self, model):
        return 3

    def parameters(self, problem):
        return tilt(problem).unit_axis

    def point_rows(self, model, q, qd, qdd, p):
        import casadi as ca

        return ca.dot(approach_axis_expr(model, q), p)

    def row_items(self, model, scheme):
        return np.zeros(1, int)

    def row_bounds(self, problem, factor):
        f = np.asarray(factor, float)
        return np.cos(np.minimum(f * tilt(problem).angle, np.pi)), np.full(f.shape, np.inf)

    def sure_failure(self, problem):
        from planner.problem import JointTarget

        t = tilt(problem)
        named = [("start", problem.start), *((f"via[{i}]", v) for i, v in enumerate(problem.via)),
                 ("goal", problem.goal)]
        for name, target in named:
            if isinstance(target, JointTarget):
                angle = float(tilt_angles(problem.robot, np.atleast_2d(target.positions),
                                          t.unit_axis)[0])
                if angle > t.angle:
                    return (f"{name}: its positions tilt the tool's approach axis "
                            f"{angle:.4g} rad from {np.round(t.unit_axis, 4).tolist()}, more "
                            f"than limits.tool_tilt.angle {t.angle:g} rad")
            elif target.axis is not None:
                b = np.asarray(target.axis, float) / np.linalg.norm(target.axis)
                angle = float(np.arccos(np.clip(b @ t.unit_axis, -1.0, 1.0)))
                if angle > t.angle:
                    return (f"{name}: its tool_axis is {angle:.4g} rad from "
                            f"{np.round(t.unit_axis, 4).tolist()}, more than "
                            f"limits.tool_tilt.angle {t.angle:g} rad")
        return ""

    def path_failure(self, problem, path):
        t = tilt(problem)
        edges = np.asarray(path.poly.x, float)
        s = np.unique(np.concatenate([np.linspace(a, b, PATH_SAMPLES)
                                      for a, b in zip(edges[:-1], edges[1:], strict=True)]))
        angles = tilt_angles(problem.robot, path(s), t.unit_axis)
        worst = int(np.argmax(angles))
        if angles[worst] <= t.angle * (1 + 1e-3):  # the check's tolerance
            return ""
        return (f"the fixed path tilts the tool's approach axis {angles[worst]:.4g} rad from "
                f"{np.round(t.unit_axis, 4).tolist()} at s = {s[worst]:.4g}, more than "
                f"limits.tool_tilt.angle {t.angle:g} rad: no timing can help (plan it with "
                "method collocation, or give a path that keeps the tool upright)")

    def report_line(self, problem, worst):
        t = tilt(problem)
        return (f"tool tilt: at most {worst * t.angle:.4g} rad from "
                f"{np.round(t.unit_axis, 4).tolist()} on the check's grid, limit {t.angle:g} "
                f"rad (usage {worst:.4f})")


TOOL_TILT = register_constraint(ToolTiltLimit())
