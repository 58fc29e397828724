"""Every process-wide cache of the planner, in one place.

Building CasADi functions, NLPs, IPOPT solvers and compiled kernels is slow; the
package keeps what it built for the next solve in named, bounded caches that all live
here. Each cache is least-recently-used with a fixed number of entries (the oldest goes
when a new one would pass the bound), so a long-running process (a sweep, a notebook)
does not grow without end.

- :func:`cache` gives (creating on first use) the cache of a name with its bound.
- :func:`memoize` turns a function of hashable arguments into a cached one (like
  :func:`functools.lru_cache`, but registered here).
- :func:`clear` empties every cache (or the named ones): the next solve builds anew.
- :func:`info` says what each holds: ``{name: (entries, bound)}``.

The caches (name: key -> value, bound); a model is a
:class:`~planner.model.RobotModel`, a scheme its name:

- ``collocation.nlp``: (:class:`~planner.collocation.nlp.Structure`, the clearance rows
  screened out) -> built NLP (with its IPOPT solvers), and (``"laid out"``, structure)
  -> its blocks over its layout, not assembled (:class:`~planner.collocation.nlp.
  transcription.LaidOut`, what its NLPs are assembled from), 32.
- ``collocation.fatrop_nlp``: :class:`~planner.collocation.stage.StageStructure` ->
  built stage-form NLP (with its FATROP solver), 8.
- ``collocation.kernels``: (model, scheme) -> the per-point CasADi kernels, 16.
- ``collocation.derivatives``: kernel function -> its local Jacobian and Hessian, 256.
- ``collocation.library``: (model, scheme) -> (the compiled kernel library on disk or
  None, a note), 32.
- ``collocation.clearance_library``: (model, scheme, obstacle kind) -> the compiled
  clearance library on disk or None, 32.
- ``collocation.constraint_library``: (model, scheme, constraint) -> the compiled
  library of the constraint's row kernel on disk or None, 64.
- ``collocation.loaded``: (model, scheme, kernel name), (model, scheme, obstacle kind,
  'point' or 'interval') or (model, scheme, 'constraint', its name) -> the kernel
  loaded from its library with its derivatives, 256.
- ``collocation.clearance_kernels``: (model, scheme, obstacle kind) -> the point and
  interval clearance kernels, 32.
- ``collocation.ik``: (model, with axis) -> the inverse-kinematics solver, 16.
- ``collocation.solutions``: (structure, digest of the problem's bounds and parameters)
  -> the end of its last successful plan
  (:class:`~planner.collocation.method.Remembered`: the start of a re-solve), 8.
- ``collocation.constraint_kernels``: (model, scheme, constraint) -> the
  :class:`~planner.collocation.nlp.constraints.ConstraintKernel` of a constraint of
  :mod:`planner.constraints` (the constraint object by identity, kept alive), 64.
- ``constraints.tool_velocity``: model -> the tool origin's velocity function, 16.
- ``constraints.approach_axis``: model -> the tool's approach-axis function, 16.
- ``geometry.clearances``: (model, obstacles) -> the
  :class:`~planner.geometry.clearance.Clearances` of a problem, 16.
- ``geometry.link_geometry``: model -> its
  :class:`~planner.geometry.clearance.LinkGeometry`, 16.
- ``geometry.capsule_sphere_distance``, ``geometry.capsule_capsule_distance``,
  ``geometry.capsule_box_distance``, ``geometry.capsule_halfspace_distance``:
  the arguments as called, (smoothing [m],) or () for the default -> the signed-distance
  function, 16 each.
- ``io.model_files``: (the path as given, sha256 of the file's bytes) -> the
  :class:`~planner.model.RobotModel` read from a YAML model file, 16.
- ``io.robots``: model -> its :class:`~planner.robot.Robot`, its mass matrix checked, 16.
- ``jerk.effort_rate``: model -> its effort-rate function, 16.
- ``retime.path_torque``: model -> its path-effort coefficient function, 16.
- ``urdf.mesh_capsules``: (mesh file path, its sha256, scale) -> the capsule fitted to
  its vertices and their count, 64.
- ``viz.mesh_parts``: (mesh file path, its sha256, scale) -> its triangles per colour,
  32.
- ``report.charmap``: (font file path,) -> the code points it draws, 64.
- ``sweeps.model_files``: (sha256 of a model text, scenario path, model reference) ->
  the ``robot`` entry a worker gives the scenario reader, 64.

Keys are the objects themselves (frozen dataclasses hashed by their content, or objects
hashed by identity, as a casadi.Function, and kept alive by the cache while they are in
it), never ``id()`` numbers that a later object may reuse. ``tests/test_caches.py``
holds this list to what is registered and finds caches made outside this module.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

_MISSING = object()


class BoundedCache:
    """A named least-recently-used mapping with at most ``bound`` entries."""

    def __init__(self, name: str, bound: int) -> None:
        if bound < 1:
            raise ValueError(f"cache {name!r}: the bound must be at least 1, got {bound}")
        self.name = name
        self.bound = bound
        self._data: OrderedDict[Hashable, Any] = OrderedDict()

    def get(self, key: Hashable, default: Any = None) -> Any:
        value = self._data.get(key, _MISSING)
        if value is _MISSING:
            return default
        self._data.move_to_end(key)
        return value

    def put(self, key: Hashable, value: Any) -> None:
        self._data[key] = value
        self._data.move_to_end(key)
        while len(self._data) > self.bound:
            self._data.popitem(last=False)

    def get_or_make(self, key: Hashable, make: Callable[[], Any]) -> Any:
        """The value of ``key``, made by ``make()`` and kept when it is missing."""
        value = self.get(key, _MISSING)
        if value is _MISSING:
            value = make()
            self.put(key, value)
        return value

    def clear(self) -> None:
        self._data.clear()

    def keys(self) -> list[Hashable]:
        """The keys held, least recently used first."""
        return list(self._data)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._data

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"BoundedCache({self.name!r}, {len(self)}/{self.bound})"


_CACHES: dict[str, BoundedCache] = {}


def cache(name: str, bound: int) -> BoundedCache:
    """The process-wide cache called ``name`` (made on first use with ``bound``)."""
    found = _CACHES.get(name)
    if found is None:
        found = _CACHES[name] = BoundedCache(name, bound)
    return found


_KEYWORDS = object()  # separates the positional from the keyword arguments in a key


def memoize(name: str, bound: int) -> Callable[[Callable], Callable]:
    """Decorator: cache a function's results by its (hashable) arguments in the cache
    ``name``. As with :func:`functools.lru_cache`, the key is the arguments as given:
    ``f(1)`` and ``f(x=1)`` are two entries (of the same value)."""

    def wrap(func: Callable) -> Callable:
        store = cache(name, bound)

        @functools.wraps(func)
        def cached(*args: Hashable, **kwargs: Hashable) -> Any:
            key = (*args, _KEYWORDS, *kwargs.items()) if kwargs else args
            return store.get_or_make(key, lambda: func(*args, **kwargs))

        cached.cache = store  # type: ignore[attr-defined]
        return cached

    return wrap


def clear(*names: str) -> None:
    """Empty the named caches, or every cache when no name is given."""
    for name, store in _CACHES.items():
        if not names or name in names:
            store.clear()


def info() -> dict[str, tuple[int, int]]:
    """``{name: (entries, bound)}`` of every cache made so far."""
    return {name: (len(c), c.bound) for name, c in sorted(_CACHES.items())}


__all__ = ["BoundedCache", "cache", "clear", "info", "memoize"]
