"""One thread for the dense linear algebra inside IPOPT's linear solver.

IPOPT factorises its KKT systems with MUMPS, which calls the OpenBLAS that CasADi ships
(``libcasadi-tp-openblas``). OpenBLAS starts one thread per core by default. The dense
blocks of the planner's KKT systems are small (a few joints' states per collocation
point), so the threads mostly wait for each other, and on a busy machine each wait
lasts a scheduling slice. Measured on a 12-joint chain (Hermite–Simpson, 50 intervals,
2 cores): its first 25 IPOPT iterations at load 10 took 25.6 s wall and 3.6 s CPU with
the default, 10.0 s and 1.8 s with one thread; its whole plan (804 iterations) 221
against 143 s CPU (``benchmarks/RESULTS.md``, "BLAS threads inside IPOPT").

:func:`limit_blas_threads` sets that OpenBLAS to one thread before a solver is made,
unless the user chose a number in ``OPENBLAS_NUM_THREADS`` (then OpenBLAS has read it and
it is left alone). Only CasADi's copy is touched: numpy's own BLAS keeps its threads.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

_LIBRARY = "libcasadi-tp-openblas.so.0"  # CasADi's bundled OpenBLAS (Linux wheels)


def limit_blas_threads() -> bool:
    """Set CasADi's OpenBLAS to one thread (idempotent, cheap); False when the user set
    ``OPENBLAS_NUM_THREADS`` or there is no such library (another platform, a CasADi
    built against a system BLAS), True when it was set."""
    if os.environ.get("OPENBLAS_NUM_THREADS"):
        return False
    import casadi

    path = Path(casadi.__file__).with_name(_LIBRARY)
    if not path.exists():
        return False
    try:
        lib = ctypes.CDLL(str(path))  # the loaded copy when IPOPT has already loaded it
        lib.openblas_set_num_threads(ctypes.c_int(1))
    except (OSError, AttributeError):
        return False
    return True
