"""Compiled kernels: C code of the small SX functions, built once and kept on disk.

The kernels and their derivatives (:mod:`planner.collocation.nlp.kernels`,
:func:`planner.collocation.nlp.blocks.local_derivatives`) do not depend on the mesh, so one
shared library per model, scheme and kernel serves every NLP. The first time an NLP
needs a kernel, CasADi generates its C source and the C compiler (``$CC``, default
``gcc``) builds it into the cache folder (``$PLANNER_CACHE_DIR``, default
``$XDG_CACHE_HOME/planner`` or ``~/.cache/planner``); later processes load the library
directly, with the nonzero patterns of the derivatives stored in it
(:func:`pattern_function`: no SX kernel is derived to learn them). Only the kernels an
NLP uses are compiled (a minimum-time plan never compiles the effort objective's
kernel, the largest of all), and the missing ones are compiled at
the same time, one compiler process per kernel, as many at once as the machine has
cores. A kernel whose C code is long (:data:`QUICK_SOURCE`) is first compiled without
optimisation (``-O0``, about six times faster to compile, its derivatives two to three
times slower to evaluate), which the plan uses at once; the optimised library is then
compiled by a detached compiler process that replaces the quick one in the cache when it
is done, for the plans after it (at most :data:`OPTIMISE_SLOTS` of them at once per
process, the others queued; each reaped as soon as it ends; those still queued when the
process exits are handed to one detached process that compiles them in turn, so the
exit never waits). A library's file name is a hash of everything its code
depends on: the model's numbers, the scheme, the kernel, the source of the modules that
write the kernels, CasADi's version and the compiler flags. When no compiler works, or with
``PLANNER_NO_COMPILE=1``, the NLP evaluates the same functions in CasADi's virtual
machine instead (slower, same numbers).
"""

from __future__ import annotations

import atexit
import contextlib
import dataclasses
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import threading
from collections import deque
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from planner import caches, dynamics
from planner import model as model_module
from planner.collocation.nlp import blocks, kernels, scaling
from planner.collocation.nlp.blocks import LocalDerivatives, local_derivatives
from planner.collocation.nlp.kernels import NAMES, build_kernels
from planner.collocation.schemes import base, hermite_simpson, trapezoidal
from planner.model import RobotModel

FLAGS = ("-O1", "-fPIC", "-shared")
QUICK_FLAGS = ("-O0", "-fPIC", "-shared")
# C code longer than this [bytes] is compiled at -O0 first and at -O1 in the background.
# Measured on the Panda's Hermite–Simpson kernels (2 cores, loaded): the point kernel's
# 672 kB take gcc 1.7 s at -O0 and 10.2 s at -O1, its Hessian 34 against 9.6 us per
# point; the interior kernel's 854 kB 1.7 against 11.6 s and 39 against 20 us.
QUICK_SOURCE = 300_000
_FORMAT = "4"  # raise when the layout of the generated library changes
_SOURCES = (dynamics, model_module, blocks, kernels, base, trapezoidal, hermite_simpson, scaling)


# Called with a sentence when a compilation starts and with '' when it ends (a progress
# display registers itself here; the first plan on a new model compiles for seconds).
COMPILE_LISTENERS: list = []


def _tell(text: str) -> None:
    for listener in list(COMPILE_LISTENERS):
        listener(text)


def cache_dir() -> Path:
    """The folder of the compiled libraries."""
    env = os.environ.get("PLANNER_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "planner"


def enabled() -> bool:
    return os.environ.get("PLANNER_NO_COMPILE", "") not in ("1", "true", "yes")


def _digest(model: RobotModel, scheme: str) -> str:
    # (what is drawn and noted changes no kernel; the visuals name files by their path)
    bare = dataclasses.replace(model, source="", file_hash="", visuals=(), notes=())
    parts = [_FORMAT, " ".join(FLAGS), ca.__version__, repr(bare), scheme]
    parts += [Path(m.__file__).read_text(encoding="utf-8") for m in _SOURCES]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:20]


def _target(model: RobotModel, scheme: str, name: str) -> Path:
    return cache_dir() / f"plc_{_digest(model, scheme)}_{name}.so"


