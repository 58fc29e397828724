"""A process that ends leaves its objects to the operating system.

When Python exits it clears every module and runs its cyclic garbage collector over
what is left, destroying object by object the CasADi functions, built NLPs and IPOPT
solvers a plan made and the modules of numpy, scipy and CasADi: after a plan of the
reference problem, 0.2 to 0.5 s (wall, on a shared 2-core machine) in a command whose
plan takes about as long, all of it after the files are written.
:func:`skip_collection_at_exit` has the exit freeze the collector's objects first
(:func:`gc.freeze`), so that the collections of the interpreter's shutdown pass over
them; their memory goes back with the process.

Everything else of a normal exit still happens: ``atexit`` handlers (registered before
or after) run, ``sys.stdout`` and ``sys.stderr`` are flushed, and objects that lose
their last reference when the modules are cleared are still deleted. What is skipped is
the deletion of objects in reference cycles, which never did the planner's work: its
files are written and closed before a command returns.
"""

from __future__ import annotations

import atexit
import gc

_REGISTERED: list[bool] = []


def _freeze() -> None:
    gc.freeze()


def skip_collection_at_exit() -> None:
    """Have this process freeze the garbage collector's objects when it exits (once per
    process, however often it is called)."""
    if not _REGISTERED:
        _REGISTERED.append(True)
        # (its place among the atexit handlers does not matter: it stops none of them,
        # and what they make afterwards is collected as usual)
        atexit.register(_freeze)


__all__ = ["skip_collection_at_exit"]
