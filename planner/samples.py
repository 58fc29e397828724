"""A trajectory at given times: the value every method, check and export passes around."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Samples:
    """A trajectory at given times.

    Attributes:
        t: times [s], shape (N,).
        q, qd, qdd: positions, velocities, accelerations, shape (N, n) [SI].
        tau: efforts rnea(q, qd, qdd), shape (N, n) [N m or N].
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
