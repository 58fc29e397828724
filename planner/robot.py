"""The Robot: a model with its casadi.Functions, and a numpy interface to them."""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner.dynamics import DynamicsFunctions, build_functions
from planner.model import RobotModel

BATCH_CHUNK = 2048  # states per mapped call: larger maps run slower per state


class Robot:
    """A robot model and its dynamics.

    numpy in, numpy out, SI units: positions [rad or m], velocities [rad/s or m/s],
    accelerations [rad/s^2 or m/s^2], efforts [N m or N]. The casadi.Functions are in
    :attr:`functions`, for use inside an NLP.

    Args:
        model: the validated model.
    """

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self.functions: DynamicsFunctions = build_functions(model)
        self._maps: dict[tuple[str, int], tuple[ca.Function, ca.Function]] = {}
        self._buffers: dict[str, tuple] = {}
        self._fk_flat: ca.Function | None = None

    def __repr__(self) -> str:
        return f"Robot({self.model.name!r}, joints={self.joint_names})"

    def __getstate__(self) -> dict:
        return {"model": self.model, "functions": self.functions}

    def __setstate__(self, state: dict) -> None:
        self.model = state["model"]
        self.functions = state["functions"]
        self._maps = {}
        self._buffers = {}
        self._fk_flat = None

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.model.joint_names

    def _vec(self, x, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float).reshape(-1)
        if arr.shape != (self.n,):
            raise ValueError(f"{what} must have {self.n} entries, got shape {np.shape(x)}")
        return arr

    def _call(self, function: ca.Function, *inputs: np.ndarray) -> list[np.ndarray]:
        """One evaluation of ``function`` through a FunctionBuffer bound once per function
        (casadi's numpy conversion costs about 30 times the rnea itself). Inputs are
        flat float arrays; outputs come back flat, column-major, dense. A Robot is not
        meant to be evaluated from several threads at once."""
        entry = self._buffers.get(function.name())
        if entry is None or entry[0] is not function:
            dense = densified(function)
            buffer, trigger = dense.buffer()
            outs = [np.empty(dense.numel_out(k)) for k in range(dense.n_out())]
            for k, out in enumerate(outs):
                buffer.set_res(k, memoryview(out))
            entry = (function, buffer, trigger, outs)
            self._buffers[function.name()] = entry
        _, buffer, trigger, outs = entry
        arrays = [np.ascontiguousarray(a, dtype=float) for a in inputs]
        for k, a in enumerate(arrays):
            buffer.set_arg(k, memoryview(a))
        trigger()
        return [out.copy() for out in outs]

    def fk(self, q) -> np.ndarray:
        """``base_T_tool`` [m], (4, 4), for joint positions ``q`` of shape (n,)."""
        return self._call(self.functions.fk, self._vec(q, "q"))[0].reshape(4, 4, order="F")

    def frames(self, q) -> np.ndarray:
        """``base_T_i`` for i = 1..n, shape (n, 4, 4)."""
        stacked = self._call(self.functions.frames, self._vec(q, "q"))[0]
        return stacked.reshape(4 * self.n, 4, order="F").reshape(self.n, 4, 4)

    def jacobian(self, q) -> np.ndarray:
        """Geometric tool Jacobian in the base frame, (6, n): linear rows, then angular."""
        return self._call(self.functions.jacobian, self._vec(q, "q"))[0].reshape(
            6, self.n, order="F")

    def rnea(self, q, qd, qdd) -> np.ndarray:
        """Joint efforts for the motion (q, qd, qdd), shape (n,)."""
        return self._call(self.functions.rnea, self._vec(q, "q"), self._vec(qd, "qd"),
                          self._vec(qdd, "qdd"))[0]

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space mass matrix M(q), (n, n) (armature included)."""
        return self._call(self.functions.mass_matrix, self._vec(q, "q"))[0].reshape(
            self.n, self.n, order="F")

    def gravity(self, q) -> np.ndarray:
        """Efforts that hold the arm still at q: rnea(q, 0, 0), shape (n,)."""
        return self._call(self.functions.gravity, self._vec(q, "q"))[0]

    def bias(self, q, qd) -> np.ndarray:
        """rnea(q, qd, 0): Coriolis, centrifugal, gravity and friction, shape (n,)."""
        return self._call(self.functions.bias, self._vec(q, "q"), self._vec(qd, "qd"))[0]

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """Accelerations under efforts tau, shape (n,)."""
        return self._call(self.functions.forward_dynamics, self._vec(q, "q"),
                          self._vec(qd, "qd"), self._vec(tau, "tau"))[0]

    def energy(self, q, qd) -> tuple[float, float]:
        """(kinetic, potential) energy [J]."""
        k, p = self._call(self.functions.energy, self._vec(q, "q"), self._vec(qd, "qd"))
        return float(k[0]), float(p[0])

    # -- batched forms ----------------------------------------------------------------
    def evaluate_batch(self, function: ca.Function, *inputs) -> list[np.ndarray]:
        """``function`` on N states at once: one (N, k_in) array per input, one (N, k_out)
        array per output, for a function whose inputs and outputs are column vectors.

        The mapped function reads and writes numpy memory directly through a casadi
        FunctionBuffer (a C-ordered (N, k) array is the column-major (k, N) matrix the
        map takes), which avoids casadi's numpy conversion, the larger cost of small
        calls. States are evaluated ``BATCH_CHUNK`` at a time.
        """
        arrays = [np.ascontiguousarray(np.atleast_2d(x), dtype=float) for x in inputs]
        count = arrays[0].shape[0]
        for k, a in enumerate(arrays):
            if a.shape != (count, function.size1_in(k)):
                raise ValueError(
                    f"input {k} of {function.name()} must have shape "
                    f"({count}, {function.size1_in(k)}), got {a.shape}"
                )
        outs = [np.empty((count, function.size1_out(k))) for k in range(function.n_out())]
        for start in range(0, count, BATCH_CHUNK):
            stop = min(start + BATCH_CHUNK, count)
            mapped = self._mapped(function, stop - start)
            buffer, trigger = mapped.buffer()
            for k, a in enumerate(arrays):
                buffer.set_arg(k, memoryview(a[start:stop]))
            for k, out in enumerate(outs):
                buffer.set_res(k, memoryview(out[start:stop]))
            trigger()
        return outs

    def _mapped(self, function: ca.Function, count: int) -> ca.Function:
        key = (function.name(), count)
        entry = self._maps.get(key)
        if entry is None or entry[0] is not function:
            entry = (function, densified(function).map(count, "serial"))
            self._maps[key] = entry
        return entry[1]

    def rnea_batch(self, q, qd, qdd) -> np.ndarray:
        """rnea over many states: inputs and output of shape (N, n)."""
        Q, QD, QDD = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        if not Q.shape == QD.shape == QDD.shape or Q.shape[1] != self.n:
            raise ValueError(f"q, qd, qdd must all have shape (N, {self.n})")
        return self.evaluate_batch(self.functions.rnea, Q, QD, QDD)[0]

    def fk_batch(self, q) -> np.ndarray:
        """Tool poses for many joint vectors: (N, n) -> (N, 4, 4)."""
        Q = np.atleast_2d(np.asarray(q, dtype=float))
        if Q.ndim != 2 or Q.shape[1] != self.n:
            raise ValueError(f"q must have shape (N, {self.n}), got {np.shape(q)}")
        if self._fk_flat is None:  # fk as a column of 16 (column-major), for the batch
            sym = ca.SX.sym("q", self.n)
            self._fk_flat = ca.Function("fk_flat", [sym],
                                        [ca.reshape(self.functions.fk(sym), 16, 1)])
        flat = self.evaluate_batch(self._fk_flat, Q)[0]  # (N, 16), each pose column-major
        return flat.reshape(-1, 4, 4).transpose(0, 2, 1)


def densified(function: ca.Function) -> ca.Function:
    """``function`` with dense outputs (a buffer writes only an output's non-zeros)."""
    if all(function.sparsity_out(k).is_dense() for k in range(function.n_out())):
        return function
    sym = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
    outs = [ca.densify(x) for x in function.call(sym)]
    return ca.Function(function.name(), sym, outs, function.name_in(), function.name_out())


def __getattr__(name: str):
    """``planner.robot.load_robot``, kept for older scripts: the reader lives in
    :mod:`planner.io` (this module, part of the core, does not import it up front)."""
    if name == "load_robot":
        from planner.io.model_file import load_robot

        return load_robot
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Robot"]