@caches.memoize("collocation.library", 32)
def library(model: RobotModel, scheme: str, names: tuple[str, ...] = NAMES
            ) -> tuple[Path | None, str]:
    """The shared libraries of the kernels ``names`` of ``model`` and ``scheme``
    (compiled now where missing, all at once), and a note on what was done: the path of
    the first one, or (None, note) when compiling is off or fails."""
    if not enabled():
        return None, "kernels evaluated by CasADi's virtual machine (compiling is off)"
    targets = {name: _target(model, scheme, name) for name in names}
    missing = {name: t for name, t in targets.items() if _built(t) is None}
    if not missing:
        first = _built(targets[names[0]])
        return first, f"kernels loaded from the kernel cache ({first.name} and others)"
    _tell(f"compiling the kernels of {model.name} ({scheme}), once per model")
    try:
        _compile(model, scheme, missing)
    except (OSError, subprocess.SubprocessError) as exc:
        why = exc if isinstance(exc, OSError) else "the C compiler failed or timed out"
        return None, f"kernels evaluated by CasADi's virtual machine (compiling failed: {why})"
    finally:
        _tell("")
    first = _built(targets[names[0]])
    if first is None:  # removed meanwhile (another process clearing the cache)
        return None, "kernels evaluated by CasADi's virtual machine (the library vanished)"
    return first, (f"kernels compiled into the kernel cache ({len(missing)} of "
                   f"{len(names)}, as {first.name} and others)")


def quick_path(target: Path) -> Path:
    """Where the unoptimised library of ``target`` lives until the optimised one is
    built."""
    return target.with_name(target.name.removesuffix(".so") + ".quick.so")


def _built(target: Path) -> Path | None:
    """The library of ``target`` on disk: the optimised one, else the quick one, else
    None."""
    if target.exists():
        return target
    quick = quick_path(target)
    return quick if quick.exists() else None


def _compile(model: RobotModel, scheme: str, targets: dict[str, Path]) -> None:
    """Compile the kernels named in ``targets`` (name -> library), each into its own."""
    ker = build_kernels(model, scheme)
    _compile_many([([getattr(ker, name)], target) for name, target in targets.items()])


def _compile_functions(functions: list[ca.Function], target: Path) -> None:
    """Compile ``functions`` with their derivatives into the library ``target``."""
    _compile_many([(functions, target)])


def _source(functions: list[ca.Function]) -> str:
    """The C code of ``functions``, their derivatives and the nonzero patterns of these
    (:func:`pattern_function`)."""
    cg = ca.CodeGenerator("plc_kernels.c", {"with_header": False})
    for f in functions:
        der = local_derivatives(f)
        for g in (f, der.jac, der.hess, pattern_function(f.name(), der)):
            cg.add(g)
    return cg.dump()


def pattern_function(name: str, der: LocalDerivatives) -> ca.Function:
    """``() -> (jac_rows, jac_cols, hess_rows, hess_cols)`` of the kernel ``name``: the
    local nonzero patterns of its derivatives as constants, compiled into its library so
    that a process loading it need not derive the SX kernel again to learn them (for a
    clearance kernel that derivation is most of the NLP's build)."""
    parts = (der.jac_rows, der.jac_cols, der.hess_rows, der.hess_cols)
    return ca.Function(f"{name}_pattern", [],
                       [ca.DM(np.asarray(v, float).reshape(-1, 1)) for v in parts],
                       [], ["jac_rows", "jac_cols", "hess_rows", "hess_cols"])


def _stored_pattern(name: str, path: Path) -> tuple[np.ndarray, ...] | None:
    """The four nonzero patterns of kernel ``name`` stored in the library ``path``
    (:func:`pattern_function`), or None when it holds none."""
    try:
        stored = ca.external(f"{name}_pattern", str(path))
    except RuntimeError:
        return None
    return tuple(np.asarray(v, float).ravel().round().astype(int) for v in stored.call([]))


def _compile_many(jobs: list[tuple[list[ca.Function], Path]]) -> None:
    """Compile each ``(functions, target)`` into its library, the compiler run for
    several at once (at most one per core; the longest sources first)."""
    compiler = os.environ.get("CC", "gcc")
    if shutil.which(compiler) is None:
        raise OSError(f"no C compiler {compiler!r}")
    folder = jobs[0][1].parent
    folder.mkdir(parents=True, exist_ok=True)
    later = []  # (source, target) of the quick ones, optimised after
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        work = []
        for k, (functions, target) in enumerate(jobs):
            src = Path(tmp) / f"plc_kernels_{k}.c"
            src.write_text(_source(functions), encoding="utf-8")
            size = src.stat().st_size
            quick = size > QUICK_SOURCE
            out = quick_path(target) if quick else target
            work.append((size, src, Path(tmp) / out.name, out, QUICK_FLAGS if quick else FLAGS))
            if quick:
                later.append((src, target))
        work.sort(key=lambda item: -item[0])
        slots = max(1, os.cpu_count() or 1)
        running: list[tuple[subprocess.Popen, Path, Path]] = []
        try:
            for _, src, lib, target, flags in work:
                while len(running) >= slots:
                    _finish(running.pop(0))
                running.append((subprocess.Popen(
                    [compiler, *flags, str(src), "-o", str(lib)], stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE), lib, target))
            while running:
                _finish(running.pop(0))
        finally:
            for proc, _, _ in running:  # a failure or a signal: stop the others
                proc.kill()
                proc.wait()
        for src, target in later:
            _optimise_later(compiler, src, target)


