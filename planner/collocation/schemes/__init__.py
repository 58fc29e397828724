"""The collocation schemes: one interface (:class:`~.base.Scheme`), one rule per file.

- :mod:`.trapezoidal`: nodes only, accelerations linear between them.
- :mod:`.hermite_simpson`: nodes and interval midpoints, accelerations quadratic.

:data:`SCHEMES` maps each name to its class; :func:`get_scheme` makes one. A new scheme
is a new file with a :class:`~.base.Scheme` subclass, and one entry in :data:`SCHEMES`.
"""

from __future__ import annotations

from planner.collocation.schemes.base import Scheme
from planner.collocation.schemes.hermite_simpson import HermiteSimpson
from planner.collocation.schemes.trapezoidal import Trapezoidal

SCHEMES: dict[str, type[Scheme]] = {"hermite_simpson": HermiteSimpson,
                                    "trapezoidal": Trapezoidal}
SCHEME_NAMES = tuple(SCHEMES)


def get_scheme(name: str) -> Scheme:
    """The scheme called ``name``."""
    if name not in SCHEMES:
        raise ValueError(f"unknown collocation scheme {name!r}; use one of {sorted(SCHEMES)}")
    return SCHEMES[name]()


__all__ = ["SCHEMES", "SCHEME_NAMES", "HermiteSimpson", "Scheme", "Trapezoidal", "get_scheme"]
