"""Import toppra without paying for matplotlib.pyplot.

toppra's algorithm and parametrizer modules import ``matplotlib.pyplot`` at their top for
their optional plotting methods; importing pyplot costs about half a second, more than
the retiming itself. While toppra is imported, ``matplotlib.pyplot`` (and ``matplotlib``,
when not imported yet) is a stand-in module that imports the real one on its first
attribute access (only toppra's plotting methods touch it); afterwards the stand-ins are
removed, so any other import of matplotlib gets the real modules. scipy's interpolation,
which toppra imports, comes first without numpy's test tools (:mod:`planner._scipy`).
"""

from __future__ import annotations

import importlib
import sys
import types

from planner._scipy import import_scipy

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


class _DeferredMatplotlib(types.ModuleType):
    """``matplotlib`` while toppra is imported: its ``pyplot`` is the stand-in, any other
    attribute comes from the real package (imported then)."""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        real = sys.modules.get("matplotlib")
        if real is None or real is self:
            sys.modules.pop("matplotlib", None)
            real = importlib.import_module("matplotlib")
        return getattr(real, name)


def import_toppra() -> types.ModuleType:
    """``import toppra``, with ``matplotlib.pyplot`` deferred as described above (and
    ``matplotlib`` itself when it is not imported yet)."""
    if "toppra" in sys.modules or PYPLOT in sys.modules:
        return importlib.import_module("toppra")
    import_scipy(("scipy.interpolate",))  # toppra's first import, without numpy's test tools
    stand_ins = {PYPLOT: _DeferredPyplot(PYPLOT)}
    if "matplotlib" not in sys.modules:
        stand_ins["matplotlib"] = _DeferredMatplotlib("matplotlib")
        stand_ins["matplotlib"].pyplot = stand_ins[PYPLOT]
    for name, module in stand_ins.items():
        module.__spec__ = None
        sys.modules[name] = module
    try:
        return importlib.import_module("toppra")
    finally:
        for name, module in stand_ins.items():
            if sys.modules.get(name) is module:
                del sys.modules[name]


import_toppra()