# The detached optimising compilers: at most OPTIMISE_SLOTS run at once (each takes a
# core for seconds, beside the plan that started it); the others wait in turn.
OPTIMISE_SLOTS = 1
_OPTIMISE = ('out=$1; part=$2; quick=$3; src=$4; shift 4; '
             '"$@" && mv -f "$part" "$out" && rm -f "$quick"; rm -f "$src" "$part"')
_RUNNING: dict[int, Path] = {}  # process id -> its copy of the source (gone when done)
_WAITING: deque[tuple[list[str], Path]] = deque()  # (arguments, source copy), in turn
_LOCK = threading.Lock()


def _optimise_later(compiler: str, source: Path, target: Path) -> None:
    """Have a detached compiler process build the optimised library ``target`` from a
    copy of ``source`` and then replace the quick one (atomically, as :func:`_finish`; a
    process that loaded the quick one keeps it): started now if fewer than
    :data:`OPTIMISE_SLOTS` run, else when one ends. It outlives this process if need
    be, and signals to the planner's process group do not reach it; on any failure it
    leaves the quick library, which later processes keep using."""
    folder = target.parent
    fd, name = tempfile.mkstemp(prefix=f".{target.stem}-", suffix=".c", dir=folder)
    os.close(fd)
    src = Path(name)
    shutil.copyfile(source, src)
    lib = src.with_suffix(".so.part")
    args = ["sh", "-c", _OPTIMISE, "sh", str(target), str(lib), str(quick_path(target)),
            str(src), compiler, *FLAGS, str(src), "-o", str(lib)]
    with _LOCK:
        _WAITING.append((args, src))
    _start_waiting()


def optimising() -> int:
    """How many detached optimising compilers of this process run now (ended ones are
    reaped as they end)."""
    with _LOCK:
        return len(_RUNNING)


def _start_waiting() -> None:
    """Start waiting compilers while fewer than OPTIMISE_SLOTS run; each gets a daemon
    thread that reaps it as soon as it ends (no zombie is left) and starts the next."""
    with _LOCK:
        while _WAITING and len(_RUNNING) < OPTIMISE_SLOTS:
            args, src = _WAITING.popleft()
            try:
                pid = _spawn_detached(args)
            except OSError:
                with contextlib.suppress(OSError):
                    src.unlink()  # the quick library stays in use
                continue
            _RUNNING[pid] = src
            threading.Thread(target=_reap, args=(pid,), daemon=True,
                             name=f"planner-optimise-{pid}").start()


def _spawn_detached(args: list[str]) -> int:
    """Start ``args`` in a session of its own with no terminal input or output; its
    process id. (Not a ``subprocess.Popen``: nothing waits for it at this process's
    exit, and :func:`_reap` collects its status.)"""
    devnull = os.devnull
    actions = [(os.POSIX_SPAWN_OPEN, 0, devnull, os.O_RDONLY, 0),
               (os.POSIX_SPAWN_OPEN, 1, devnull, os.O_WRONLY, 0),
               (os.POSIX_SPAWN_OPEN, 2, devnull, os.O_WRONLY, 0)]
    try:
        return os.posix_spawnp(args[0], args, os.environ, file_actions=actions, setsid=True)
    except NotImplementedError:  # no setsid in this C library: a process group of its own
        return os.posix_spawnp(args[0], args, os.environ, file_actions=actions, setpgroup=0)


def _reap(pid: int) -> None:
    with contextlib.suppress(ChildProcessError):
        os.waitpid(pid, 0)
    with _LOCK:
        _RUNNING.pop(pid, None)
    _start_waiting()


