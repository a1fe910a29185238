"""The local costmap the behaviors plan on: obstacles from laser hits, inflation by the
robot's radius, blocked spots, door frames from wall hits, and the frontier."""

from __future__ import annotations

import doctest
import itertools
import math

import numpy as np
import pytest

from wrra.envs import costmap, world
from wrra.envs.costmap import LocalMap


def wall(x0, y0, x1, y1, step=0.05):
    """Hit points along a segment."""
    n = max(2, round(math.hypot(x1 - x0, y1 - y0) / step) + 1)
    return np.stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)], axis=1)


@pytest.mark.parametrize("module", [costmap, world])
def test_module_examples_run(module):
    failures, tried = doctest.testmod(module)
    assert tried > 0 and failures == 0


def test_a_plan_goes_around_a_wall_and_keeps_the_inflation():
    m = LocalMap(0.3)
    m.add_hits(wall(2.0, -1.0, 2.0, 1.0))
    route = m.plan((0.0, 0.0), (4.0, 0.0))
    assert route is not None and len(route) >= 2 and route[-1] == (4.0, 0.0)
    points = np.concatenate([[(0.0, 0.0)], route])
    # Every leg keeps the inflation from every hit, give or take the grid's 2 cm.
    hits = m.points
    for p, q in itertools.pairwise(points):
        for t in np.linspace(0.0, 1.0, 50):
            x, y = p + t * (q - p)
            assert np.hypot(hits[:, 0] - x, hits[:, 1] - y).min() > 0.3 - 0.02
    # The way round passes an end of the wall.
    assert max(abs(y) for _, y in route) > 1.0 + 0.3


def test_no_route_into_an_enclosure():
    m = LocalMap(0.3)
    for seg in ((3, -1, 5, -1), (5, -1, 5, 1), (5, 1, 3, 1), (3, 1, 3, -1)):
        m.add_hits(wall(*seg))
    assert m.plan((0.0, 0.0), (4.0, 0.0)) is None


def test_a_blocked_spot_forbids_coming_closer_even_from_within_the_inflation():
    m = LocalMap(0.3)
    m.add_hits(wall(-3.0, 3.0, 3.0, 3.0))  # some far wall, so the map is not empty
    m.mark_blocked((0.35, 0.0))
    assert not m.clear((0.0, 0.0), (2.0, 0.0))  # straight on: closer to the spot
    assert m.clear((0.0, 0.0), (-1.0, 0.0))  # away from it
    route = m.plan((0.0, 0.0), (2.0, 0.0))
    assert route is not None and route[0] != (2.0, 0.0)


def test_a_door_frame_takes_its_normal_from_the_wall_hits():
    m = LocalMap(0.3)
    # A wall along y = 4 (its face at y = 3.95) with a 0.9 m gap around x = 2.
    m.add_hits(np.concatenate([wall(0.0, 3.95, 1.55, 3.95), wall(2.45, 3.95, 4.0, 3.95)]))
    m.add_door("d1", (1.0, 1.0, 0.0), math.atan2(3.0, 1.0), math.hypot(1.0, 3.0))
    (cx, cy), (nx, ny) = m.door_frame("d1", (1.0, 1.0))
    assert (cx, cy) == pytest.approx((2.0, 4.0))
    assert (nx, ny) == pytest.approx((0.0, -1.0), abs=1e-6)  # into the robot's side
    assert m.wall_seen("d1")
    bare = LocalMap(0.3)
    bare.add_door("d1", (1.0, 1.0, 0.0), math.atan2(3.0, 1.0), math.hypot(1.0, 3.0))
    _, guess = bare.door_frame("d1", (1.0, 1.0))
    assert not bare.wall_seen("d1")
    assert guess == pytest.approx((-1.0 / math.sqrt(10), -3.0 / math.sqrt(10)))


def test_the_frontier_is_where_beams_ended_in_free_space():
    m = LocalMap(0.3)
    angles = np.array([0.0, math.pi / 2])
    # East: nothing within range; north: a wall at 2 m.
    m.add_scan((0.0, 0.0, 0.0), angles, np.array([5.0, 2.0]), 5.0)
    assert m.frontier((0.0, 0.0), [(0.0, 0.0)], 4.0) == pytest.approx((5.0, 0.0))
    assert m.frontier((0.0, 0.0), [(0.0, 0.0), (3.0, 0.0)], 4.0) is None


