"""The constraint model: every limit on the motion as one object that every method
consumes (see :mod:`planner.constraints.base`).

Every module in this folder is imported here and registers its constraint when
imported: adding a constraint is adding a file. Besides the limits, two constraints
that are not limits live here: the tool targets (:mod:`.targets`) and the clearance
(:mod:`.clearance`). Each constraint is also a kind of the
check between points (:mod:`planner.check`).
"""

from __future__ import annotations

import importlib
import pkgutil

from planner.constraints.base import (
    Constraint,
    active,
    bound_fraction,
    constraints,
    inverse_bounds,
    joint_limit_constraints,
    register_constraint,
)

# the joint limits come first, then the two constraints that are not limits (the tool
# targets, then the clearance: their rows come first in the collocation NLP)
_FIRST = ("joint_limits", "targets", "clearance")
for _module in _FIRST:
    importlib.import_module(f"{__name__}.{_module}")
for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in ("base", *_FIRST):
        importlib.import_module(f"{__name__}.{_module}")

__all__ = ["Constraint", "active", "bound_fraction", "constraints", "inverse_bounds",
           "joint_limit_constraints", "register_constraint"]
