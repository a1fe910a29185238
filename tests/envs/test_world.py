"""The world: walls with door gaps, physics that cannot tunnel, behaviors' results,
determinism, pickling and the configuration."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from wrra.envs.config import WorldConfig
from wrra.envs.hlc import Controller
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.world import World
from wrra.errors import ConfigError
from wrra.perception.detections import Outcome


def two_rooms(start=(2.0, 2.0, 0.0), objects=()) -> HouseLayout:
    """Rooms a = [0,4]x[0,4] and b = [4,8]x[0,4], door d1 at (4, 2), 0.9 m wide."""
    return HouseLayout(
        "two",
        (Room("a", "LivingRoom", Rect(0, 0, 4, 4)), Room("b", "Kitchen", Rect(4, 0, 8, 4))),
        (Door("d1", ("a", "b"), (4.0, 2.0), 0.9),),
        tuple(objects),
        Start("a", start),
        "Kitchen",
    )


SOFA = HouseObject("sofa1", "Sofa", "a", (1.0, 3.3, 0.0), (1.6, 0.7))
STOVE = HouseObject("stove1", "Stove", "b", (7.0, 3.4, 0.0), (0.6, 0.6))


def test_walls_are_merged_and_the_door_gap_leaves_its_width_clear():
    world = World(two_rooms())
    segs = {tuple(round(v, 9) for v in s) for s in world.geometry.walls}
    # The shared wall x=4 appears once, cut by 0.9 m plus the two 0.05 m rounded ends.
    assert segs == {
        (0.0, 0.0, 0.0, 4.0),
        (8.0, 0.0, 8.0, 4.0),
        (0.0, 0.0, 8.0, 0.0),
        (0.0, 4.0, 8.0, 4.0),
        (4.0, 0.0, 4.0, 1.5),
        (4.0, 2.5, 4.0, 4.0),
    }
    shapes = world.space.shapes
    assert sum(1 for s in shapes if type(s).__name__ == "Segment") == 6
    assert all(s.radius == pytest.approx(0.05) for s in shapes if type(s).__name__ == "Segment")


def test_driving_into_a_wall_at_full_speed_never_tunnels():
    world = World(two_rooms(start=(3.0, 1.0, 0.0)))
    xs = []
    for _ in range(200):
        world.tick(5.0, 0.0)  # asks for far more than the limit
        xs.append(world.pose.x)
    # The disc (0.25) stops at the wall's face (4 - 0.05); it never reaches the centre line.
    assert max(xs) < 4.0 - 0.25
    assert xs[-1] == pytest.approx(4.0 - 0.05 - 0.25, abs=0.01)
    assert world.current_room() == "a"
    assert world.velocity[0] == pytest.approx(0.6)  # the command is clipped to the limit


def test_acceleration_is_bounded():
    cfg = WorldConfig()
    world = World(two_rooms(), cfg)
    world.tick(0.6, 1.5)
    v, w = world.velocity
    assert v == pytest.approx(cfg.max_linear_accel_mps2 * cfg.dt_s)
    assert w == pytest.approx(cfg.max_angular_accel_radps2 * cfg.dt_s)


def test_go_to_door_and_pass_it_report_the_crossing_and_split_objects():
    world = World(two_rooms(start=(2.0, 2.0, 0.0), objects=(SOFA, STOVE)))
    robot = Controller(world)
    found = robot.find_door()
    assert found.succeeded and found.ticks == 0  # d1 is straight ahead
    went = robot.go_to_door("d1")
    assert went.succeeded and went.percept.at_door == "d1"
    assert went.crossed_door is None and went.objects_seen_before_crossing == ()
    pose = world.pose
    assert math.hypot(pose.x - 3.3, pose.y - 2.0) <= 0.25
    passed = robot.pass_door("d1")
    assert passed.succeeded and passed.crossed_door == "d1"
    assert world.current_room() == "b"
    assert world.pose.x == pytest.approx(4.9, abs=0.06)
    assert {o.object_id for o in passed.objects_seen} == {"stove1"}
    assert passed.seconds == pytest.approx(passed.ticks * world.config.dt_s)
    assert passed.path_length == pytest.approx(1.6, abs=0.1)


def test_counters_accumulate_over_behaviors():
    world = World(two_rooms(objects=(SOFA,)))
    robot = Controller(world)
    results = [robot.explore(), robot.go_to_door("d1"), robot.pass_door("d1")]
    assert world.total_ticks == sum(r.ticks for r in results)
    assert world.sim_time == pytest.approx(world.total_ticks * world.config.dt_s)
    assert world.path_length == pytest.approx(sum(r.path_length for r in results))
    assert len(world.trajectory) == world.total_ticks + 1


def test_a_behavior_stops_at_its_tick_limit():
    cfg = WorldConfig(explore_max_ticks=7)
    result = Controller(World(two_rooms(), cfg)).explore()
    assert result.outcome is Outcome.TIMED_OUT
    assert result.ticks == 7


def test_same_seed_same_trajectory_with_noise():
    cfg = WorldConfig(
        detection_probability=0.7,
        false_detection_rate=0.5,
        range_noise_m=0.1,
        odometer_noise_m=0.02,
    )
    runs = []
    for _ in range(2):
        world = World(two_rooms(objects=(SOFA, STOVE)), cfg, rng=np.random.default_rng(5))
        robot = Controller(world)
        res = [robot.explore(), robot.find_door(), robot.go_to_door("d1"), robot.pass_door("d1")]
        runs.append((world.trajectory, [(r.outcome, r.ticks, r.objects_seen) for r in res]))
    assert runs[0] == runs[1]


def test_pickled_world_continues_exactly():
    world = World(two_rooms(objects=(SOFA, STOVE)), rng=np.random.default_rng(3))
    robot = Controller(world)
    robot.explore()
    copy_robot = pickle.loads(pickle.dumps(robot))
    copy = copy_robot.robot
    a = [robot.go_to_door("d1"), robot.pass_door("d1"), robot.explore()]
    b = [copy_robot.go_to_door("d1"), copy_robot.pass_door("d1"), copy_robot.explore()]
    assert world.trajectory == copy.trajectory
    assert [(r.outcome, r.ticks, r.path_length, r.objects_seen) for r in a] == [
        (r.outcome, r.ticks, r.path_length, r.objects_seen) for r in b
    ]


def test_pickled_world_in_contact_continues_exactly():
    world = World(two_rooms(start=(3.0, 1.0, 0.2)))
    for _ in range(40):  # pressing against the wall: contacts are cached in the space
        world.tick(0.6, 0.0)
    copy = pickle.loads(pickle.dumps(world))
    for w in (world, copy):
        for _ in range(30):
            w.tick(0.6, 0.3)
    assert world.trajectory == copy.trajectory
    assert world.pose == copy.pose


def test_world_rejects_bad_arguments():
    with pytest.raises(TypeError, match="HouseLayout"):
        World({"rooms": []})  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="WorldConfig"):
        World(two_rooms(), {"dt_s": 0.1})  # type: ignore[arg-type]


# -- config -------------------------------------------------------------------------


def test_config_names_an_unknown_field():
    with pytest.raises(
        ConfigError, match=r"unknown field 'laser_beam' \(did you mean 'laser_beams'\?\)"
    ):
        WorldConfig.from_dict({"laser_beam": 10})
    with pytest.raises(ConfigError, match="unknown field 'colour'"):
        WorldConfig().replace(colour="red")


@pytest.mark.parametrize(
    ("field", "value", "text"),
    [
        ("dt_s", 0.0, "WorldConfig.dt_s: expected a value > 0"),
        ("detection_probability", 1.5, "WorldConfig.detection_probability: expected a value in"),
        ("laser_beams", 2.5, "WorldConfig.laser_beams: expected an integer"),
        ("substeps", 0, "WorldConfig.substeps: expected a value >= 1"),
        ("range_noise_m", -0.1, "WorldConfig.range_noise_m: expected a value >= 0"),
        ("laser_rate_hz", 100.0, "WorldConfig.laser_rate_hz: 100.0 Hz is faster than"),
        ("object_camera_offsets_rad", (), "object_camera_offsets_rad: expected at least one"),
        ("max_linear_speed_mps", "fast", "expected a number"),
    ],
)
def test_config_rejects_out_of_range_values(field, value, text):
    with pytest.raises(ConfigError, match=text.replace("(", r"\(").replace(")", r"\)")):
        WorldConfig.from_dict({field: value})


def test_config_round_trips_and_stays_frozen():
    cfg = WorldConfig.from_dict({"object_camera_offsets_rad": [0.5, -0.5], "laser_beams": 31})
    assert cfg.object_camera_offsets_rad == (0.5, -0.5)
    assert WorldConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.replace(laser_beams=45) == WorldConfig(object_camera_offsets_rad=(0.5, -0.5))
    with pytest.raises(AttributeError):
        cfg.dt_s = 1.0  # type: ignore[misc]
    # 10/3 Hz at 20 Hz ticks is every 6th tick.
    assert WorldConfig().period_ticks(10.0 / 3.0) == 6


def test_the_public_body_access_gives_the_same_trajectory(monkeypatch):
    """World reads the body through pymunk's cffi binding when it can; without it
    (another pymunk) the public properties give the same physics."""
    import builtins

    real_import = builtins.__import__

    def no_cffi(name, *args, **kwargs):
        if name == "pymunk._chipmunk_cffi":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    runs = []
    for patched in (False, True):
        if patched:
            monkeypatch.setattr(builtins, "__import__", no_cffi)
        world = World(two_rooms(start=(3.0, 1.0, 0.2)))
        for k in range(120):
            world.tick(0.6, 0.8 if k % 30 < 15 else -0.8)
        runs.append(world.trajectory)
    assert runs[0] == runs[1]
