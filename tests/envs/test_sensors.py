"""Sensors: fields of view, ranges, occlusion by walls and furniture, the laser against
hand-computed distances, rates and noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wrra.envs.config import WorldConfig
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.raycast import far_cast
from wrra.envs.sensors import SensorSuite
from wrra.envs.world import World
from wrra.errors import ConfigError


def layout(objects=(), start=(2.0, 2.0, 0.0), width=4.0) -> HouseLayout:
    """Rooms a = [0,4]x[0,4] and b = [4,4+width]x[0,4] joined by door d1 at (4, 2)."""
    return HouseLayout(
        "sensors",
        (
            Room("a", "LivingRoom", Rect(0, 0, 4, 4)),
            Room("b", "Kitchen", Rect(4, 0, 4 + width, 4)),
        ),
        (Door("d1", ("a", "b"), (4.0, 2.0), 0.9),),
        tuple(objects),
        Start("a", start),
        "Kitchen",
    )


def box(oid, room, x, y, w=0.4, d=0.4, cls="Chair", theta=0.0) -> HouseObject:
    return HouseObject(oid, cls, room, (x, y, theta), (w, d))


def seen(world: World) -> set[str]:
    return {o.object_id for o in world.sense().objects}


def test_laser_reads_hand_computed_wall_distances():
    world = World(layout(start=(2.0, 1.0, math.pi / 2)))
    laser = world.sense().laser
    assert laser.shape == (45,)
    # Beams span [-pi/2, pi/2]: the middle one looks up (+y) at the wall face y = 3.95,
    # the first one looks along +x at the wall x = 4 (face 3.95, below the door gap).
    assert laser[22] == pytest.approx(3.95 - 1.0)
    assert laser[0] == pytest.approx(3.95 - 2.0)
    assert laser[44] == pytest.approx(2.0 - 0.05)  # along -x to the wall x = 0


def test_laser_passes_the_door_gap_and_stops_at_its_range():
    world = World(layout(start=(2.0, 2.0, 0.0)))
    laser = world.sense().laser
    assert laser[22] == pytest.approx(world.config.laser_range_m)  # far wall is 5.95 m away
    world = World(layout(start=(2.0, 2.0, 0.0)), WorldConfig(laser_range_m=8.0))
    assert world.sense().laser[22] == pytest.approx(7.95 - 2.0)


def test_laser_noise_is_on_returns_only():
    # Through the door gap the middle beam hits nothing within range: a scanner reports
    # no return there, however noisy its ranges are.
    world = World(layout(start=(2.0, 2.0, 0.0)), WorldConfig(laser_noise_m=0.05))
    scans = np.array([world.sense().laser for _ in range(40)])
    assert (scans[:, 22] == world.config.laser_range_m).all()
    # The first beam hits the wall x = 4 below the gap (3.95 - 2 m): noisy returns.
    assert scans[:, 0].std() > 0.02
    assert abs(scans[:, 0].mean() - 1.95) < 0.03


def test_laser_hits_a_rotated_object():
    # A 1 x 0.2 board turned by 90 degrees stands across the beam at x = 3.
    board = box("b1", "a", 3.0, 2.0, w=1.0, d=0.2, theta=math.pi / 2)
    laser = World(layout([board])).sense().laser
    assert laser[22] == pytest.approx(3.0 - 0.1 - 2.0)


def test_door_camera_sees_only_doors_in_its_field_of_view():
    ahead = World(layout(start=(2.0, 2.0, 0.0))).sense()
    assert ahead.door_ids == ("d1",)
    door = ahead.doors[0]
    assert door.range == pytest.approx(2.0) and door.bearing == pytest.approx(0.0)
    # At 40 degrees the gap's near edge is inside the door camera's +-45 degrees, at 60
    # degrees (0.13 rad off for the nearest marker) all of it is outside.
    assert World(layout(start=(2.0, 2.0, math.radians(40)))).sense().door_ids == ("d1",)
    assert World(layout(start=(2.0, 2.0, math.radians(60)))).sense().doors == ()
    assert World(layout(start=(2.0, 2.0, math.pi))).sense().doors == ()


def test_door_camera_reports_only_doors_of_the_current_room():
    # From room b looking away from d1 there is nothing; looking at it, d1 (b's door too).
    two = HouseLayout(
        "three",
        (
            Room("a", "LivingRoom", Rect(0, 0, 4, 4)),
            Room("b", "Kitchen", Rect(4, 0, 8, 4)),
            Room("c", "Hallway", Rect(8, 0, 12, 4)),
        ),
        (Door("d1", ("a", "b"), (4.0, 2.0), 0.9), Door("d2", ("b", "c"), (8.0, 2.0), 0.9)),
        (),
        Start("a", (2.0, 2.0, 0.0)),
        "Kitchen",
    )
    # d2 lies straight ahead and in range, seen through d1, but it is not a door of a.
    assert World(two, WorldConfig(door_camera_range_m=10.0)).sense().door_ids == ("d1",)


def test_walls_hide_objects_and_door_gaps_show_them():
    behind_wall = box("hidden", "b", 6.0, 3.5)
    through_door = box("visible", "b", 6.0, 2.0)
    assert seen(World(layout([behind_wall, through_door]))) == {"visible"}


def test_object_cameras_report_objects_of_other_rooms_in_line_of_sight():
    here = box("here", "a", 3.0, 3.0, w=0.3, d=0.3)
    through_door = box("there", "b", 6.0, 2.0)
    assert seen(World(layout([here, through_door]))) == {"here", "there"}
    with pytest.raises(ConfigError, match="unknown field 'object_cameras_see_other_rooms'"):
        WorldConfig.from_dict({"object_cameras_see_other_rooms": True})


def test_door_detections_carry_the_markers_face_and_width():
    world = World(layout(start=(2.0, 1.0, 0.3)))
    (door,) = world.sense().doors
    assert door.width == pytest.approx(0.9)
    # The wall is x = 4 and the robot west of it: the marker faces -x (pi in the map).
    assert door.facing == pytest.approx(math.pi - 0.3)
    assert door.origin == world.pose


def test_objects_hide_objects():
    front = box("front", "a", 2.6, 2.0, w=0.4, d=0.6)
    back = box("back", "a", 3.4, 2.0, w=0.2, d=0.2)
    assert seen(World(layout([front, back], start=(1.0, 2.0, 0.0)))) == {"front"}
    # Moved sideways, the small box is in sight again.
    moved = box("back", "a", 3.4, 3.0, w=0.2, d=0.2)
    assert seen(World(layout([front, moved], start=(1.0, 2.0, 0.0)))) == {"front", "back"}


def test_object_cameras_field_of_view_and_range():
    behind = box("behind", "a", 0.6, 2.0)
    assert seen(World(layout([behind], start=(2.0, 2.0, 0.0)))) == set()
    # Both cameras look +-0.35 rad with +-35 degrees each: 1.5 rad to the left is outside.
    left = box("left", "a", 2.0 + 1.5 * math.cos(1.5), 2.0 + 1.5 * math.sin(1.5))
    assert seen(World(layout([left], start=(2.0, 2.0, 0.0)))) == set()
    near = box("near", "b", 6.9, 2.0)
    far = box("far", "b", 9.5, 2.0)
    result = World(layout([near, far], start=(1.0, 2.0, 0.0), width=6.0)).sense()
    # near is 5.9 m away, far 8.5 m: beyond the 6 m range.
    assert {o.object_id for o in result.objects} == {"near"}


def test_detection_fields_and_camera_names():
    obj = box("chair1", "a", 3.0, 2.0 + math.tan(0.5))
    det = World(layout([obj])).sense().objects[0]
    assert det.object_class == "Chair" and det.camera == "object_left"
    assert det.bearing == pytest.approx(0.5)
    assert det.range == pytest.approx(1.0 / math.cos(0.5))


def test_sensors_run_at_their_rates():
    world = World(layout([box("c1", "a", 3.0, 2.0)], start=(2.0, 2.0, 0.0)))
    period = world.config.period_ticks(world.config.object_camera_rate_hz)
    frames = [world.tick(0.0, 0.0) for _ in range(3 * period)]
    assert [i + 1 for i, f in enumerate(frames) if f] == [period, 2 * period, 3 * period]


def test_without_detections_nothing_is_reported():
    cfg = WorldConfig(detection_probability=0.0)
    percept = World(layout([box("c1", "a", 3.0, 2.0)]), cfg).sense()
    assert percept.objects == () and percept.doors == ()


def test_false_detections_use_the_given_classes_and_fresh_ids():
    cfg = WorldConfig(false_detection_rate=3.0, false_detection_classes=("Toaster", "Bathtub"))
    world = World(layout(), cfg, rng=np.random.default_rng(1))
    dets = [d for _ in range(5) for d in world.sense().objects]
    assert dets, "a rate of 3 per frame over 5 frames gives detections"
    assert {d.object_class for d in dets} <= {"Toaster", "Bathtub"}
    ids = [d.object_id for d in dets]
    assert len(set(ids)) == len(ids) and all(i.startswith("false") for i in ids)
    half = cfg.object_camera_fov_rad / 2
    for d in dets:
        assert any(abs(d.bearing - off) <= half + 1e-9 for off in cfg.object_camera_offsets_rad)


def test_noise_spreads_ranges_around_the_truth():
    cfg = WorldConfig(range_noise_m=0.2, odometer_noise_m=0.1)
    world = World(layout([box("c1", "a", 3.0, 2.0)]), cfg, rng=np.random.default_rng(0))
    ranges, xs = [], []
    for _ in range(300):
        p = world.sense()
        ranges.append(p.objects[0].range)
        xs.append(p.pose.x)
    assert np.mean(ranges) == pytest.approx(1.0, abs=0.05)
    assert np.std(ranges) == pytest.approx(0.2, rel=0.2)
    # Standing still, the odometer does not drift and draws nothing.
    assert set(xs) == {2.0}
    assert world.pose.x == 2.0


def _suite(cfg: WorldConfig, **kwargs) -> SensorSuite:
    geometry = World(layout(), cfg).geometry
    return SensorSuite(cfg, geometry, (), **kwargs)


@pytest.mark.parametrize("metres", [1.0, 4.0])
def test_odometry_drifts_as_a_random_walk_of_the_distance_driven(metres):
    cfg = WorldConfig(odometer_noise_m=0.05)
    errors = []
    for trial in range(400):
        suite = _suite(cfg)
        rng = np.random.default_rng(trial)
        suite.odometer(0.5, 2.0, 0.0, rng)
        # Many small steps or one long one: the spread depends on the distance only.
        steps = 50 if trial % 2 else 1
        for k in range(1, steps + 1):
            reading = suite.odometer(0.5 + metres * k / steps, 2.0, 0.0, rng)
        errors.append((reading.x - (0.5 + metres), reading.y - 2.0))
    err = np.array(errors)
    assert np.abs(err.mean(axis=0)).max() < 0.02
    assert err[:, 0].std() == pytest.approx(0.05 * math.sqrt(metres), rel=0.15)
    assert err[:, 1].std() == pytest.approx(0.05 * math.sqrt(metres), rel=0.15)


def test_turning_drifts_the_odometer_heading():
    cfg = WorldConfig(odometer_turn_noise_rad=0.1)
    errors = []
    for trial in range(400):
        suite = _suite(cfg)
        rng = np.random.default_rng(trial)
        suite.odometer(2.0, 2.0, 0.0, rng)
        reading = suite.odometer(2.0, 2.0, 1.0, rng)
        errors.append(reading.theta - 1.0)
        assert (reading.x, reading.y) == (2.0, 2.0)  # a turn in place does not move it
    assert np.std(errors) == pytest.approx(0.1, rel=0.15)


def test_detections_are_stamped_with_the_odometer_reading():
    cfg = WorldConfig(odometer_noise_m=0.2)
    world = World(layout([box("c1", "a", 3.5, 2.0)], start=(1.0, 2.0, 0.0)), cfg)
    for _ in range(60):
        world.tick(0.3, 0.0)
    percept = world.sense()
    assert percept.objects[0].origin == percept.pose
    assert percept.pose != world.pose  # it drifted


# -- cheap sensing equals full sensing at the room's edges and in door gaps ---------


def _door_poses(layout_, geo, rng):
    """Poses in front of every door, in its gap and on its jambs, with the room they
    are in (each of the door's rooms whose closed rectangle holds the centre)."""
    poses = []
    for door in layout_.doors:
        dg = geo.doors[door.id]
        tx, ty = (0.0, 1.0) if dg.axis == "x" else (1.0, 0.0)
        for room in dg.rooms:
            nx, ny = dg.normal_into(room)
            for depth in (0.0, 0.03, 0.25, 0.6):
                for lateral in (-0.5, -0.3, 0.0, 0.3, 0.5):
                    x = dg.center[0] + nx * depth + tx * lateral * dg.width
                    y = dg.center[1] + ny * depth + ty * lateral * dg.width
                    if layout_.room(room).rect.contains(x, y):
                        poses.append((room, x, y, float(rng.uniform(-math.pi, math.pi))))
    return poses


def _assert_frames_equal(a, b, where):
    assert [(d.object_id, d.camera) for d in a.objects] == [
        (d.object_id, d.camera) for d in b.objects
    ], where
    for p, q in zip(a.objects, b.objects, strict=True):
        assert p.bearing == pytest.approx(q.bearing, abs=1e-9), where
        assert p.range == pytest.approx(q.range, abs=1e-9), where
    assert [d.door_id for d in a.doors] == [d.door_id for d in b.doors], where
    np.testing.assert_allclose(a.laser, b.laser, atol=1e-9, err_msg=str(where))


@pytest.mark.parametrize(
    ("family", "seed"), [("eval", 4), ("eval", 6), ("stress", 2), ("large", 1)]
)
def test_cheap_sensing_equals_full_sensing_in_door_gaps_and_at_edges(family, seed):
    from wrra.envs.generator import generate_layout

    house = generate_layout(seed, family=family)
    cfg = WorldConfig()
    geo = World(house, cfg).geometry
    cheap = SensorSuite(cfg, geo, ())
    full = SensorSuite(cfg, geo, (), full=True)
    rng = np.random.default_rng(seed)
    poses = _door_poses(house, geo, rng)
    for room in house.rooms:
        r = room.rect
        for _ in range(4):  # random, and hugging the edges (inside the wall's zone)
            poses.append(
                (room.id, rng.uniform(r.x0, r.x1), rng.uniform(r.y0, r.y1), rng.uniform(-3, 3))
            )
            poses.append((room.id, r.x0 + 0.02, rng.uniform(r.y0, r.y1), rng.uniform(-3, 3)))
            poses.append((room.id, rng.uniform(r.x0, r.x1), r.y1 - 0.02, rng.uniform(-3, 3)))
    seen_far = 0
    for where in poses:
        room, x, y, th = where
        view = geo.view(room)
        kw = {"laser": True, "objects": True, "doors": True, "false_ids": [0]}
        a = cheap.read(view, x, y, th, rng, **kw)
        b = full.read(view, x, y, th, rng, **kw)
        _assert_frames_equal(a, b, where)
        seen_far += sum(geo.objects[geo.object_index[d.object_id]].room != room for d in a.objects)
    assert seen_far > 0  # sight lines through door gaps were part of the comparison


def test_sight_lines_through_walls_are_not_cast():
    # Room a's objects seen from room b: only those in the door's angle are candidates.
    objs = [box("n", "a", 1.0, 3.5), box("s", "a", 1.0, 0.5), box("m", "a", 2.0, 2.0)]
    world = World(layout(objs, start=(6.0, 2.0, math.pi)))
    geo = world.geometry
    suite = SensorSuite(world.config, geo, ())
    view = geo.view("b")
    vi = suite._index(view)
    suite.read(
        view,
        6.0,
        2.0,
        math.pi,
        np.random.default_rng(0),
        laser=False,
        objects=True,
        doors=True,
        false_ids=[0],
    )
    cast = far_cast(vi.openings, vi.far_always, vi.rect, 6.0, 2.0, view.targets, vi.far)
    owners = {geo.objects[k].id for k in view.point_owner[vi.far[cast]]}
    assert owners == {"m"}
    assert {o.object_id for o in world.sense().objects} == {"m"}
