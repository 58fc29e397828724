"""Import toppra without paying for matplotlib.pyplot.

toppra's algorithm and parametrizer modules import ``matplotlib.pyplot`` at their top for
their optional plotting methods; importing pyplot costs about half a second, more than
the retiming itself. While toppra is imported, ``matplotlib.pyplot`` is a stand-in module
that imports the real pyplot on its first attribute access (only toppra's plotting
methods touch it); afterwards the stand-in is removed, so any other ``import
matplotlib.pyplot`` gets the real module.
"""

from __future__ import annotations

import importlib
import sys
import types

PYPLOT = "matplotlib.pyplot"


class _DeferredPyplot(types.ModuleType):
    """A module whose attributes are those of the real ``matplotlib.pyplot``, imported
    on first use."""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        real = sys.modules.get(PYPLOT)
        if real is None or real is self:
            sys.modules.pop(PYPLOT, None)
            real = importlib.import_module(PYPLOT)
        return getattr(real, name)


def import_toppra() -> types.ModuleType:
    """``import toppra``, with ``matplotlib.pyplot`` deferred as described above."""
    if "toppra" in sys.modules or PYPLOT in sys.modules:
        return importlib.import_module("toppra")
    stand_in = _DeferredPyplot(PYPLOT)
    stand_in.__spec__ = None
    sys.modules[PYPLOT] = stand_in
    try:
        return importlib.import_module("toppra")
    finally:
        if sys.modules.get(PYPLOT) is stand_in:
            del sys.modules[PYPLOT]


import_toppra()
