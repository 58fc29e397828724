"""The clearance's kind of the check between points is the clearance constraint,
:class:`planner.constraints.clearance.ClearanceLimit`; its names are found here too.

(:func:`planner.collocation.nlp.clearance.tighten_clearance` imports
``usage_to_clearance`` from here, and that module's source is part of the key of the
compiled clearance kernels on disk: an edit of it would recompile them all.) The names
resolve on first use, since :mod:`planner.constraints` imports the check's base while
this folder is imported.
"""

from __future__ import annotations

_NAMES = ("UNIT", "ClearanceLimit", "usage_to_clearance")  # resolved by __getattr__


def __getattr__(name: str):
    if name in _NAMES:
        from planner.constraints import clearance

        return getattr(clearance, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