def test_a_noisy_reading_near_the_range_is_no_obstacle():
    m = LocalMap(0.3)
    angles = np.array([0.0, math.pi / 2])
    m.add_scan((0.0, 0.0, 0.0), angles, np.array([4.97, 2.0]), 5.0, noise=0.02)
    assert len(m.points) == 1 and m.points[0] == pytest.approx((0.0, 2.0))
    assert m.frontier((0.0, 0.0), [], 4.0) == pytest.approx((5.0, 0.0))


def _box(m, half=3.0):
    """Close the square ``[-half, half]²`` with walls: no way round its inner walls."""
    for a, b, c, d in (
        (-half, -half, half, -half),
        (-half, half, half, half),
        (-half, -half, -half, half),
        (half, -half, half, half),
    ):
        m.add_hits(wall(a, b, c, d))
    return m


def _gap_map(gap):
    """A closed 6 m square room halved by a wall across y = 0 with a ``gap`` wide
    opening at x = 0."""
    m = LocalMap(0.3, 0.27)
    m.add_hits(wall(-3.0, 0.0, -gap / 2, 0.0))
    m.add_hits(wall(gap / 2, 0.0, 3.0, 0.0))
    return _box(m)


def test_a_gap_at_the_narrowest_door_width_is_planned_through_its_middle():
    from wrra.envs.dimensions import MIN_DOOR_WIDTH

    m = _gap_map(MIN_DOOR_WIDTH)
    route = m.plan((0.3, -2.0), (-0.2, 2.0))
    assert route is not None and route[-1] == (-0.2, 2.0)
    points = np.concatenate([[(0.3, -2.0)], route])
    hits = m.points
    # Every leg keeps the lethal radius; where it crosses the wall it is near the middle.
    for p, q in itertools.pairwise(points):
        for t in np.linspace(0.0, 1.0, 80):
            x, y = p + t * (q - p)
            assert np.hypot(hits[:, 0] - x, hits[:, 1] - y).min() > 0.27 - 0.02
            if abs(y) < 0.05:
                assert abs(x) < 0.06


def test_a_gap_narrower_than_the_lethal_width_has_no_route():
    # One hit is kept per cell, so a jamb's end may read up to a cell too far out.
    m = _gap_map(0.4)
    assert m.plan((0.0, -2.0), (0.0, 2.0)) is None


def test_without_a_lethal_radius_the_inflation_is_a_wall():
    m = LocalMap(0.3)
    m.add_hits(wall(-3.0, 0.0, -0.3, 0.0))
    m.add_hits(wall(0.3, 0.0, 3.0, 0.0))
    _box(m)
    assert m.plan((0.0, -2.0), (0.0, 2.0)) is None  # the 0.6 m gap is within it
    assert _gap_map(0.6).plan((0.0, -2.0), (0.0, 2.0)) is not None


def test_a_wall_open_at_its_ends_is_planned_round_beyond_the_window_margin():
    # Unseen space is free: with no wall to close them, the way round the wall's far
    # ends (3 m out, beyond the 2 m margin of the first window) is a plan.
    m = LocalMap(0.3, 0.27)
    m.add_hits(wall(-3.0, 0.0, -0.2, 0.0))
    m.add_hits(wall(0.2, 0.0, 3.0, 0.0))
    route = m.plan((0.0, -0.5), (0.0, 0.5))
    assert route is not None and route[-1] == (0.0, 0.5)
    assert max(abs(x) for x, _ in route) > 3.0


def test_the_way_round_a_table_in_the_room_middle_is_found():
    # A 6 m square room filled by a 2.6 m by 4.4 m table: the only ways from one
    # side to the other pass 0.8 m from the walls, farther out than the plan
    # window's margin around the start and the goal.
    m = _box(LocalMap(0.3, 0.27))
    m.add_hits(wall(-1.3, -2.2, 1.3, -2.2))
    m.add_hits(wall(-1.3, 2.2, 1.3, 2.2))
    m.add_hits(wall(-1.3, -2.2, -1.3, 2.2))
    m.add_hits(wall(1.3, -2.2, 1.3, 2.2))
    start, goal = (-2.2, 0.0), (2.2, 0.0)
    route = m.plan(start, goal)
    assert route is not None and route[-1] == goal
    hits = m.points
    for p, q in itertools.pairwise(np.concatenate([[start], route])):
        for t in np.linspace(0.0, 1.0, 80):
            x, y = p + t * (q - p)
            assert np.hypot(hits[:, 0] - x, hits[:, 1] - y).min() > 0.27 - 0.02
    assert max(abs(y) for _, y in route) > 2.2  # round the table's end, not through it


