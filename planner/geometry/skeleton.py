r"""Default link shapes: capsules around the skeleton of a model.

The skeleton (:mod:`planner.skeleton`) is the polyline through the joint frames: from
the origin of frame ``i-1`` to the foot of the perpendicular onto joint i's axis, then
along the axis to the origin of frame ``i`` (for a DH table, ``a_{i-1}`` along
``x_{i-1}``, then ``d_i`` along ``z_{i-1}``). Each bone of non-zero length becomes a
capsule:

- the piece to the foot of joint i+1's axis, in frame i, link i (``'link i a'``);
- the piece along joint i's axis, in frame i-1: for a prismatic joint its end point
  slides with ``q_i`` along the axis (a :class:`Slide`), and the capsule belongs to
  link i (it is the quill that joint i moves, ``'link i d'``); for a revolute joint the
  piece lies on joint i's axis, is fixed in frame i-1 and belongs to link i-1
  (``'link i-1 d<i>'``; for joint 1 that is the base post, ``'link 0 post'``);
- after the last joint: to the flange (``'link n a'``; DH frame n of a DH model), then to
  the tool point (``'link n tool'``).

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
from planner.skeleton import Bone, bone_length, bones, reach_bound

FALLBACK_RADIUS_FRACTION = 0.05  # of the reach, when no link has mass data


def _label(bone: Bone) -> str:
    if bone.kind == "d" and bone.slide is None:
        return f"d{bone.joint + 1}"
    return bone.kind


def _axis_in_link_frame(model: RobotModel, bone: Bone) -> np.ndarray:
    """Unit direction of a bone, in the frame of its link (where the inertia is)."""
    if bone.frame == bone.link - 1:  # a quill, along its joint's axis (fixed in frame i)
        return np.array(model.joints[bone.link - 1].axis, float)
    u = np.subtract(bone.b, bone.a)
    norm = np.linalg.norm(u)
    return u / norm if norm > 0 else np.array([0.0, 0.0, 1.0])


def derived_link_radii(model: RobotModel) -> dict[int, float]:
    """The default radius [m] of every link 0..n (see the module's docstring)."""
    longest: dict[int, tuple[float, np.ndarray]] = {}
    for bone in bones(model):
        length = bone_length(model, bone)
        axis = _axis_in_link_frame(model, bone)
        if bone.link not in longest or length > longest[bone.link][0]:
            longest[bone.link] = (length, axis)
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
        math.ceil(FALLBACK_RADIUS_FRACTION * reach_bound(model) * 100.0) / 100.0 or 0.01)
    return {link: derived.get(link, fallback) for link in range(model.n + 1)}


def default_link_shapes(
    model: RobotModel,
    radius: float | None = None,
    radii: Mapping[int, float] | None = None,
) -> tuple[LinkCapsule, ...]:
    """Capsules that contain the skeleton of ``model`` (see the module's docstring).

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
        LinkCapsule(bone.link, bone.a, bone.b, table[bone.link], frame=bone.frame,
                    b_slide=None if bone.slide is None else Slide(bone.slide, bone.direction),
                    name=f"link {bone.link} {_label(bone)}")
        for bone in bones(model)
    )
