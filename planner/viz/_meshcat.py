"""Import meshcat's scene modules without its live viewer.

``import meshcat`` runs the package's ``__init__``, which imports its live viewer
(``meshcat.visualizer``: IPython, tornado, zmq), about half a second, more than writing
the offline page itself. The page needs only ``meshcat.commands``, ``meshcat.geometry``,
``meshcat.path``, ``meshcat.transformations`` and the viewer's JavaScript file. While
``planner.viz`` imports its modules (:func:`scene_modules`), ``meshcat`` is a bare package
module (found where the installed package is, its ``__init__`` not run); afterwards it is
removed from ``sys.modules``, so a later ``import meshcat`` (a live viewer in a notebook)
runs the real ``__init__``, which finds the same submodules already imported.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import os
import sys
from pathlib import Path

PARTS = ("meshcat.transformations", "meshcat.geometry", "meshcat.path", "meshcat.commands")


@contextlib.contextmanager
def scene_modules():
    """Import :data:`PARTS`; inside the block, ``import meshcat.geometry`` and the like
    find them without running meshcat's ``__init__`` (when meshcat was not imported
    before)."""
    if "meshcat" in sys.modules:
        for name in PARTS:
            importlib.import_module(name)
        yield
        return
    spec = importlib.util.find_spec("meshcat")
    if spec is None or spec.submodule_search_locations is None:
        raise ModuleNotFoundError("No module named 'meshcat'", name="meshcat")
    bare = importlib.util.module_from_spec(spec)  # the package, its __init__ not run
    sys.modules["meshcat"] = bare
    try:
        for name in PARTS:
            importlib.import_module(name)
        yield
    finally:
        if sys.modules.get("meshcat") is bare:
            del sys.modules["meshcat"]


def viewer_assets() -> Path:
    """The folder of meshcat's viewer files (``meshcat.viewer_assets_path()``), found
    without importing meshcat."""
    module = sys.modules.get("meshcat")
    if module is not None and hasattr(module, "viewer_assets_path"):
        return Path(module.viewer_assets_path())
    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("No module named 'meshcat'", name="meshcat")
    return Path(os.path.abspath(os.path.join(list(spec.submodule_search_locations)[0],
                                             "viewer")))
