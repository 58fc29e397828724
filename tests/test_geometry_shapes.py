"""Shape validation: bad values are InputErrors that name the field and the shape."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import InputError
from planner.geometry import Box, Capsule, HalfSpace, LinkCapsule, Slide, Sphere, link_sphere
from planner.model import rpy_matrix


@pytest.mark.parametrize(
    ("make", "key", "text"),
    [
        (lambda: Sphere((0, 0, 0), -0.1, "s"), "radius", "sphere 's': must be a positive"),
        (lambda: Sphere((0, 0), 0.1), "center", "must be 3 numbers"),
        (lambda: Sphere((0, float("nan"), 0), 0.1), "center", "must be finite"),
        (lambda: Sphere((0, 0, 0), "big"), "radius", "must be a number"),
        (lambda: Capsule((0, 0, 0), (1, 0, 0), 0.0, "c"), "radius", "capsule 'c'"),
        (lambda: Box((0, 0, 0), (1, 0, 1), name="b"), "size", "every edge length"),
        (lambda: Box((0, 0, 0), (1, 1, 1), ((1, 0, 0), (0, 1, 0), (0, 0, -1))), "rotation",
         "not a rotation"),
        (lambda: Box((0, 0, 0), (1, 1, 1), ((2, 0, 0), (0, 1, 0), (0, 0, 1))), "rotation",
         "not a rotation"),
        (lambda: Box((0, 0, 0), (1, 1, 1), ((1, 0), (0, 1))), "rotation", "3x3"),
        (lambda: HalfSpace((0, 0, 0), (0, 0, 0), "wall"), "normal", "must not be zero"),
        (lambda: LinkCapsule(-1, (0, 0, 0), (1, 0, 0), 0.1), "link", "link index"),
        (lambda: LinkCapsule(1, (0, 0, 0), (1, 0, 0), 0.1, frame=-2), "frame", "frame"),
        (lambda: Slide(-1), "joint", "joint index"),
    ],
)
def test_bad_values_raise_input_errors(make, key, text):
    with pytest.raises(InputError, match=text) as info:
        make()
    assert info.value.key == key


def test_values_are_normalised():
    h = HalfSpace((0, 0, 1), (0, 3, 4))
    assert np.allclose(h.normal, (0, 0.6, 0.8))
    b = Box.from_rpy((0, 0, 0), (0.2, 0.3, 0.4), (0.1, -0.2, 0.3))
    assert np.allclose(b.rotation_matrix, rpy_matrix(0.1, -0.2, 0.3), atol=1e-15)
    assert np.allclose(b.half_size, (0.1, 0.15, 0.2))
    s = link_sphere(2, (0.1, 0, 0), 0.05)
    assert s.a == s.b and s.frame == 2
    # a nearly orthonormal matrix (rounded file values) is accepted and made exact
    R = np.round(rpy_matrix(0.3, 0.2, 0.1), 7)
    box = Box((0, 0, 0), (1, 1, 1), R)
    assert np.allclose(box.rotation_matrix.T @ box.rotation_matrix, np.eye(3), atol=1e-15)


def test_link_shapes_are_checked_against_the_model():
    shape = LinkCapsule(3, (0, 0, 0), (0, 0, 0.1), 0.02, b_slide=Slide(4))
    with pytest.raises(InputError, match="slide joint 4 does not exist"):
        shape.check_model(3)
    with pytest.raises(InputError, match="link 3 does not exist"):
        shape.check_model(2)


def test_every_public_name_resolves():
    import planner.geometry as geometry

    assert geometry.__all__ == sorted(geometry.__all__, key=lambda s: (not s.isupper(), s))
    for name in geometry.__all__:
        assert getattr(geometry, name) is not None


def test_obstacles_from_mappings():
    from planner.geometry import obstacle_from_mapping

    s = obstacle_from_mapping({"center": [0.5, 0.32, 0.4], "radius": 0.1})
    assert s == Sphere((0.5, 0.32, 0.4), 0.1)
    b = obstacle_from_mapping({"center": [0, 0, 0], "size": [1, 2, 3], "rpy": [0, 0, 0.5],
                               "name": "fixture"})
    assert b.name == "fixture" and np.allclose(b.rotation_matrix, rpy_matrix(0, 0, 0.5))
    assert obstacle_from_mapping({"center": [0, 0, 0], "size": [1, 1, 1]}).rotation[0][0] == 1
    c = obstacle_from_mapping({"a": [0, 0, 0], "b": [0, 0, 1], "radius": 0.05})
    assert isinstance(c, Capsule)
    h = obstacle_from_mapping({"point": [0, 0, 0], "normal": [0, 0, 2]})
    assert h.normal == (0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    ("data", "key", "text"),
    [
        ("ball", "obstacles[1]", "must be a mapping"),
        ({"center": [0, 0, 0], "radius": 0.1, "colour": "red"}, "obstacles[1].colour",
         "unknown key for a sphere"),
        ({"center": [0, 0, 0]}, "obstacles[1].radius", "a sphere needs 'radius'"),
        ({"center": [0, 0, 0], "radius": -1}, "obstacles[1].radius", "positive"),
        ({"center": [0, 0, 0], "size": [1, 1, 1], "rpy": [0, 0, 0],
          "rotation": np.eye(3).tolist()}, "obstacles[1].rotation", "not both"),
        ({"point": [0, 0, 0]}, "obstacles[1].normal", "a half-space needs 'normal'"),
        ({"a": [0, 0, 0], "b": [1, 0], "radius": 0.1}, "obstacles[1].b", "3 numbers"),
    ],
)
def test_bad_obstacle_mappings_name_the_key(data, key, text):
    from planner.geometry import obstacle_from_mapping

    with pytest.raises(InputError, match=text) as info:
        obstacle_from_mapping(data, key="obstacles[1]")
    assert info.value.key == key