def _forget_parents() -> None:
    """In a forked child: the parent's compilers, running or queued, are the parent's
    (and the lock, if a thread of the parent held it at the fork, is free again: the
    way the standard library renews its own locks in a child)."""
    if hasattr(_LOCK, "_at_fork_reinit"):
        _LOCK._at_fork_reinit()
    _RUNNING.clear()
    _WAITING.clear()


os.register_at_fork(after_in_child=_forget_parents)


@atexit.register
def _hand_over_waiting() -> None:
    """At exit, without waiting: the compilers still queued go to one detached process
    that runs them in turn once those running now are done (their source copies gone)."""
    with _LOCK:
        if not _WAITING:
            return
        running = [str(src) for src in _RUNNING.values()]
        jobs = list(_WAITING)
        _WAITING.clear()
    waits = "".join(f"while [ -e {shlex.quote(f)} ]; do sleep 1; done; " for f in running)
    chain = waits + "; ".join(shlex.join(args) for args, _ in jobs)
    with contextlib.suppress(OSError):
        _spawn_detached(["sh", "-c", chain])


def _finish(job: tuple[subprocess.Popen, Path, Path]) -> None:
    """Wait for one compiler run and move its library into place (atomically: a
    concurrent process sees all or nothing)."""
    proc, lib, target = job
    try:
        _, err = proc.communicate(timeout=COMPILE_TIMEOUT)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise
    if proc.returncode != 0:
        raise subprocess.CalledProcessError(proc.returncode, proc.args, stderr=err)
    os.replace(lib, target)


COMPILE_TIMEOUT = 300  # [s] for one compiler run


# (model, scheme, kernel name) or (model, scheme, obstacle kind, 'point' or 'interval')
# -> the kernel loaded from its library with its derivatives: about 7 kernels and 2 per
# clearance kind for each model and scheme, room for those of every NLP kept by
# collocation.nlp.
_LOADED = caches.cache("collocation.loaded", 256)


def compiled_kernel(model: RobotModel, scheme: str, name: str
                    ) -> tuple[ca.Function, LocalDerivatives] | None:
    """The compiled kernel ``name`` with its derivatives (same signatures and nonzero
    patterns as the SX ones), or None when there is no library."""
    path, _ = library(model, scheme, (name,))
    if path is None:
        return None
    return _loaded((model, scheme, name), path,
                   lambda: getattr(build_kernels(model, scheme), name))


def _loaded(key: tuple, path: Path, make: Callable[[], ca.Function], name: str | None = None
            ) -> tuple[ca.Function, LocalDerivatives] | None:
    """The kernel ``make()`` and its derivatives from the library ``path`` (loaded once
    per ``key``; same signatures and nonzero patterns as the SX ones), or None when the
    library lacks them. With the kernel's ``name`` given, the SX kernel is not made when
    the library holds its patterns (:func:`pattern_function`)."""
    found = _LOADED.get(key)
    if found is None:
        name = name or make().name()
        pattern = _stored_pattern(name, path)
        if pattern is None:  # a library without them: derive the SX kernel
            der = local_derivatives(make())
            pattern = (der.jac_rows, der.jac_cols, der.hess_rows, der.hess_cols)
        try:
            ext = [ca.external(g, str(path)) for g in (name, f"{name}_jac", f"{name}_hess")]
        except RuntimeError:
            return None  # not kept: the next call tries the library again
        found = (ext[0], LocalDerivatives(ext[1], pattern[0], pattern[1], ext[2], pattern[2],
                                          pattern[3]))
        _LOADED.put(key, found)
    return found


# Clearance kernels whose C code (with their derivatives) is longer than this are
# evaluated by CasADi's virtual machine instead: a box's is about 10 MB and takes gcc
# 1 minute at -O0 and 4 at -O1 on this project's 2-core machines, where a sphere's
# takes seconds (the box's Hessian holds the smooth minimum over 28 candidate pairs).
CLEARANCE_SOURCE_LIMIT = 4_000_000  # [bytes]


def _source_size(functions: list[ca.Function]) -> int:
    """Length of the C code of ``functions`` and their derivatives."""
    return len(_source(functions))


# What the clearance kernels are written from, besides _SOURCES.
_CLEARANCE_SOURCES = ("planner.collocation.nlp.clearance", "planner.geometry.distance",
                      "planner.geometry.clearance", "planner.geometry.bound",
                      "planner.geometry.skeleton", "planner.geometry.model_shapes",
                      "planner.geometry.shapes")


