"""Writing a robot model as a URDF (``planner export-urdf``), for ROS, RViz, MoveIt or
Pinocchio.

The chain becomes a URDF tree, one link per frame of the chain:

- ``base_link`` (frame 0), then for joint ``i`` (1..n) a joint of the model's name and
  type (``revolute``, ``continuous``, ``prismatic``) from link ``i-1`` to ``link<i>``,
  its ``<origin>`` the joint's ``origin`` (xyz [m], rpy [rad] as URDF's
  ``Rz(yaw) Ry(pitch) Rx(roll)``), its ``<axis>`` the model's axis;
- ``<limit>``: ``lower``/``upper`` (omitted for a continuous joint), ``velocity``,
  ``effort``; ``<dynamics damping friction>``: the viscous and Coulomb friction;
- ``link<i>``'s ``<inertial>``: its mass, the centre of mass as the inertial frame's
  origin (no rotation), and the inertia tensor about the centre of mass in the link's
  axes (``ixx ixy ixz iyy iyz izz`` [kg m^2]); a link without mass or inertia has none;
- the leaf link ``tool``: a fixed joint ``tool_joint`` from ``link<n>`` at
  ``n_T_tool = flange @ tool_offset``; the payload, when there is one, is ``tool``'s
  inertial (a point mass at its position in the tool frame).

What URDF cannot hold is left out and listed by :func:`unrepresented`: armature,
acceleration, jerk and effort-rate limits, the width of the smooth Coulomb sign, gravity
(a URDF reader assumes ``[0, 0, -9.81]``), the tool's approach axis and the collision
shapes. Numbers are written with the shortest text that reads back as the same double.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from planner.errors import InputError
from planner.io.files import atomic_write
from planner.model import COULOMB_WIDTH, RobotModel, matrix_rpy

BASE_LINK = "base_link"
TOOL_LINK = "tool"
STANDARD_GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2]: what URDF readers assume (no tag for it)


def link_name(i: int) -> str:
    """The URDF link of chain frame ``i`` (0: the base, 1..n: the link joint i moves)."""
    return BASE_LINK if i == 0 else f"link{i}"


def _num(x: float) -> str:
    return repr(float(x)) if x != 0 else "0"


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    T = np.asarray(T, float)
    ET.SubElement(parent, "origin", xyz=_vec(T[:3, 3]), rpy=_vec(matrix_rpy(T[:3, :3])))


def _inertial(link: ET.Element, mass: float, com, inertia) -> None:
    """Add ``<inertial>``: ``inertia`` is [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about ``com``."""
    if mass == 0 and not any(inertia):
        return
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", xyz=_vec(com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=_num(mass))
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    ET.SubElement(el, "inertia", ixx=_num(ixx), ixy=_num(ixy), ixz=_num(ixz), iyy=_num(iyy),
                  iyz=_num(iyz), izz=_num(izz))


def urdf_text(model: RobotModel) -> str:
    """The URDF of ``model`` (see the module's docstring), as XML text."""
    robot = ET.Element("robot", name=model.name)
    ET.SubElement(robot, "link", name=BASE_LINK)
    for i, joint in enumerate(model.joints, start=1):
        link = ET.SubElement(robot, "link", name=link_name(i))
        _inertial(link, joint.mass, joint.com, joint.inertia)
        el = ET.SubElement(robot, "joint", name=joint.name, type=joint.type)
        ET.SubElement(el, "parent", link=link_name(i - 1))
        ET.SubElement(el, "child", link=link_name(i))
        _origin(el, joint.origin_matrix)
        ET.SubElement(el, "axis", xyz=_vec(joint.axis))
        L = joint.limits
        limit = {"velocity": _num(L.velocity), "effort": _num(L.effort)}
        if joint.type != "continuous":
            limit = {"lower": _num(L.lower), "upper": _num(L.upper), **limit}
        ET.SubElement(el, "limit", limit)
        ET.SubElement(el, "dynamics", damping=_num(joint.viscous),
                      friction=_num(joint.coulomb))
    tool = ET.SubElement(robot, "link", name=TOOL_LINK)
    if model.payload.mass > 0:
        _inertial(tool, model.payload.mass, model.payload.position, (0.0,) * 6)
    el = ET.SubElement(robot, "joint", name=f"{TOOL_LINK}_joint", type="fixed")
    ET.SubElement(el, "parent", link=link_name(model.n))
    ET.SubElement(el, "child", link=TOOL_LINK)
    _origin(el, model.n_T_tool)
    ET.indent(robot, "  ")
    source = f" from {Path(model.source).name}" if model.source else ""
    lines = [f"{model.name}, written by the planner{source}.",
             f"The joint frames are the planner's chain; the leaf link '{TOOL_LINK}' is the "
             "tool frame."]
    lost = unrepresented(model)
    if lost:
        lines += ["Not representable in URDF, so not in this file:", *lost]
    head = '<?xml version="1.0"?>\n<!--\n' + "".join(f"  {x}\n" for x in lines) + "-->\n"
    return head + ET.tostring(robot, encoding="unicode") + "\n"


def unrepresented(model: RobotModel) -> list[str]:
    """What of ``model`` a URDF cannot hold (one sentence each; empty: nothing is lost)."""
    out = []
    names = lambda test: ", ".join(j.name for j in model.joints if test(j))  # noqa: E731
    for key, what in (("armature", "armature"), ("acceleration", "acceleration limits"),
                      ("jerk", "jerk limits"), ("effort_rate", "effort-rate limits")):
        if key == "armature":
            which = names(lambda j: j.armature != 0)
        else:
            which = names(lambda j, k=key: getattr(j.limits, k) is not None)
        if which:
            out.append(f"{what} ({which})")
    which = names(lambda j: j.coulomb != 0 and j.coulomb_width != COULOMB_WIDTH)
    if which:
        out.append(f"the Coulomb width ({which}; readers take {COULOMB_WIDTH})")
    if tuple(float(g) for g in model.gravity) != STANDARD_GRAVITY:
        out.append(f"gravity {list(model.gravity)} m/s^2 (readers assume "
                   f"{list(STANDARD_GRAVITY)})")
    if model.tool_axis != "z":
        out.append(f"the tool's approach axis ({model.tool_axis})")
    if model.collision.shapes or model.collision.radius or model.collision.radii:
        out.append("the collision shapes")
    return out


def write_urdf(model: RobotModel, path: str | Path) -> Path:
    """Write ``model`` as a URDF file, atomically (a temporary file in the same folder,
    then renamed: a failure leaves no half-written file, and an earlier file stands).

    Args:
        model: the model.
        path: the file to write; its folder is created.

    Returns:
        ``path``.

    Raises:
        InputError: the file cannot be written (names the file).
    """
    path = Path(path)
    text = urdf_text(model)
    if path.is_dir():
        raise InputError("is a folder: give the URDF file to write", file=str(path),
                         key="--out")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write(path, text)
    except OSError as exc:
        raise InputError(f"cannot write here ({exc.strerror or exc})", file=str(path),
                         key="--out") from exc


__all__ = ["BASE_LINK", "TOOL_LINK", "link_name", "unrepresented", "urdf_text", "write_urdf"]