def test_the_depth_before_a_door_is_the_nearest_hit_on_its_axis():
    m = LocalMap(0.3)
    m.add_hits(wall(-0.5, 0.95, 0.5, 0.95))  # the opposite wall of a 1 m room
    m.add_hits(wall(0.6, 0.0, 0.6, 3.0))  # a side wall beside the axis
    assert m.depth((0.0, 0.0), (0.0, 1.0), 0.25, 0.2) == pytest.approx(0.95)
    assert m.depth((0.0, 0.0), (0.0, -1.0), 0.25, 0.2) == math.inf


def _ranges(pose, angles, boxes, max_range):
    """Laser ranges from ``pose`` to the nearest edge of axis-aligned ``boxes``."""
    out = np.full(len(angles), max_range)
    for k, a in enumerate(pose[2] + angles):
        dx, dy = math.cos(a), math.sin(a)
        for x0, y0, x1, y1 in boxes:
            for t in (
                (x0 - pose[0]) / dx if dx else math.inf,
                (x1 - pose[0]) / dx if dx else math.inf,
                (y0 - pose[1]) / dy if dy else math.inf,
                (y1 - pose[1]) / dy if dy else math.inf,
            ):
                x, y = pose[0] + t * dx, pose[1] + t * dy
                if 0 < t < out[k] and x0 - 1e-9 <= x <= x1 + 1e-9 and y0 - 1e-9 <= y <= y1 + 1e-9:
                    out[k] = t
    return out


# A 4 m square room (walls as thin boxes) with a block from its south wall to y = 0.5.
_ROOM = [
    (-2.1, -2.1, 2.1, -2.0),
    (-2.1, 2.0, 2.1, 2.1),
    (-2.1, -2.1, -2.0, 2.1),
    (2.0, -2.1, 2.1, 2.1),
]
_BLOCK = (-0.3, -2.0, 0.3, 0.5)
_ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 45)


def _turn_around(m, xy, boxes, max_range=5.0):
    """Four scans a quarter turn apart at ``xy``, as a full turn takes."""
    for heading in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        pose = (*xy, heading)
        m.add_scan(pose, _ANGLES, _ranges(pose, _ANGLES, boxes, max_range), max_range)
    return [xy]


def test_a_scan_shows_free_the_cells_in_its_fan_short_of_what_it_hit():
    m = LocalMap(0.3, 0.27)
    m.add_scan((0.0, 0.0, 0.0), _ANGLES, np.full(45, 2.0), 5.0)
    window = (-30, -30, 30, 30)  # cells of [-3, 3]²
    seen = m.seen_free(window)

    def at(x, y):
        return bool(seen[math.floor(y / 0.1) + 30, math.floor(x / 0.1) + 30])

    assert at(1.0, 0.0) and at(0.5, 1.2) and at(1.8, 0.0)
    assert not at(2.5, 0.0)  # beyond the hits
    assert not at(-1.0, 0.0)  # behind the scanner: outside its half-turn fan


def test_the_space_a_block_hides_is_a_hidden_frontier_until_seen():
    boxes = [*_ROOM, _BLOCK]
    m = LocalMap(0.3, 0.27)
    looked = _turn_around(m, (-1.3, -1.3), boxes)
    assert m.frontier((-1.3, -1.3), looked, 4.0) is None  # every beam met a wall
    point = m.hidden_frontier((-1.3, -1.3), looked, 4.0)
    assert point is not None
    # At the edge of the block's shadow, which starts at its north-west corner.
    assert point[0] > -0.8 and point[1] > 0.3
    looked += _turn_around(m, (1.2, 1.2), boxes)  # the far side, seen at last
    assert m.hidden_frontier((1.2, 1.2), looked, 4.0) is None


def test_an_open_room_hides_nothing():
    m = LocalMap(0.3, 0.27)
    looked = _turn_around(m, (0.0, 0.0), _ROOM)
    assert m.hidden_frontier((0.0, 0.0), looked, 4.0) is None
