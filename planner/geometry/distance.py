r"""Closed-form signed distances between a capsule and a sphere, capsule, box or half-space.

Every distance is written once as CasADi SX (``*_expr``: exact derivatives by
automatic differentiation, no finite differences), wrapped once per smoothing value
into a ``casadi.Function`` (``*_function``), and evaluated on the frozen shapes of
:mod:`planner.geometry.shapes` by the numpy evaluators (``*_distance``).

Signed: positive is the gap [m] between the shapes, negative the penetration depth
(the length of the shortest translation that separates them). For convex sets
``sd(A, B) = max_{|n|=1} (-h_A(n) - h_B(-n))`` with ``h`` the support function, so a
capsule of radius ``r`` around a segment ``S`` has ``sd(capsule, B) = sd(S, B) - r``:
every formula below is a distance from a segment, minus the radii.

Smoothing. With ``smoothing = 0`` the formulas are exact (up to the near-parallel
case of :func:`segment_segment_expr`). Exact distances are not differentiable where
two different closest pairs tie (a link parallel to a table top, to a box face or to
another capsule) and where a segment touches the other shape's core. With
``smoothing = eps > 0`` the two non-smooth operations are replaced by smooth lower
bounds:

- ``min(x, y)`` by ``smin(x, y) = (x + y - sqrt((x - y)^2 + eps^2)) / 2``, which lies
  in ``[min - eps/2, min]``; a balanced tree over ``m`` values loses at most
  ``ceil(log2 m) eps / 2`` (smin is non-decreasing in each argument and
  ``smin(x - d, y - d) = smin(x, y) - d``);
- ``max(x, y)`` by ``smax(x, y) = (x + y + sqrt((x - y)^2 + eps^2)) / 2 - eps/2``, in
  ``[max - eps/2, max]``;
- the length ``|v|`` by ``sqrt(v.v + eps^2) - eps``, in ``[|v| - eps, |v|]``.

So every smoothed value is conservative: never above the exact signed distance, and
below it by at most the gap of :func:`smoothing_gap` (``eps`` to ``3.5 eps``). The
clamps of the closest-point parameters stay exact: the distance of a point to a convex
set has a continuous gradient, and a clamped parameter only picks a feasible pair.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from planner import caches
from planner.geometry.shapes import Box, Capsule, HalfSpace, LinkCapsule, Obstacle, Sphere

DEFAULT_SMOOTHING = 1e-4  # [m]: smooth distances are at most a few tenths of a mm low
PARALLEL_SINE = 1e-6  # below this sine of the angle, two segments count as parallel

# Candidates of each formula (for the gaps).
_SEGSEG_CANDIDATES = 5
_SEGBOX_CANDIDATES = 28
_SAT_AXES = 6


def smoothing_gap(kind: str, smoothing: float) -> float:
    """Largest amount [m] by which the smoothed distance of ``kind`` ('sphere',
    'capsule', 'box', 'halfspace') lies below the exact one."""
    e = float(smoothing)
    tree = {"sphere": 0, "capsule": _SEGSEG_CANDIDATES, "box": _SEGBOX_CANDIDATES,
            "halfspace": 2}[kind]
    depth = math.ceil(math.log2(tree)) if tree > 1 else 0
    norm = 0.0 if kind == "halfspace" else e
    gap = norm + depth * e / 2
    if kind == "box":  # the penetrating branch: a smooth max over the six axes
        gap = max(gap, math.ceil(math.log2(_SAT_AXES)) * e / 2)
    return gap


# -- smooth building blocks -------------------------------------------------------------

def _min2(x, y, eps: float):
    if eps == 0.0:
        return ca.fmin(x, y)
    return 0.5 * (x + y - ca.sqrt((x - y) ** 2 + eps**2))


def _max2(x, y, eps: float):
    if eps == 0.0:
        return ca.fmax(x, y)
    return 0.5 * (x + y + ca.sqrt((x - y) ** 2 + eps**2)) - 0.5 * eps


def _tree(values: list, op, eps: float):
    """Balanced pairwise reduction (depth ceil(log2 m))."""
    values = list(values)
    while len(values) > 1:
        nxt = [op(values[k], values[k + 1], eps) for k in range(0, len(values) - 1, 2)]
        if len(values) % 2:
            nxt.append(values[-1])
        values = nxt
    return values[0]


def _norm(v, eps: float):
    if eps == 0.0:
        return ca.sqrt(ca.dot(v, v))
    return ca.sqrt(ca.dot(v, v) + eps**2) - eps


def _clamp01(t):
    return ca.fmin(ca.fmax(t, 0.0), 1.0)


def _safe_ratio(num, den, tiny: float = 0.0):
    """num / den where den > tiny, else 0 (both branches finite for the derivatives)."""
    ok = den > tiny
    return ca.if_else(ok, num / ca.if_else(ok, den, 1.0), 0.0)


def _closest_on_segment(p, a, b):
    d = b - a
    t = _clamp01(_safe_ratio(ca.dot(p - a, d), ca.dot(d, d)))
    return a + t * d


# -- expressions ------------------------------------------------------------------------

def point_segment_expr(p, a, b, smoothing: float = 0.0):
    """Distance [m] from point ``p`` to segment ``a``-``b`` (3-vectors): ``|p - c|`` with
    ``c`` the closest point, ``t = clamp((p - a).(b - a) / |b - a|^2, 0, 1)``."""
    return _norm(p - _closest_on_segment(p, a, b), smoothing)


def capsule_sphere_expr(a, b, r, center, radius, smoothing: float = 0.0):
    """Signed distance [m] between the capsule (``a``, ``b``, ``r``) and a sphere.

    Exact for ``smoothing = 0``; otherwise lower by at most ``smoothing``.
    """
    return point_segment_expr(center, a, b, smoothing) - r - radius


def segment_segment_expr(p1, q1, p2, q2, smoothing: float = 0.0):
    r"""Distance [m] between segments ``p1``-``q1`` and ``p2``-``q2``.

    The closest pair either has an end point of one segment (the distance is one of the
    four end-point-to-segment distances) or lies inside both (then it is the pair of
    closest points of the two lines, at

    .. math:: s^* = \frac{((p_2 - p_1) \times d_2) \cdot n}{n \cdot n}, \quad
              t^* = \frac{((p_2 - p_1) \times d_1) \cdot n}{n \cdot n}, \quad
              n = d_1 \times d_2,

    computed from cross products, which keep their accuracy as the lines turn
    parallel). The result is the minimum of five candidates: the four end-point
    distances and the distance at ``(clamp(s*), clamp(t*))``. Each candidate is the
    length of a pair of points of the two segments, so none is below the true
    distance, and one of them equals it: the minimum is exact and any rounding in
    ``s*, t*`` only picks another feasible pair (robust by construction).

    Parallel segments: when the sine of their angle is below ``PARALLEL_SINE`` the line
    candidate is replaced by the pair ``(p1, p2)``; the end-point candidates then
    exceed the distance ``h`` by at most ``sqrt(h^2 + (L delta)^2) - h <= min(L delta,
    (L delta)^2 / (2 h))``, ``L`` the shorter length, ``delta = |u1 - u2| =
    2 sin(angle / 2)`` for the unit directions (slide both closest points by the same
    length along their segments to the first end point: the offset, at right angles to
    both directions at an interior closest pair, gains at most that length times
    ``delta``, at right angles to itself). For exactly parallel segments an end point
    is always part of a closest pair: exact.
    """
    d1 = q1 - p1
    d2 = q2 - p2
    n = ca.cross(d1, d2)
    nn = ca.dot(n, n)
    w = p2 - p1
    scale = ca.dot(d1, d1) * ca.dot(d2, d2)
    tiny = PARALLEL_SINE**2
    ok = nn > tiny * scale
    safe_nn = ca.if_else(ok, nn, 1.0)
    s = ca.if_else(ok, _clamp01(ca.dot(ca.cross(w, d2), n) / safe_nn), 0.0)
    t = ca.if_else(ok, _clamp01(ca.dot(ca.cross(w, d1), n) / safe_nn), 0.0)
    candidates = [
        _norm((p1 + s * d1) - (p2 + t * d2), smoothing),
        point_segment_expr(p1, p2, q2, smoothing),
        point_segment_expr(q1, p2, q2, smoothing),
        point_segment_expr(p2, p1, q1, smoothing),
        point_segment_expr(q2, p1, q1, smoothing),
    ]
    return _tree(candidates, _min2, smoothing)


def capsule_capsule_expr(a1, b1, r1, a2, b2, r2, smoothing: float = 0.0):
    """Signed distance [m] between two capsules: segment distance minus both radii.

    Exact for ``smoothing = 0`` (see :func:`segment_segment_expr` for near-parallel
    segments); otherwise lower by at most ``smoothing_gap('capsule', smoothing)``.
    """
    return segment_segment_expr(a1, b1, a2, b2, smoothing) - r1 - r2


def capsule_halfspace_expr(a, b, r, point, normal, smoothing: float = 0.0):
    """Signed distance [m] between a capsule and the half-space ``normal . (x - point)
    <= 0`` (``normal`` a unit vector): the smaller of the two end points' signed plane
    distances, minus the radius (a segment's lowest point over a plane is an end
    point). Exact for ``smoothing = 0``, else lower by at most ``smoothing / 2``."""
    ha = ca.dot(normal, a - point)
    hb = ca.dot(normal, b - point)
    return _min2(ha, hb, smoothing) - r


def segment_box_expr(a, b, center, rotation, half, smoothing: float = 0.0):
    r"""Signed distance [m] between segment ``a``-``b`` and a box (``center``,
    ``rotation`` = base_R_box (3x3), half edge lengths ``half``).

    In the box frame the segment is ``x(t) = a' + t d``, ``t`` in [0, 1].

    Separated (exact): ``g(t)^2 = sum_i max(|x_i(t)| - h_i, 0)^2`` is convex, C1 and
    piecewise quadratic; on each piece the set ``S`` of coordinates outside the box,
    and on which side (``sigma_i = +-1``), is fixed and ``g^2`` is
    ``sum_{i in S} (a'_i + t d_i - sigma_i h_i)^2``, stationary at
    ``t_S = -sum_S d_i (a'_i - sigma_i h_i) / sum_S d_i^2``. The minimiser ``t*`` of
    ``g`` is an end point (t = 0, 1) or, because ``g^2`` is C1, the stationary point of
    the piece on either side of it (a constant piece borders a strictly convex piece
    that is stationary at the border, or the segment's end). So the distance is the
    minimum of ``g`` over ``t in {0, 1} u {clamp(t_S) : S in {-1, 0, 1}^3, S != 0}``:
    28 candidates, each the distance of a point of the segment (never too low).

    Penetrating (exact): the separating-axis values along the box axes ``e_i`` and
    the axes ``d x e_i`` (normalised),
    ``sep(u) = |u . m| - sum_i h_i |u_i| - |u . d| / 2`` with ``m`` the segment's
    midpoint, are each a lower bound of the signed distance, and their maximum ``L`` is
    positive exactly when the segment misses the box (separating-axis theorem). When
    ``L <= 0``, ``-L`` is the penetration depth: the Minkowski difference of the box
    and the segment is the zonotope of the generators ``h_i e_i`` and ``d``, whose
    facet normals are exactly these six axes, and the penetration depth is the
    smallest facet offset. The result is ``g_min if L > 0 else L``.

    With ``smoothing > 0`` both branches are smooth lower bounds; at ``L = 0`` (the
    segment touching the box: a capsule penetrating by its radius) they can differ by
    up to the gap, a small step of the conservative value.
    """
    Rt = rotation.T
    a_box = Rt @ (a - center)
    d = Rt @ (b - a)
    zero = ca.SX(3, 1)

    def g(t):
        x = a_box + t * d
        return _norm(ca.fmax(ca.fabs(x) - half, zero), smoothing)

    candidates = [g(0.0), g(1.0)]
    for s0 in (-1, 0, 1):
        for s1 in (-1, 0, 1):
            for s2 in (-1, 0, 1):
                sides = (s0, s1, s2)
                if sides == (0, 0, 0):
                    continue
                num = 0
                den = 0
                for i, sigma in enumerate(sides):
                    if sigma:
                        num += d[i] * (a_box[i] - sigma * half[i])
                        den += d[i] ** 2
                candidates.append(g(_clamp01(_safe_ratio(-num, den))))
    separated = _tree(candidates, _min2, smoothing)

    mid = a_box + 0.5 * d
    dd = ca.dot(d, d)

    def sep(u):
        return ca.fabs(ca.dot(u, mid)) - ca.dot(half, ca.fabs(u)) - 0.5 * ca.fabs(ca.dot(u, d))

    axes = [sep(ca.DM(np.eye(3)[:, i])) for i in range(3)]
    for i in range(3):
        c = ca.cross(d, ca.DM(np.eye(3)[:, i]))
        cc = ca.dot(c, c)
        ok = cc > 1e-18 * dd
        u = c / ca.sqrt(ca.if_else(ok, cc, 1.0))
        axes.append(ca.if_else(ok, sep(u), axes[i]))  # a repeated axis changes no max
    exact_sat = _tree(axes, _max2, 0.0)
    penetrating = _tree(axes, _max2, smoothing)
    return ca.if_else(exact_sat > 0, separated, penetrating)


def capsule_box_expr(a, b, r, center, rotation, half, smoothing: float = 0.0):
    """Signed distance [m] between a capsule and a box: :func:`segment_box_expr` minus
    the radius. Exact for ``smoothing = 0``, else lower by at most
    ``smoothing_gap('box', smoothing)``."""
    return segment_box_expr(a, b, center, rotation, half, smoothing) - r


# -- casadi.Functions -------------------------------------------------------------------

# Each function below is built once per smoothing value [m] and kept in the cache
# geometry.capsule_<kind>_distance, for this many values (a caller uses a few: the
# default and its own).
SMOOTHING_VALUES_KEPT = 16


def _sym(name: str, n: int = 3):
    return ca.SX.sym(name, n)


@caches.memoize("geometry.capsule_sphere_distance", SMOOTHING_VALUES_KEPT)
def capsule_sphere_function(smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """(a, b, r, center, radius) -> signed distance [m]."""
    a, b, c = _sym("a"), _sym("b"), _sym("center")
    r, rc = ca.SX.sym("r"), ca.SX.sym("radius")
    return ca.Function("capsule_sphere", [a, b, r, c, rc],
                       [capsule_sphere_expr(a, b, r, c, rc, smoothing)],
                       ["a", "b", "r", "center", "radius"], ["sd"])


@caches.memoize("geometry.capsule_capsule_distance", SMOOTHING_VALUES_KEPT)
def capsule_capsule_function(smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """(a1, b1, r1, a2, b2, r2) -> signed distance [m]."""
    a1, b1, a2, b2 = _sym("a1"), _sym("b1"), _sym("a2"), _sym("b2")
    r1, r2 = ca.SX.sym("r1"), ca.SX.sym("r2")
    return ca.Function("capsule_capsule", [a1, b1, r1, a2, b2, r2],
                       [capsule_capsule_expr(a1, b1, r1, a2, b2, r2, smoothing)],
                       ["a1", "b1", "r1", "a2", "b2", "r2"], ["sd"])


@caches.memoize("geometry.capsule_box_distance", SMOOTHING_VALUES_KEPT)
def capsule_box_function(smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """(a, b, r, center, rotation (3x3), half) -> signed distance [m]."""
    a, b, c, h = _sym("a"), _sym("b"), _sym("center"), _sym("half")
    R = ca.SX.sym("rotation", 3, 3)
    r = ca.SX.sym("r")
    return ca.Function("capsule_box", [a, b, r, c, R, h],
                       [capsule_box_expr(a, b, r, c, R, h, smoothing)],
                       ["a", "b", "r", "center", "rotation", "half"], ["sd"])


@caches.memoize("geometry.capsule_halfspace_distance", SMOOTHING_VALUES_KEPT)
def capsule_halfspace_function(smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """(a, b, r, point, normal) -> signed distance [m]; ``normal`` a unit vector."""
    a, b, p, n = _sym("a"), _sym("b"), _sym("point"), _sym("normal")
    r = ca.SX.sym("r")
    return ca.Function("capsule_halfspace", [a, b, r, p, n],
                       [capsule_halfspace_expr(a, b, r, p, n, smoothing)],
                       ["a", "b", "r", "point", "normal"], ["sd"])


# The obstacle kinds, and the numbers of each as the parameters of a distance.
OBSTACLE_PARAMETERS = {
    "sphere": 4,  # center (3), radius
    "capsule": 7,  # a (3), b (3), radius
    "box": 15,  # center (3), rotation (3x3, column by column), half edge lengths (3)
    "halfspace": 6,  # point (3), unit normal (3)
}


def obstacle_kind(obstacle: Obstacle) -> str:
    """'sphere', 'capsule', 'box' or 'halfspace'."""
    for kind, cls in (("sphere", Sphere), ("capsule", Capsule), ("box", Box),
                      ("halfspace", HalfSpace)):
        if isinstance(obstacle, cls):
            return kind
    raise TypeError(f"not an obstacle: {obstacle!r}")


def obstacle_parameters(obstacle: Obstacle) -> np.ndarray:
    """The numbers of ``obstacle`` in the order of :data:`OBSTACLE_PARAMETERS`."""
    kind = obstacle_kind(obstacle)
    if kind == "sphere":
        parts = [obstacle.center, [obstacle.radius]]
    elif kind == "capsule":
        parts = [obstacle.a, obstacle.b, [obstacle.radius]]
    elif kind == "box":
        parts = [obstacle.center, obstacle.rotation_matrix.ravel(order="F"),
                 obstacle.half_size]
    else:
        parts = [obstacle.point, obstacle.normal]
    return np.concatenate([np.asarray(x, float).ravel() for x in parts])


def parametric_distance_expr(a, b, r, kind: str, par, smoothing: float = DEFAULT_SMOOTHING):
    """Signed distance [m] between the capsule (``a``, ``b``, ``r``) and an obstacle of
    ``kind`` given by its numbers ``par`` (SX or DM, :func:`obstacle_parameters`)."""
    if kind == "sphere":
        return capsule_sphere_expr(a, b, r, par[0:3], par[3], smoothing)
    if kind == "capsule":
        return capsule_capsule_expr(a, b, r, par[0:3], par[3:6], par[6], smoothing)
    if kind == "box":
        return capsule_box_expr(a, b, r, par[0:3], ca.reshape(par[3:12], 3, 3),
                                par[12:15], smoothing)
    if kind == "halfspace":
        return capsule_halfspace_expr(a, b, r, par[0:3], par[3:6], smoothing)
    raise ValueError(f"unknown obstacle kind {kind!r}")


def obstacle_distance_expr(a, b, r, obstacle: Obstacle, smoothing: float = DEFAULT_SMOOTHING):
    """Signed distance [m] between the capsule (``a``, ``b`` SX or numbers, ``r``) and
    a fixed obstacle, as an SX expression (the obstacle's numbers are constants)."""
    return parametric_distance_expr(a, b, r, obstacle_kind(obstacle),
                                    ca.DM(obstacle_parameters(obstacle)), smoothing)


# -- numpy evaluators -------------------------------------------------------------------

def _capsule_args(capsule: Capsule | LinkCapsule) -> tuple:
    return np.array(capsule.a), np.array(capsule.b), float(capsule.radius)


def capsule_sphere_distance(capsule: Capsule, sphere: Sphere,
                            smoothing: float = DEFAULT_SMOOTHING) -> float:
    """Signed distance [m] between a capsule and a sphere (both in one frame)."""
    return float(capsule_sphere_function(float(smoothing))(
        *_capsule_args(capsule), np.array(sphere.center), sphere.radius))


def capsule_capsule_distance(first: Capsule, second: Capsule,
                             smoothing: float = DEFAULT_SMOOTHING) -> float:
    """Signed distance [m] between two capsules."""
    return float(capsule_capsule_function(float(smoothing))(
        *_capsule_args(first), *_capsule_args(second)))


def capsule_box_distance(capsule: Capsule, box: Box,
                         smoothing: float = DEFAULT_SMOOTHING) -> float:
    """Signed distance [m] between a capsule and a box."""
    return float(capsule_box_function(float(smoothing))(
        *_capsule_args(capsule), np.array(box.center), box.rotation_matrix, box.half_size))


def capsule_halfspace_distance(capsule: Capsule, halfspace: HalfSpace,
                               smoothing: float = DEFAULT_SMOOTHING) -> float:
    """Signed distance [m] between a capsule and a half-space."""
    return float(capsule_halfspace_function(float(smoothing))(
        *_capsule_args(capsule), np.array(halfspace.point), np.array(halfspace.normal)))


def signed_distance(capsule: Capsule, obstacle: Obstacle,
                    smoothing: float = DEFAULT_SMOOTHING) -> float:
    """Signed distance [m] between a capsule (a sphere: ``a == b``) and any obstacle."""
    if isinstance(obstacle, Sphere):
        return capsule_sphere_distance(capsule, obstacle, smoothing)
    if isinstance(obstacle, Capsule):
        return capsule_capsule_distance(capsule, obstacle, smoothing)
    if isinstance(obstacle, Box):
        return capsule_box_distance(capsule, obstacle, smoothing)
    if isinstance(obstacle, HalfSpace):
        return capsule_halfspace_distance(capsule, obstacle, smoothing)
    raise TypeError(f"not an obstacle: {obstacle!r}")
