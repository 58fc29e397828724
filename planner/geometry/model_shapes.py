"""The link shapes a model file describes, and the clearances of a problem.

:func:`model_link_shapes` turns a model's :class:`~planner.model.Collision` into link
capsules: the DH skeleton's default capsules (:func:`default_link_shapes`) with the
model's radius and per-link radii, except on links whose joint lists its own shapes.
:func:`problem_clearances` is the one :class:`Clearances` of a problem's robot and
obstacles (and of its self-collision pairs: :func:`keeps_links_apart`), built once per
(model, obstacles) in this process and shared by the collocation, the retiming, the
check between points and the report.
"""

from __future__ import annotations

from planner import caches
from planner.geometry.clearance import Clearances, LinkGeometry
from planner.geometry.shapes import LinkCapsule
from planner.geometry.skeleton import default_link_shapes
from planner.model import RobotModel

_CLEARANCES = caches.cache("geometry.clearances", 16)
_GEOMETRY = caches.cache("geometry.link_geometry", 16)


def model_link_shapes(model: RobotModel) -> tuple[LinkCapsule, ...]:
    """The collision shapes of ``model``, base first (see ``docs/model-format.md``)."""
    col = model.collision
    given = {s.link for s in col.shapes}
    defaults = default_link_shapes(model, radius=col.radius, radii=dict(col.radii))
    own = tuple(LinkCapsule(s.link, s.a, s.b, s.radius, name=s.name) for s in col.shapes)
    return tuple(s for s in defaults if s.link not in given) + own


def problem_clearances(problem, *, exact: bool = False) -> Clearances | None:
    """The clearances of ``problem``: its obstacles, then the model's self-collision
    pairs when the problem keeps them apart (:func:`keeps_links_apart`: with any
    obstacle given, even every one out of reach); None when it has neither (then
    nothing is avoided).

    ``exact``: by the exact distances (no smoothing: what the check between points
    measures) instead of the smoothed ones the solvers use (up to
    :func:`~planner.geometry.distance.smoothing_gap` lower)."""
    model = problem.robot.model
    if not problem.obstacles and not keeps_links_apart(problem):
        return None
    key = (model, tuple(problem.obstacles), exact)
    return _CLEARANCES.get_or_make(key, lambda: Clearances(
        problem.robot, problem.obstacles, model_link_shapes(model),
        allowed_pairs=model.collision.allowed_pairs,
        **({"smoothing": 0.0} if exact else {})))


def model_geometry(model: RobotModel) -> LinkGeometry:
    """The :class:`LinkGeometry` of ``model``'s shapes and allowed pairs (once per model
    in this process), as :func:`problem_clearances` uses them."""
    return _GEOMETRY.get_or_make(model, lambda: LinkGeometry(
        model, model_link_shapes(model), allowed_pairs=model.collision.allowed_pairs))


def has_self_pairs(model: RobotModel) -> bool:
    """Whether ``model`` has pairs of link shapes to keep apart (self-collision): shapes
    of non-adjacent links, not in its allowed pairs."""
    return bool(model_geometry(model).self_pairs)


def keeps_links_apart(problem) -> bool:
    """Whether ``problem`` keeps its model's self-collision pairs apart: when the model
    has such pairs and the scenario gives any obstacle, whether or not one is within
    reach (``far_obstacles``: the pairs do not ride on the obstacles kept). Without any
    obstacle the links are not checked against each other, as the docs say."""
    given = bool(problem.obstacles) or bool(getattr(problem, "far_obstacles", ()))
    return given and has_self_pairs(problem.robot.model)


__all__ = ["has_self_pairs", "keeps_links_apart", "model_geometry", "model_link_shapes",
           "problem_clearances"]
