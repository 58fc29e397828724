"""Drawing ``report.png`` (and, if asked, ``animation.html``) in a process forked before
the solve.

Importing matplotlib and drawing the figure cost more than the solve of the reference
problem. :func:`start_renderer`, called once the problem is loaded, forks a child that
imports it (on the machine's other core) while the caller solves; the caller then hands
it the trajectory with :meth:`Renderer.render` and writes the other files while the
child draws. :func:`planner.export.write_outputs` asks it for the figure only and writes
the animation itself meanwhile: the animation needs no matplotlib, and the child's
import and figure are the longer of the two paths (on the reference plan, 0.55 and 0.3 s
of CPU against the animation's 0.15 s). The child inherits the problem (robot and
dynamics included) through the fork; only the trajectory's piecewise polynomials and the
file names travel through a pipe.

Where forking is not possible or not safe (see :func:`planner.export.background.can_fork`),
:func:`start_renderer` returns None and the caller draws the files itself.
"""

from __future__ import annotations

import importlib
import os
import pickle
import types
from pathlib import Path

from planner.export import background
from planner.problem import Problem
from planner.trajectory import Trajectory

# imported by the child while the parent solves (the animation, which the CLI has the
# parent write while the child draws the figure, would import planner.viz on demand)
PRELOAD = ("matplotlib.figure", "matplotlib.backends.backend_agg", "planner.report")


class Renderer:
    """A forked child waiting for one trajectory to draw (see :func:`start_renderer`)."""

    def __init__(self, pid: int, job_fd: int, done_fd: int) -> None:
        self._pid, self._job_fd, self._done_fd = pid, job_fd, done_fd

    def render(self, traj: Trajectory, figure: str | Path | None,
               animation: str | Path | None) -> background.Job:
        """Have the child write ``report.png`` to ``figure`` and ``animation.html`` to
        ``animation`` (None: not that one); returns at once. The trajectory must be of
        the problem the renderer was started with."""
        pieces = (traj.q_poly, traj.qd_poly, traj.qdd_poly, traj.scheme, traj.node_times, traj.ends,
                  None if figure is None else str(figure),
                  None if animation is None else str(animation))
        with os.fdopen(self._job_fd, "wb") as f:
            pickle.dump(pieces, f)
        self._job_fd = -1
        pid, self._pid = self._pid, -1
        return background.Job(pid, self._done_fd, None)

    def close(self) -> None:
        """Stop a child that was given nothing to draw (after a failed solve)."""
        if self._pid > 0:
            os.close(self._job_fd)  # the child reads end-of-file and leaves
            os.close(self._done_fd)
            try:
                os.waitpid(self._pid, 0)
            except ChildProcessError:
                pass
            self._pid = -1


def start_renderer(problem: Problem) -> Renderer | None:
    """Fork the child that will draw ``problem``'s report figure and animation, or None
    when forking is not possible here."""
    if not background.can_fork():
        return None
    pid, job_w, done_r = background.fork_waiting_child(
        lambda job_fd, done_fd: _child(problem, job_fd, done_fd))
    return Renderer(pid, job_w, done_r)


def _child(problem: Problem, job_fd: int, done_fd: int) -> None:
    code = 0
    try:
        for name in PRELOAD:
            try:
                importlib.import_module(name)
            except ImportError:  # drawing what needs it will say so
                pass
        with os.fdopen(job_fd, "rb") as f:
            data = f.read()
        if data:
            try:
                draw(problem, *pickle.loads(data))
            except BaseException as exc:  # noqa: BLE001 - every failure goes to the parent
                code = 1
                with os.fdopen(done_fd, "wb") as f:
                    f.write(background.pickled_error(exc))
    except BaseException:  # noqa: BLE001 - a failed preload: the parent sees the status
        code = 2
    finally:
        os._exit(code)


def draw(problem: Problem, q, qd, qdd, scheme: str, node_times, ends, figure: str | None,
         animation: str | None) -> None:
    """Write the figure and the animation of the trajectory given by its pieces."""
    traj = Trajectory(problem.robot, q, qd, qdd, scheme=scheme, node_times=node_times,
                      ends=ends)
    if figure is not None:
        from planner import report

        report.write_figure(types.SimpleNamespace(problem=problem, trajectory=traj), figure)
    if animation is not None:
        from planner.viz import write_animation

        write_animation(traj, animation, robot=problem.robot, problem=problem)


__all__ = ["Renderer", "draw", "start_renderer"]
