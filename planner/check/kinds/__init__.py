"""The kinds of the check between points, one family per file.

Every module in this folder is imported here, and registers its kinds with
:func:`~planner.check.kinds.base.register` when imported, and so are the constraints of
:mod:`planner.constraints` (each a kind too): adding a kind is adding a file.
``joint_limits`` comes first, so the four joint limits keep their order in records.
"""

from __future__ import annotations

import importlib
import pkgutil

from planner.check.kinds.base import CheckContext, LimitKind, kind, register, registered
from planner.check.kinds.joint_limits import (
    ACCELERATION,
    EFFORT,
    POSITION,
    VELOCITY,
    BoundLimit,
    PositionLimit,
)

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in ("base", "joint_limits"):
        importlib.import_module(f"{__name__}.{_module}")

JOINT_KINDS = ("position", "velocity", "acceleration", "effort")

# The constraints of planner.constraints are kinds too (jerk, effort rate, tool speed,
# ...): importing them registers them after the kinds of this folder.
importlib.import_module("planner.constraints")

__all__ = ["ACCELERATION", "EFFORT", "JOINT_KINDS", "POSITION", "VELOCITY", "BoundLimit",
           "CheckContext", "LimitKind", "PositionLimit", "kind", "register", "registered"]
