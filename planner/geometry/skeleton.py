r"""Default link shapes: capsules around the DH skeleton of a model.

The skeleton is the polyline through the frame origins: joint ``i`` goes from origin
``o_{i-1}`` along ``z_{i-1}`` by ``d_i`` (``d_i + q_i`` for a prismatic joint) and then
along ``x_i`` by ``a_i`` to ``o_i``. Each piece of non-zero length becomes a capsule:

- the d piece of joint i, in frame i-1 from ``(0, 0, 0)`` to ``(0, 0, d_i)``; for a
  prismatic joint the end point slides with ``q_i`` along z (a :class:`Slide`), and the
  capsule belongs to link i (it is the quill that joint i moves); for a revolute joint
  the piece lies on joint i's axis, is fixed in frame i-1 and belongs to link i-1 (for
  joint 1 that is the base post, link 0);
- the a piece of joint i, in frame i from ``(-a_i, 0, 0)`` to the origin, link i;
- the tool: in frame n from the origin to the tool point (``RobotModel.tool_offset``),
  link n.

Radii (:func:`derived_link_radii`): a link's radius is that of the solid cylinder with
the link's mass and its moment of inertia about the axis of its longest piece,
``rho = sqrt(2 I_axis / m)``, rounded up to the centimetre; a link with no mass data
(and the base) gets the largest radius of the model. For the shipped models:

- Chula 2: 0.037, 0.032, 0.032, 0.032 m for links 1, 2, 3 (quill), 5 -> 0.04 m for all
  (link 4 has no piece of non-zero length);
- PUMA 560: upper arm (link 2, 17.4 kg, I_xx = 0.13 kg m^2 about x_2) 0.122 -> 0.13 m;
  forearm (link 3, 4.8 kg, I_zz = 0.0125 kg m^2 about z_3) 0.072 -> 0.08 m; base post
  0.13 m (links 1, 4, 5, 6 have no piece of non-zero length).

Every radius can be overridden, for all links or per link.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from planner.errors import InputError
from planner.geometry.shapes import LinkCapsule, Slide
from planner.model import RobotModel

FALLBACK_RADIUS_FRACTION = 0.05  # of the reach, when no link has mass data
_ZERO = 1e-12  # [m] a piece shorter than this is not drawn as a capsule


def _pieces(model: RobotModel) -> list[tuple[int, int, tuple, tuple, Slide | None, str]]:
    """(link, frame, a, b, b_slide, label) for every piece of the skeleton."""
    out = []
    for i, joint in enumerate(model.joints, start=1):
        if not joint.is_revolute:
            out.append((i, i - 1, (0.0, 0.0, 0.0), (0.0, 0.0, joint.d),
                        Slide(i - 1, (0.0, 0.0, 1.0)), "d"))
        elif abs(joint.d) > _ZERO:
            link = i - 1
            label = "post" if i == 1 else f"d{i}"
            out.append((link, i - 1, (0.0, 0.0, 0.0), (0.0, 0.0, joint.d), None, label))
        if abs(joint.a) > _ZERO:
            out.append((i, i, (-joint.a, 0.0, 0.0), (0.0, 0.0, 0.0), None, "a"))
    tool = np.array(model.tool_offset)[:3, 3]
    if np.linalg.norm(tool) > _ZERO:
        out.append((model.n, model.n, (0.0, 0.0, 0.0), tuple(map(float, tool)), None, "tool"))
    return out


def _axis_in_link_frame(model: RobotModel, link: int, frame: int, a, b) -> np.ndarray:
    """Unit direction of a piece, in the frame of ``link`` (where the inertia is)."""
    u = np.asarray(b, float) - np.asarray(a, float)
    if frame == link - 1:  # z_{i-1} seen from frame i: (0, sin alpha_i, cos alpha_i)
        alpha = model.joints[link - 1].alpha
        u = np.array([0.0, math.sin(alpha), math.cos(alpha)]) * (np.linalg.norm(u) or 1.0)
    norm = np.linalg.norm(u)
    return u / norm if norm > 0 else np.array([0.0, 0.0, 1.0])


def _reach(model: RobotModel) -> float:
    total = 0.0
    for j in model.joints:
        d = abs(j.d) if j.is_revolute else max(abs(j.d + j.limits.lower),
                                               abs(j.d + j.limits.upper))
        total += math.hypot(j.a, d)
    return total + float(np.linalg.norm(np.array(model.tool_offset)[:3, 3]))


def derived_link_radii(model: RobotModel) -> dict[int, float]:
    """The default radius [m] of every link 0..n (see the module's docstring)."""
    longest: dict[int, tuple[float, np.ndarray]] = {}
    for link, frame, a, b, slide, _ in _pieces(model):
        length = float(np.linalg.norm(np.subtract(b, a)))
        if slide is not None:
            j = model.joints[slide.joint]
            length = max(abs(j.d + j.limits.lower), abs(j.d + j.limits.upper))
        axis = _axis_in_link_frame(model, link, frame, a, b)
        if link not in longest or length > longest[link][0]:
            longest[link] = (length, axis)
    derived: dict[int, float] = {}
    for link, (_, axis) in longest.items():
        if link == 0:
            continue
        joint = model.joints[link - 1]
        inertia = float(axis @ joint.inertia_matrix @ axis)
        if joint.mass > 0.0 and inertia > 0.0:
            rho = math.sqrt(2.0 * inertia / joint.mass)
            derived[link] = math.ceil(rho * 100.0 - 1e-9) / 100.0
    fallback = max(derived.values()) if derived else (
        math.ceil(FALLBACK_RADIUS_FRACTION * _reach(model) * 100.0) / 100.0 or 0.01)
    return {link: derived.get(link, fallback) for link in range(model.n + 1)}


def default_link_shapes(
    model: RobotModel,
    radius: float | None = None,
    radii: Mapping[int, float] | None = None,
) -> tuple[LinkCapsule, ...]:
    """Capsules that contain the DH skeleton of ``model`` (see the module's docstring).

    Args:
        model: the robot model.
        radius: one radius [m] for every link; None: :func:`derived_link_radii`.
        radii: per-link radii [m] (link index 0..n -> radius), overriding ``radius``.

    Returns:
        The capsules, base first. Names: ``'link 0 post'``, ``'link 2 a'``,
        ``'link 3 d'`` (a prismatic joint's quill), ``'link 5 tool'``.

    Raises:
        InputError: a radius is not positive, or ``radii`` names a link that does not
            exist.
    """
    table = derived_link_radii(model)
    if radius is not None:
        table = dict.fromkeys(table, radius)
    for link, value in (radii or {}).items():
        if link not in table:
            raise InputError(f"link {link} does not exist (links 0..{model.n})",
                             key=f"radii[{link}]")
        table[link] = value
    return tuple(
        LinkCapsule(link, a, b, table[link], frame=frame, b_slide=slide,
                    name=f"link {link} {label}")
        for link, frame, a, b, slide, label in _pieces(model)
    )
