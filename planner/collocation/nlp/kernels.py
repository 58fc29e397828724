"""The small SX functions that the NLP repeats at every point and interval.

Each kernel takes the scaled variables of one place (a point, an interval, a target) and
its parameters; all are built once per (model, scheme), on first use, and do not depend
on the mesh. A point's variables are ``z = (q/q_s, qd/qd_s, qdd/qdd_s)`` (3 n entries);
an interval's are ``u = (z_0, [z_m], T, z_1)`` with ``T`` its phase duration.

- ``point``: z -> tau / tau_s (the inverse dynamics).
- ``interval``: (u; w) -> the scheme's defects, scaled (w: the interval's fraction of
  its phase).
- ``interior``: (u; w) -> the scheme's interior-bound quantities (inner Bernstein
  coefficients of the velocity and acceleration interpolants, and for Hermite–Simpson
  the effort at the midpoint state with the inner acceleration), scaled;
  ``interior_kinds`` gives the (kind, joint) of each row.
- ``torque``: (u; w, 1/effort^2, weight) -> weight * the scheme's quadrature of
  sum_i (tau_i / effort_i)^2 over the interval [s].
- ``smooth``: (u; weight) -> weight * sum of squared differences of the scaled
  accelerations between consecutive points (the optional regularisation).
- ``tool`` / ``tool_axis``: (q/q_s; target) -> tool position error [m] and, for
  ``tool_axis``, the approach axis's components along two directions normal to the
  target axis (zero) and along it (positive).
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from planner import caches
from planner.collocation.nlp.scaling import Scales, model_scales
from planner.collocation.schemes import get_scheme
from planner.dynamics import rnea_expr, tool_transform_expr
from planner.model import RobotModel

NAMES = ("point", "interval", "interior", "torque", "smooth", "tool", "tool_axis")


def _split(z: ca.SX, s: Scales):
    n = len(s.q)
    return z[:n] * s.q, z[n:2 * n] * s.qd, z[2 * n:] * s.qdd


def mass_diagonal(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """Diagonal of the mass matrix at q, shape (n,) (from the inverse dynamics)."""
    n = model.n
    qdd = ca.SX.sym("qdd", n)
    tau = rnea_expr(model, ca.DM(q), ca.DM.zeros(n), qdd, gravity=False, friction=False)
    return np.array(ca.Function("m", [qdd], [ca.diag(ca.jacobian(tau, qdd))])(0)).ravel()


class Kernels:
    """The kernels of one model and scheme (each built on first use), and their scales.

    Args:
        model: the robot model.
        scheme_name: 'trapezoidal' or 'hermite_simpson'.
    """

    def __init__(self, model: RobotModel, scheme_name: str) -> None:
        self.model = model
        self.scheme = get_scheme(scheme_name)
        self.scales = model_scales(model, mass_diagonal(model, model.middle()))
        s, n = self.scales, model.n
        self._z0, self._z1 = ca.SX.sym("z0", 3 * n), ca.SX.sym("z1", 3 * n)
        self._zm = ca.SX.sym("zm", 3 * n) if self.scheme.midpoints else None
        self._T, self._w = ca.SX.sym("T"), ca.SX.sym("w")
        self._h = self._T * self._w
        self._u = ca.vertcat(self._z0, *([self._zm] if self.scheme.midpoints else []),
                             self._T, self._z1)
        self._p0, self._p1 = _split(self._z0, s), _split(self._z1, s)
        self._pm = _split(self._zm, s) if self.scheme.midpoints else None
        self._empty = ca.SX.sym("none", 0)

    # -- the symbols of one place, for the kernels of planner.constraints -------------
    def split(self, z: ca.SX):
        """(q, qd, qdd) of a point's scaled variables ``z`` (3 n)."""
        return _split(z, self.scales)

    @property
    def u(self) -> ca.SX:
        """An interval's scaled variables ``(z_0, [z_m], T, z_1)``."""
        return self._u

    @property
    def T(self) -> ca.SX:
        """The interval's phase duration (a symbol of :attr:`u`)."""
        return self._T

    @property
    def start(self):
        """(q, qd, qdd) at the interval's first node, in terms of :attr:`u`."""
        return self._p0

    @property
    def mid(self):
        """(q, qd, qdd) at the interval's midpoint, or None without midpoints."""
        return self._pm

    @property
    def end(self):
        """(q, qd, qdd) at the interval's last node."""
        return self._p1

    @cached_property
    def point(self) -> ca.Function:
        s = self.scales
        z = ca.SX.sym("z", 3 * self.model.n)
        return ca.Function("plc_point", [z, self._empty],
                           [rnea_expr(self.model, *_split(z, s)) / s.tau])

    @cached_property
    def interval(self) -> ca.Function:
        # Integral rules are divided by the interval's fraction w (their residuals scale
        # with h); midpoint identities are not.
        s, w = self.scales, self._w
        scale = {"q": ca.DM(s.q), "qd": ca.DM(s.qd)}
        res = self.scheme.defects(*self._p0, *self._p1, self._h, self._pm)
        rows = [r / (scale[kind.removesuffix("_mid")] * (1 if kind.endswith("_mid") else w))
                for kind, r in res]
        return ca.Function("plc_interval", [self._u, w], [ca.vertcat(*rows)])

    @cached_property
    def _interior(self) -> tuple[ca.Function, tuple[tuple[str, int], ...]]:
        s, n, mid = self.scales, self.model.n, self._pm
        (_, v0, a0), (_, v1, a1) = self._p0, self._p1
        inner = []
        for kind, e in self.scheme.interior_bounds(v0, a0, v1, a1, mid[2] if mid else None,
                                                   self._h):
            if kind == "midpoint_effort":
                kind, e = "effort", rnea_expr(self.model, mid[0], mid[1], e)
            inner.append((kind, e))
        unit = {"velocity": s.qd, "acceleration": s.qdd, "effort": s.tau}
        # Joints without an acceleration limit in the model get no acceleration rows.
        bounded = {"velocity": np.ones(n, bool), "effort": np.ones(n, bool),
                   "acceleration": np.isfinite(self.model.acceleration_limits())}
        kinds = tuple((k, j) for k, _ in inner for j in range(n) if bounded[k][j])
        rows = [e[j] / unit[k][j] for k, e in inner for j in range(n) if bounded[k][j]]
        return ca.Function("plc_interior", [self._u, self._w], [ca.vertcat(*rows)]), kinds

    @property
    def interior(self) -> ca.Function:
        return self._interior[0]

    @property
    def interior_kinds(self) -> tuple[tuple[str, int], ...]:
        return self._interior[1]

    @cached_property
    def torque(self) -> ca.Function:
        n = self.model.n
        inv_e2 = ca.SX.sym("inv_e2", n)
        weight = ca.SX.sym("weight")

        def load(point):
            return ca.dot(inv_e2, rnea_expr(self.model, *point) ** 2)

        mid = load(self._pm) if self.scheme.midpoints else 0
        quad = self.scheme.quadrature(load(self._p0), mid, load(self._p1), self._h)
        return ca.Function("plc_torque", [self._u, ca.vertcat(self._w, inv_e2, weight)],
                           [weight * quad])

    @cached_property
    def smooth(self) -> ca.Function:
        n = self.model.n
        acc = slice(2 * n, 3 * n)
        accs = self.scheme.acceleration_points(
            self._z0[acc], self._zm[acc] if self.scheme.midpoints else None, self._z1[acc])
        pairs = len(accs) - 1
        diffs = sum(ca.sumsqr(accs[k + 1] - accs[k]) for k in range(pairs)) * pairs
        weight = ca.SX.sym("weight")
        return ca.Function("plc_smooth", [self._u, weight], [weight * diffs])

    @cached_property
    def _tool(self) -> tuple[ca.Function, ca.Function]:
        model = self.model
        qz = ca.SX.sym("qz", model.n)
        world_T_tool = tool_transform_expr(model, qz * self.scales.q)
        position = ca.SX.sym("position", 3)
        frame = ca.SX.sym("axis_frame", 9)
        pos_err = world_T_tool[:3, 3] - position
        axis = world_T_tool[:3, :3] @ ca.DM(model.tool_axis_vector)
        axis_rows = ca.vertcat(ca.dot(frame[:3], axis), ca.dot(frame[3:6], axis),
                               ca.dot(frame[6:], axis))
        return (ca.Function("plc_tool", [qz, position], [pos_err]),
                ca.Function("plc_tool_axis", [qz, ca.vertcat(position, frame)],
                            [ca.vertcat(pos_err, axis_rows)]))

    @property
    def tool(self) -> ca.Function:
        return self._tool[0]

    @property
    def tool_axis(self) -> ca.Function:
        return self._tool[1]


@caches.memoize("collocation.kernels", 16)
def build_kernels(model: RobotModel, scheme_name: str) -> Kernels:
    """The kernels of ``model`` for the scheme ``scheme_name`` (one object per process)."""
    return Kernels(model, scheme_name)
