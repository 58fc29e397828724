r"""The skeleton of a chain: the polyline through its joint frames, as straight bones.

Joint ``i``'s origin ``t_i`` (in frame ``i-1``) is reached from the origin of frame
``i-1`` in two straight pieces: first to the foot ``f_i = t_i - (t_i . u_i) u_i`` of the
perpendicular onto joint i's axis ``u_i`` (in frame ``i-1``), then along the axis to
``t_i`` (and on by ``q_i`` for a prismatic joint). After the last joint: the flange's
origin, then the tool's. For a DH table these are exactly its ``a`` and ``d`` pieces
(``a_{i-1}`` along ``x_{i-1}``, ``d_i`` along ``z_{i-1}``; :mod:`planner.dh`).

The collision capsules (:mod:`planner.geometry.skeleton`), the drawing
(:mod:`planner.viz.scene`) and the reach bound of a plan are built on these bones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model import RobotModel

ZERO = 1e-12  # [m] a piece shorter than this is no bone


@dataclass(frozen=True)
class Bone:
    """One straight piece of the skeleton.

    Attributes:
        link: the body it belongs to (0 = base, i = the link joint i moves).
        frame: the frame its points are given in (0 = base, i = link frame i).
        a, b: end points in ``frame`` [m], shape (3,).
        slide: 0-based index of the prismatic joint whose ``q`` moves ``b`` by
            ``q * direction``, or None.
        direction: that direction in ``frame`` (unit), shape (3,).
        kind: 'a' (to the foot of the next axis), 'd' (along a revolute axis, or a
            prismatic joint's quill), 'post' (joint 1's revolute axis piece, on the
            base), 'tool' (flange to tool).
        joint: 0-based index of the joint whose placement the bone leads to (n: the
            flange and the tool).
    """

    link: int
    frame: int
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    slide: int | None = None
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
    kind: str = "a"
    joint: int = 0


def _t(x) -> tuple[float, float, float]:
    return tuple(float(v) for v in x)


def axis_split(model: RobotModel, i: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``(f, u, s)`` of joint ``i`` (0-based): the foot ``f`` of the perpendicular from
    the parent's origin onto the joint's axis, the axis ``u`` (unit) and the offset
    ``s = t . u`` along it, all in the parent's frame; ``t = f + s u``."""
    joint = model.joints[i]
    t = joint.origin_matrix[:3, 3]
    u = joint.axis_in_parent
    u = u / np.linalg.norm(u)
    s = float(t @ u)
    f = t - s * u
    f[np.abs(f) < ZERO] = 0.0
    return f, u, s


def bones(model: RobotModel) -> list[Bone]:
    """Every bone of ``model``, base first (see the module's docstring)."""
    out: list[Bone] = []
    zero = (0.0, 0.0, 0.0)
    for i, joint in enumerate(model.joints):
        f, u, s = axis_split(model, i)
        t = f + s * u
        if np.linalg.norm(f) > ZERO:
            out.append(Bone(i, i, zero, _t(f), kind="a", joint=i))
        if not joint.is_revolute:
            out.append(Bone(i + 1, i, _t(f), _t(t), slide=i, direction=_t(u), kind="d",
                            joint=i))
        elif abs(s) > ZERO:
            out.append(Bone(i, i, _t(f), _t(t), kind="post" if i == 0 else "d", joint=i))
    n = model.n
    flange = np.array(model.flange, float)[:3, 3]
    tool = model.n_T_tool[:3, 3]
    if np.linalg.norm(flange) > ZERO:
        out.append(Bone(n, n, zero, _t(flange), kind="a", joint=n))
    if np.linalg.norm(tool - flange) > ZERO:
        out.append(Bone(n, n, _t(flange), _t(tool), kind="tool", joint=n))
    return out


def slide_range(model: RobotModel, bone: Bone) -> tuple[float, float]:
    """The range [m] of a sliding bone's joint (``(0, 0)`` for a fixed bone)."""
    if bone.slide is None:
        return (0.0, 0.0)
    lim = model.joints[bone.slide].limits
    return (lim.lower, lim.upper)


def bone_length(model: RobotModel, bone: Bone) -> float:
    """A bone's largest length [m] over its joint's range."""
    a, b, e = (np.array(x, float) for x in (bone.a, bone.b, bone.direction))
    return max(float(np.linalg.norm(b + q * e - a)) for q in slide_range(model, bone))


def origin_offsets(model: RobotModel, lower=None, upper=None) -> np.ndarray:
    """``l_i = max_q |o_i - o_{i-1}|`` [m], the largest distance between the origins of
    frames i-1 and i over the range ``[lower, upper]`` (default the model's), shape (n,)."""
    lower = model.lower() if lower is None else np.asarray(lower, float)
    upper = model.upper() if upper is None else np.asarray(upper, float)
    out = []
    for i, joint in enumerate(model.joints):
        t = joint.origin_matrix[:3, 3]
        if joint.is_revolute:
            out.append(float(np.linalg.norm(t)))
        else:
            u = joint.axis_in_parent
            out.append(max(float(np.linalg.norm(t + q * u)) for q in (lower[i], upper[i])))
    return np.array(out)


def reach_bound(model: RobotModel, lower=None, upper=None) -> float:
    """An upper bound [m] of the tool origin's distance from the base origin over the
    joint range ``[lower, upper]`` (default the model's).

    The path base origin -> foot of joint 1's axis -> foot of joint 2's axis -> ... ->
    flange -> tool: each step from the foot ``f_i`` on joint i's axis to the next foot
    ``f_{i+1}`` (or the flange) is rigid in frame i up to joint i's own motion, so its
    length is ``|f_{i+1} + (s_i + q_i) u_i|`` in frame i (a rotation about ``u_i`` keeps
    it), largest at a range end for a prismatic joint. For a DH table this is
    ``sum hypot(a_i, d_i (+ q_i))`` plus the tool offset's length.
    """
    lower = model.lower() if lower is None else np.asarray(lower, float)
    upper = model.upper() if upper is None else np.asarray(upper, float)
    n = model.n
    flange = np.array(model.flange, float)[:3, 3]
    total = float(np.linalg.norm(axis_split(model, 0)[0]))
    for i, joint in enumerate(model.joints):
        s = axis_split(model, i)[2]
        u = np.array(joint.axis, float)
        nxt = axis_split(model, i + 1)[0] if i + 1 < n else flange
        qs = (0.0,) if joint.is_revolute else (lower[i], upper[i])
        total += max(float(np.linalg.norm(nxt + (s + q) * u)) for q in qs)
    return total + float(np.linalg.norm(model.n_T_tool[:3, 3] - flange))


__all__ = ["Bone", "axis_split", "bone_length", "bones", "origin_offsets", "reach_bound",
           "slide_range"]
