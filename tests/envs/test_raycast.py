"""The compiled ray casts against the numpy slab test they replace."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.envs.geometry import Boxes, hit_times
from wrra.envs.raycast import camera_groups, far_cast, laser_hits, sight_clear

#: Entry times closer than this count as a tie (the two sides round differently).
_TIE = 1e-9


def _boxes(rng: np.random.Generator, n_walls: int, n_objects: int) -> Boxes:
    n = n_walls + n_objects
    angle = rng.uniform(0.0, np.pi, n)
    # Some boxes axis-parallel, as walls are, so that rays parallel to a side occur.
    angle[rng.random(n) < 0.4] = 0.0
    owner = np.r_[-np.ones(n_walls, dtype=np.int64), np.arange(n_objects)]
    return Boxes(
        rng.uniform(0.0, 8.0, (n, 2)),
        rng.uniform(0.05, 1.5, (n, 2)),
        np.cos(angle),
        np.sin(angle),
        owner,
    )


def _rays(rng: np.random.Generator, n: int) -> np.ndarray:
    rays = rng.normal(0.0, 4.0, (n, 2))
    rays[rng.random(n) < 0.2, 0] = 0.0  # axis-parallel rays
    rays[rng.random(n) < 0.2, 1] = 0.0
    return rays


def _first_unambiguous(tt: np.ndarray) -> np.ndarray:
    """Rows whose smallest entry is either 1 or apart from the second smallest."""
    if tt.shape[1] < 2:
        return np.ones(len(tt), dtype=bool)
    two = np.sort(tt, axis=1)[:, :2]
    return (two[:, 1] - two[:, 0] > _TIE) | (two[:, 0] >= 1.0)


seeds = st.integers(0, 2**32 - 1)


@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(0, 6), st.integers(0, 12), st.integers(1, 50))
def test_laser_hits_are_the_first_entries_of_the_slab_test(seed, walls, objects, beams):
    rng = np.random.default_rng(seed)
    local, reach = _boxes(rng, walls, objects), _boxes(rng, walls + 2, objects + 3)
    origin = rng.uniform(0.0, 8.0, 2)
    rays = _rays(rng, beams)
    center, half = rng.uniform(2.0, 6.0, 2), rng.uniform(0.5, 4.0, 2)
    got = laser_hits(
        local.cast,
        reach.cast,
        float(origin[0]),
        float(origin[1]),
        rays,
        center,
        half,
    )
    first = np.minimum.reduce(hit_times(local, origin, rays), axis=1, initial=1.0)
    again = np.minimum.reduce(hit_times(reach, origin, rays), axis=1, initial=1.0)
    inside = np.all(np.abs(rays * first[:, None] + origin - center) <= half, axis=1)
    expected = np.where((first < 1.0) & inside, first, again)
    # A beam stopping right on the widened rectangle's edge may fall either side.
    edge = np.any(np.abs(np.abs(rays * first[:, None] + origin - center) - half) < _TIE, axis=1)
    np.testing.assert_allclose(got[~edge], expected[~edge], rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(0, 6), st.integers(1, 10), st.integers(0, 6))
def test_sight_lines_match_the_slab_test(seed, walls, objects, door_points):
    rng = np.random.default_rng(seed)
    local, reach = _boxes(rng, walls, objects), _boxes(rng, walls + 2, objects + 4)
    origin = rng.uniform(0.0, 8.0, 2)
    # Footprint points lie inside their own box: the box centres, here.
    n_local, n_far = objects, objects + 4
    points = np.concatenate([local.center[walls:], reach.center[walls + 2 :]])
    targets = np.concatenate([points, rng.uniform(0.0, 8.0, (door_points, 2))])
    n_points = n_local + n_far
    local_idx = np.arange(n_local)
    local_col = walls + np.arange(n_local)
    far = n_local + np.arange(n_far)
    far_col = walls + 2 + np.arange(n_far)
    # Cast every far point: the robot stands outside ``rect``.
    rect = np.array((20.0, 20.0, 21.0, 21.0))
    got = sight_clear(
        local.cast,
        local.n_walls,
        reach.cast,
        float(origin[0]),
        float(origin[1]),
        targets,
        local_idx,
        local_col,
        n_points,
        far,
        far_col,
        np.zeros(n_far, dtype=bool),
        np.zeros((0, 4)),
        rect,
    )
    rel = targets - origin
    tt = hit_times(local, origin, rel[local_idx])
    ok = _first_unambiguous(tt)
    assert np.array_equal(got[local_idx][ok], (tt.argmin(axis=1) == local_col)[ok])
    tf = hit_times(reach, origin, rel[far])
    ok = _first_unambiguous(tf)
    assert np.array_equal(got[far][ok], (tf.argmin(axis=1) == far_col)[ok])
    if door_points:
        tw = hit_times(local, origin, rel[n_points:])[:, :walls]
        wall_min = tw.min(axis=1, initial=1.0)
        ok = np.abs(wall_min - 1.0) > _TIE
        assert np.array_equal(got[n_points:][ok], (wall_min >= 1.0)[ok])


def test_far_points_behind_a_wall_are_not_cast_from_inside_the_room():
    # A 4 m room with one opening on its east wall from y = 1.5 to y = 2.5.
    rect = np.array((0.0, 0.0, 4.0, 4.0))
    openings = np.array([[4.0, 1.5, 4.0, 2.5]])
    targets = np.array([[6.0, 2.0], [6.0, 3.8], [-1.0, 2.0]])
    far = np.arange(3)
    never = np.zeros(3, dtype=bool)
    inside = far_cast(openings, never, rect, 2.0, 2.0, targets, far)
    assert inside.tolist() == [True, False, False]
    # A point whose box reaches into the room is always cast; outside the room, all.
    always = np.array([False, False, True])
    assert far_cast(openings, always, rect, 2.0, 2.0, targets, far).tolist() == [
        True,
        False,
        True,
    ]
    assert far_cast(openings, never, rect, 5.0, 2.0, targets, far).all()


@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(1, 12), st.floats(-np.pi, np.pi))
def test_camera_groups_match_the_field_of_view_test(seed, groups, heading):
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 6, groups)
    starts = np.r_[0, np.cumsum(sizes)[:-1]].astype(np.int64)
    targets = rng.uniform(-6.0, 6.0, (int(sizes.sum()), 2))
    clear = rng.random(len(targets)) < 0.7
    offsets = np.array([0.6, -0.6, 0.0])
    axes = np.array([np.cos(offsets), np.sin(offsets)])
    axis_cos = np.cos(np.array([0.6, 0.6, 0.8]))
    axis_range = np.array([4.0, 4.0, 5.0])
    ct, st_ = float(np.cos(heading)), float(np.sin(heading))
    got = camera_groups(targets, 0.0, 0.0, ct, st_, axes, axis_cos, axis_range, clear, starts)
    world_axes = np.array(((ct, -st_), (st_, ct))) @ axes
    dist = np.hypot(targets[:, 0], targets[:, 1])[:, None]
    margin = targets @ world_axes - dist * axis_cos
    vis = (margin >= 0) & (dist <= axis_range) & clear[:, None]
    expected = np.logical_or.reduceat(vis, starts, axis=0)
    # Points on a field-of-view edge may round either way.
    edge = np.logical_or.reduceat(np.abs(margin) < _TIE, starts, axis=0)
    assert np.array_equal(got[~edge], expected[~edge])
