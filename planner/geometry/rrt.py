"""A collision-free joint-space path: RRT-Connect, then shortcuts, with certified edges.

The planner is a small implementation of its own rather than OMPL's (whose pip wheel
installs and imports here): it is deterministic for a seed and an iteration budget
(OMPL seeds one process-wide generator and stops on time), and it checks each edge in
a few batched clearance evaluations with the certificate below instead of a Python
callback per state.

**Certified edges.** Along the straight joint line ``q(s) = q0 + s (q1 - q0)``, s in
[0, 1], the points of an entry's shapes approach no faster than
``V = speed_weights @ |q1 - q0|`` per unit of s (:mod:`planner.geometry.bound`). An
interval ``[s0, s1]`` whose end clearances are ``c0, c1`` therefore keeps at least
``(c0 + c1 - V (s1 - s0)) / 2``. An edge is free when, after bisection of the intervals
where that bound is below the margin, every interval is certified; it is refused when a
sampled clearance is below the margin or when ``max_depth`` bisections do not certify
it. Every accepted edge is collision-free for the exact shapes (no sampling gap).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from planner.geometry.clearance import Clearances


@dataclass(frozen=True)
class PathSearchResult:
    """The outcome of :func:`find_path`.

    Attributes:
        success: a path was found.
        waypoints: (k, n) joint positions [rad or m] from start to goal, every edge
            certified free; (0, n) on failure.
        iterations: RRT-Connect iterations used (0 when the straight line is free).
        message: what was found, or why nothing was (naming the link and obstacle).
    """

    success: bool
    waypoints: np.ndarray
    iterations: int
    message: str


def segment_is_free(clearances: Clearances, q0, q1, margin: float = 0.0,
                    max_depth: int = 14) -> bool:
    """True only if every clearance stays >= ``margin`` [m] along the straight joint
    line from ``q0`` to ``q1`` (certified; see the module's docstring)."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    if clearances.size == 0:
        return True
    speed = clearances.max_speed(q1 - q0)  # per unit of s, shape (m,)
    ends = clearances.batch(np.vstack([q0, q1]))
    if np.any(ends < margin):
        return False
    pending = [(0.0, 1.0, ends[0], ends[1])]
    for _ in range(max_depth + 1):
        todo = [iv for iv in pending
                if np.any(0.5 * (iv[2] + iv[3] - speed * (iv[1] - iv[0])) < margin)]
        if not todo:
            return True
        mids = np.array([0.5 * (s0 + s1) for s0, s1, _, _ in todo])
        values = clearances.batch(q0 + mids[:, None] * (q1 - q0))
        if np.any(values < margin):
            return False
        pending = []
        for (s0, s1, c0, c1), sm, cm in zip(todo, mids, values, strict=True):
            pending += [(s0, sm, c0, cm), (sm, s1, cm, c1)]
    return False


class _Tree:
    def __init__(self, root: np.ndarray) -> None:
        self.nodes = [root]
        self.parents = [-1]

    def nearest(self, u: np.ndarray) -> int:
        return int(np.argmin(np.sum((np.array(self.nodes) - u) ** 2, axis=1)))

    def add(self, u: np.ndarray, parent: int) -> int:
        self.nodes.append(u)
        self.parents.append(parent)
        return len(self.nodes) - 1

    def branch(self, k: int) -> list[np.ndarray]:
        out = []
        while k >= 0:
            out.append(self.nodes[k])
            k = self.parents[k]
        return out  # from node k back to the root


def find_path(
    clearances: Clearances,
    start,
    goal,
    *,
    margin: float = 0.0,
    seed: int = 0,
    max_iterations: int = 3000,
    max_seconds: float | None = None,
    step: float = 0.15,
    shortcut_tries: int = 60,
    lower=None,
    upper=None,
) -> PathSearchResult:
    """A joint-space path from ``start`` to ``goal`` whose clearances stay >= ``margin``.

    Args:
        clearances: the robot's clearances (obstacles and self-collision).
        start, goal: joint positions [rad or m], shape (n,).
        margin: required clearance [m].
        seed: seeds the sampler and the shortcuts (same inputs, same path).
        max_iterations: RRT-Connect iterations before giving up.
        max_seconds: optional wall-clock limit as well (makes the outcome depend on the
            machine's speed; None: iterations only).
        step: largest extension per iteration, in joint ranges (each joint scaled to
            [0, 1] by its limits).
        shortcut_tries: random shortcut attempts on the found path.
        lower, upper: sampling box [rad or m]; default the model's joint limits (an
            infinite bound, a continuous joint's: half a turn beyond start and goal).

    Returns:
        The result; on failure its message names the binding pair when the start or
        goal is in collision, else the iteration budget.
    """
    model = clearances.robot.model
    lo = model.lower() if lower is None else np.asarray(lower, dtype=float)
    hi = model.upper() if upper is None else np.asarray(upper, dtype=float)
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    # an unbounded (continuous) joint: half a turn beyond the start and the goal, where
    # every angle of the joint is
    lo = np.where(np.isfinite(lo), lo, np.minimum(start, goal) - np.pi)
    hi = np.where(np.isfinite(hi), hi, np.maximum(start, goal) + np.pi)
    span = hi - lo
    empty = np.zeros((0, model.n))
    for label, q in (("start", start), ("goal", goal)):
        name, value = clearances.worst(q)
        if value < margin:
            return PathSearchResult(False, empty, 0, f"the {label} is in collision: {name} "
                                    f"(clearance {value:.4g} m < margin {margin:.4g} m)")

    def to_q(u):
        return lo + u * span

    def free(u0, u1):
        return segment_is_free(clearances, to_q(u0), to_q(u1), margin)

    u_start, u_goal = (start - lo) / span, (goal - lo) / span
    if free(u_start, u_goal):
        return PathSearchResult(True, np.vstack([start, goal]), 0, "the straight line is free")

    rng = np.random.default_rng(seed)
    trees = (_Tree(u_start), _Tree(u_goal))
    a, b = trees
    t0 = time.monotonic()
    for it in range(1, max_iterations + 1):
        if max_seconds is not None and time.monotonic() - t0 > max_seconds:
            break
        target = rng.uniform(0.0, 1.0, model.n)
        k_new = _extend(a, target, step, free)
        if k_new is not None:
            reached = _connect(b, a.nodes[k_new], step, free)
            if reached is not None:
                path = a.branch(k_new)[::-1] + b.branch(reached)
                if a is not trees[0]:
                    path = path[::-1]
                path = _shortcut(path, free, rng, shortcut_tries)
                waypoints = np.array([to_q(u) for u in path])
                waypoints[0], waypoints[-1] = start, goal
                return PathSearchResult(True, waypoints, it,
                                        f"RRT-Connect, {len(waypoints)} waypoints")
        a, b = b, a
    return PathSearchResult(False, empty, max_iterations,
                            f"no collision-free path found in {max_iterations} iterations "
                            f"(closest pair at the start: {clearances.worst(start)[0]})")


def _steer(u_from: np.ndarray, u_to: np.ndarray, step: float) -> tuple[np.ndarray, bool]:
    delta = u_to - u_from
    dist = float(np.linalg.norm(delta))
    if dist <= step:
        return u_to, True
    return u_from + delta * (step / dist), False


def _extend(tree: _Tree, target: np.ndarray, step: float, free) -> int | None:
    k = tree.nearest(target)
    u_new, _ = _steer(tree.nodes[k], target, step)
    if not free(tree.nodes[k], u_new):
        return None
    return tree.add(u_new, k)


def _connect(tree: _Tree, target: np.ndarray, step: float, free) -> int | None:
    """Grow ``tree`` toward ``target`` until it is reached (its index) or blocked."""
    k = tree.nearest(target)
    while True:
        u_new, reached = _steer(tree.nodes[k], target, step)
        if not free(tree.nodes[k], u_new):
            return None
        k = tree.add(u_new, k)
        if reached:
            return k


def _shortcut(path: list[np.ndarray], free, rng, tries: int) -> list[np.ndarray]:
    path = list(path)
    for _ in range(tries):
        if len(path) <= 2:
            break
        i, j = sorted(rng.choice(len(path), size=2, replace=False))
        if j - i >= 2 and free(path[i], path[j]):
            path = path[: i + 1] + path[j:]
    return path
