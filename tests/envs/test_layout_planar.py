"""Shared plane geometry and dimensions: one rule each, used the same way everywhere."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from wrra.envs.config import WorldConfig
from wrra.envs.dimensions import (
    DOOR_FRONT_DISTANCE,
    MIN_DOOR_WIDTH,
    PASS_DISTANCE,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.geometry import static_geometry
from wrra.envs.layout import Rect
from wrra.envs.planar import door_normal, footprint_corners, polygons_overlap, shared_wall
from wrra.envs.presets import PRESETS, load_preset


def test_shared_wall_on_each_side_and_none_at_a_corner():
    a = Rect(0.0, 0.0, 4.0, 4.0)
    assert shared_wall(a, Rect(4.0, 1.0, 8.0, 6.0)) == ("x", 4.0, 1.0, 4.0)
    assert shared_wall(Rect(4.0, 1.0, 8.0, 6.0), a) == ("x", 4.0, 1.0, 4.0)
    assert shared_wall(a, Rect(-2.0, 4.0, 1.0, 7.0)) == ("y", 4.0, 0.0, 1.0)
    assert shared_wall(a, Rect(4.0, 4.0, 6.0, 6.0)) is None  # corner only
    assert shared_wall(a, Rect(5.0, 0.0, 6.0, 4.0)) is None  # apart


def test_door_normal_points_into_the_room():
    a, b = Rect(0.0, 0.0, 4.0, 4.0), Rect(0.0, 4.0, 4.0, 7.0)
    wall = shared_wall(a, b)
    assert door_normal(a, wall) == (0.0, -1.0)
    assert door_normal(b, wall) == (0.0, 1.0)


@given(
    x=st.floats(-50, 50),
    y=st.floats(-50, 50),
    theta=st.floats(-7, 7),
    w=st.floats(0.1, 3),
    d=st.floats(0.1, 3),
)
def test_footprint_corners_are_a_turned_rectangle(x, y, theta, w, d):
    c = footprint_corners((x, y, theta), (w, d))
    assert math.dist(c[0], c[1]) == pytest.approx(w)
    assert math.dist(c[1], c[2]) == pytest.approx(d)
    assert sum(p[0] for p in c) / 4 == pytest.approx(x, abs=1e-9)
    assert sum(p[1] for p in c) / 4 == pytest.approx(y, abs=1e-9)
    # Counter-clockwise: the first edge runs along the heading.
    dx, dy = c[1][0] - c[0][0], c[1][1] - c[0][1]
    assert (dx * math.cos(theta) + dy * math.sin(theta)) == pytest.approx(w)
    assert polygons_overlap(c, footprint_corners((x, y, theta + 1.0), (w, d)))


@pytest.mark.parametrize("name", PRESETS)
def test_sensor_door_geometry_agrees_with_the_layout(name):
    layout = load_preset(name)
    geo = static_geometry(layout, WALL_THICKNESS, 8.0)
    for door in layout.doors:
        for room in door.rooms:
            assert geo.doors[door.id].normal_into(room) == layout.door_normal(door.id, room)
            assert geo.doors[door.id].front(room, 0.7) == pytest.approx(
                layout.door_front(door.id, room, 0.7)
            )


def test_world_defaults_are_the_shared_dimensions():
    config = WorldConfig()
    assert config.robot_radius_m == ROBOT_RADIUS
    assert config.wall_thickness_m == WALL_THICKNESS
    assert config.door_front_m == DOOR_FRONT_DISTANCE
    assert config.pass_depth_m == PASS_DISTANCE
    assert config.clearance_m == PASSAGE_CLEARANCE
    assert pytest.approx(2 * (config.robot_radius_m + PASSAGE_CLEARANCE)) == MIN_DOOR_WIDTH
