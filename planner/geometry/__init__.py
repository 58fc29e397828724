"""Collision geometry: shapes, closed-form signed distances, link clearances, the bound
between two instants and a collision-free joint-space path. See docs/geometry.md."""

from planner.geometry.bound import (
    interval_clearance_bound,
    max_point_speed,
    shape_speed_weights,
)
from planner.geometry.clearance import (
    ClearancePair,
    Clearances,
    adjacent_links,
    link_segments_expr,
)
from planner.geometry.distance import (
    DEFAULT_SMOOTHING,
    capsule_box_distance,
    capsule_box_expr,
    capsule_box_function,
    capsule_capsule_distance,
    capsule_capsule_expr,
    capsule_capsule_function,
    capsule_halfspace_distance,
    capsule_halfspace_expr,
    capsule_halfspace_function,
    capsule_sphere_distance,
    capsule_sphere_expr,
    capsule_sphere_function,
    obstacle_distance_expr,
    segment_segment_expr,
    signed_distance,
    smoothing_gap,
)
from planner.geometry.model_shapes import model_link_shapes, problem_clearances
from planner.geometry.rrt import PathSearchResult, find_path, segment_is_free
from planner.geometry.shapes import (
    Box,
    Capsule,
    HalfSpace,
    LinkCapsule,
    Obstacle,
    Slide,
    Sphere,
    link_sphere,
    obstacle_from_mapping,
)
from planner.geometry.skeleton import default_link_shapes, derived_link_radii
from planner.geometry.summary import ClosestApproach, closest_approaches

__all__ = [
    "DEFAULT_SMOOTHING",
    "Box",
    "Capsule",
    "ClearancePair",
    "Clearances",
    "ClosestApproach",
    "HalfSpace",
    "LinkCapsule",
    "Obstacle",
    "PathSearchResult",
    "Slide",
    "Sphere",
    "adjacent_links",
    "capsule_box_distance",
    "capsule_box_expr",
    "capsule_box_function",
    "capsule_capsule_distance",
    "capsule_capsule_expr",
    "capsule_capsule_function",
    "capsule_halfspace_distance",
    "capsule_halfspace_expr",
    "capsule_halfspace_function",
    "capsule_sphere_distance",
    "capsule_sphere_expr",
    "capsule_sphere_function",
    "closest_approaches",
    "default_link_shapes",
    "derived_link_radii",
    "find_path",
    "interval_clearance_bound",
    "link_segments_expr",
    "link_sphere",
    "max_point_speed",
    "model_link_shapes",
    "obstacle_distance_expr",
    "obstacle_from_mapping",
    "problem_clearances",
    "segment_is_free",
    "segment_segment_expr",
    "shape_speed_weights",
    "signed_distance",
    "smoothing_gap",
]