@caches.memoize("collocation.clearance_library", 32)
def clearance_library(model: RobotModel, scheme: str, kind: str) -> Path | None:
    """The shared library of the clearance kernels of one obstacle kind (or the self
    pairs) for ``model`` and ``scheme``, compiled now if missing (a few seconds, once
    per model and kind); None when compiling is off or fails (the NLP then evaluates
    the SX kernels)."""
    import importlib

    from planner.collocation.nlp.clearance import clearance_kernels

    if not enabled():
        return None
    sources = [Path(importlib.import_module(m).__file__).read_text(encoding="utf-8")
               for m in _CLEARANCE_SOURCES]
    digest = hashlib.sha256("\n".join([_digest(model, scheme), kind, *sources]).encode()
                            ).hexdigest()[:20]
    target = cache_dir() / f"plc_clear_{kind}_{digest}.so"
    too_long = target.with_suffix(".vm")  # marks a library not worth compiling
    if _built(target) is not None:
        return _built(target)
    if too_long.exists():
        return None
    functions = list(clearance_kernels(model, scheme, kind))
    if _source_size(functions) > CLEARANCE_SOURCE_LIMIT:
        with contextlib.suppress(OSError):
            too_long.parent.mkdir(parents=True, exist_ok=True)
            too_long.write_text("evaluated by CasADi's virtual machine: C code too long\n")
        return None
    _tell(f"compiling the {kind} clearance kernels of {model.name} ({scheme}), once per model")
    try:
        _compile_functions(functions, target)
    except (OSError, subprocess.SubprocessError):
        return None
    finally:
        _tell("")
    return _built(target)


def compiled_clearance(model: RobotModel, scheme: str, kind: str, which: str
                       ) -> tuple[ca.Function, LocalDerivatives] | None:
    """The compiled 'point' or 'interval' clearance kernel of ``kind`` with its
    derivatives (same signatures and nonzero patterns as the SX ones), or None."""
    from planner.collocation.nlp.clearance import clearance_kernel_name, clearance_kernels

    path = clearance_library(model, scheme, kind)
    if path is None:
        return None
    which_of = {"point": 0, "interval": 1}[which]
    return _loaded((model, scheme, kind, which), path,
                   lambda: clearance_kernels(model, scheme, kind)[which_of],
                   clearance_kernel_name(kind, which))


# What every constraint's row kernel is written from, besides _SOURCES and its own module.
_CONSTRAINT_SOURCES = ("planner.collocation.nlp.constraints", "planner.constraints.base")


@caches.memoize("collocation.constraint_library", 64)
def constraint_library(model: RobotModel, scheme: str, constraint) -> Path | None:
    """The shared library of the row kernel of ``constraint`` (one of the planner's own,
    :mod:`planner.constraints`) for ``model`` and ``scheme``, compiled now if missing;
    None when compiling is off or fails, or for a constraint defined elsewhere (a
    script's own: its rows may hold numbers its source does not show, so it keeps the
    SX kernel)."""
    import importlib

    from planner.collocation.nlp.constraints import constraint_kernel

    module = type(constraint).__module__
    if not enabled() or not module.startswith("planner.constraints."):
        return None
    sources = [Path(importlib.import_module(m).__file__).read_text(encoding="utf-8")
               for m in (*_CONSTRAINT_SOURCES, module)]
    digest = hashlib.sha256("\n".join([_digest(model, scheme), constraint.name, *sources])
                            .encode()).hexdigest()[:20]
    target = cache_dir() / f"plc_con_{constraint.name}_{digest}.so"
    if _built(target) is not None:
        return _built(target)
    function = constraint_kernel(model, scheme, constraint).function
    _tell(f"compiling the {constraint.name} kernel of {model.name} ({scheme}), once per model")
    try:
        _compile_functions([function], target)
    except (OSError, subprocess.SubprocessError):
        return None
    finally:
        _tell("")
    return _built(target)


def compiled_constraint(model: RobotModel, scheme: str, constraint
                        ) -> tuple[ca.Function, LocalDerivatives] | None:
    """The compiled row kernel of ``constraint`` with its derivatives (same signatures
    and nonzero patterns as the SX one), or None (:func:`constraint_library`)."""
    from planner.collocation.nlp.constraints import constraint_kernel

    path = constraint_library(model, scheme, constraint)
    if path is None:
        return None
    return _loaded((model, scheme, "constraint", constraint.name), path,
                   lambda: constraint_kernel(model, scheme, constraint).function)
