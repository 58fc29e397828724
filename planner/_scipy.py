"""Import the parts of scipy a plan uses, without numpy's test and Fortran-wrapper tools.

scipy's array-API layer (imported by ``scipy.interpolate`` and ``scipy.integrate``)
copies every public attribute of numpy, which imports numpy's lazily loaded
``numpy.testing`` and ``numpy.f2py`` (with ``importlib.metadata``, ``json``,
``charset_normalizer``...): about a fifth of the scipy import, for modules no plan uses.
:func:`import_scipy` imports scipy's parts with those two as stand-ins that import the
real module on their first attribute access; afterwards the stand-ins are removed from
``sys.modules`` and from numpy, so ``import numpy.testing`` or ``numpy.f2py`` later gets
the real modules (only scipy's copy of the namespace keeps a forwarding stand-in).
"""

from __future__ import annotations

import importlib
import sys
import types

PARTS = ("scipy.interpolate", "scipy.integrate")
DEFERRED = ("numpy.testing", "numpy.f2py")


class _Deferred(types.ModuleType):
    """A module whose attributes are those of the real one, imported on first use."""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        real = sys.modules.get(self.__name__)
        if real is None or real is self:
            sys.modules.pop(self.__name__, None)
            real = importlib.import_module(self.__name__)
        return getattr(real, name)


def import_scipy(parts: tuple[str, ...] = PARTS) -> None:
    """Import ``parts`` of scipy as described above (a plain import when scipy's
    array-API layer is imported already)."""
    if "scipy._lib._array_api" in sys.modules:
        for name in parts:
            importlib.import_module(name)
        return
    import numpy

    stand_ins = {}
    for name in DEFERRED:
        attr = name.rsplit(".", 1)[1]
        if name not in sys.modules and attr not in numpy.__dict__:
            module = _Deferred(name)
            module.__spec__ = None
            stand_ins[name] = module
            sys.modules[name] = module
            setattr(numpy, attr, module)  # numpy's own __getattr__ would import it
    try:
        for name in parts:
            importlib.import_module(name)
    finally:
        for name, module in stand_ins.items():
            attr = name.rsplit(".", 1)[1]
            if sys.modules.get(name) is module:
                del sys.modules[name]
            if numpy.__dict__.get(attr) is module:
                delattr(numpy, attr)


__all__ = ["import_scipy"]
