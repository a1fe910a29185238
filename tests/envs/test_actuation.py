"""Behaviors through the HLC and LLC: findDoor, exploration, goToDoor and passing a
door, their failures, and planning around furniture."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wrra.envs.config import WorldConfig
from wrra.envs.geometry import point_box_distance
from wrra.envs.hlc import Controller
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.world import World
from wrra.perception.detections import Outcome


def house(objects=(), start=(2.0, 2.0, math.pi), big=False) -> HouseLayout:
    """Room a = [0,4]x[0,4] (or [0,6]x[0,6]) with doors d1 (to b, east) and d2 (to c,
    north)."""
    s = 6.0 if big else 4.0
    return HouseLayout(
        "act",
        (
            Room("a", "LivingRoom", Rect(0, 0, s, s)),
            Room("b", "Kitchen", Rect(s, 0, s + 4, s)),
            Room("c", "BedRoom", Rect(0, s, s, s + 3)),
        ),
        (Door("d1", ("a", "b"), (s, 1.0), 0.9), Door("d2", ("a", "c"), (s - 1.0, s), 0.9)),
        tuple(objects),
        Start("a", start),
        "Kitchen",
    )


def test_find_door_turns_until_a_door_not_ignored_is_seen():
    world = World(house(start=(2.0, 2.0, math.pi)))  # facing away from both doors
    robot = Controller(world)
    first = robot.find_door()
    assert first.succeeded and 0 < first.ticks < world.config.find_door_max_ticks
    assert first.percept.door_ids
    d = first.percept.door_ids[0]
    second = robot.find_door(ignore=frozenset({d}))
    assert second.succeeded
    assert set(second.percept.door_ids) - {d}


def test_find_door_fails_when_every_door_is_ignored():
    world = World(house(start=(2.0, 2.0, math.pi)))
    robot = Controller(world)
    result = robot.find_door(ignore=frozenset({"d1", "d2"}))
    assert result.outcome is Outcome.FAILED
    assert world.current_room() == "a"
    # Two full turns (the second from the room centre) at <= 1.5 rad/s take >= 8.4 s.
    assert result.seconds >= 2 * 2 * math.pi / world.config.max_angular_speed_radps


def test_explore_turns_a_full_turn_and_reports_what_it_saw():
    objs = (
        HouseObject("sofa1", "Sofa", "a", (0.8, 3.3, 0.0), (1.4, 0.6)),
        HouseObject("tv1", "Television", "a", (3.5, 0.4, 0.0), (0.6, 0.3)),
    )
    world = World(house(objs))
    robot = Controller(world)
    start = world.pose.theta
    result = robot.explore()
    assert result.succeeded
    assert {o.object_id for o in result.objects_seen} == {"sofa1", "tv1"}
    assert result.path_length == pytest.approx(0.0, abs=1e-9)  # 4 m room: turns in place
    assert abs(math.remainder(world.pose.theta - start, 2 * math.pi)) < 0.15


def test_explore_fails_in_an_empty_room_and_visits_the_centre_of_a_large_one():
    world = World(house(big=True, start=(1.0, 1.0, 0.0)))
    robot = Controller(world)
    result = robot.explore()
    assert result.outcome is Outcome.FAILED and result.objects_seen == ()
    assert math.hypot(world.pose.x - 3.0, world.pose.y - 3.0) < 0.15
    assert result.path_length == pytest.approx(math.hypot(2.0, 2.0), abs=0.1)


def test_go_to_door_needs_a_known_door_and_reaches_its_front():
    world = World(house(start=(2.0, 2.0, math.pi)))
    robot = Controller(world)
    unknown = robot.go_to_door("d1")
    assert unknown.outcome is Outcome.FAILED and unknown.ticks == 0
    assert "neither in view nor known" in unknown.message
    robot.find_door(ignore=frozenset({"d2"}))
    went = robot.go_to_door("d1")
    assert went.succeeded and went.percept.at_door == "d1"
    assert math.hypot(world.pose.x - 3.3, world.pose.y - 1.0) < world.config.at_door_distance_m
    # Facing the door: heading towards +x.
    assert abs(world.pose.theta) < world.config.at_door_heading_rad


def test_pass_door_needs_the_robot_at_its_front():
    world = World(house(start=(2.0, 2.0, 0.0)))
    robot = Controller(world)
    assert robot.pass_door("d1").outcome is Outcome.FAILED
    assert robot.pass_door("nope").outcome is Outcome.FAILED
    robot.go_to_door("d1")
    result = robot.pass_door("d1")
    assert result.succeeded and world.current_room() == "b"
    assert world.pose.x == pytest.approx(4.9, abs=0.06)
    assert abs(world.pose.theta) < 0.1  # facing into b


def test_only_pass_door_changes_rooms():
    world = World(house(start=(2.0, 2.0, 0.0)))
    robot = Controller(world)
    for behave in (robot.find_door, robot.explore, lambda: robot.go_to_door("d1")):
        behave()
        assert world.current_room() == "a"


def test_a_blocked_straight_line_is_planned_around_the_furniture():
    table = HouseObject("table1", "Table", "a", (2.0, 1.0, 0.0), (0.8, 1.2))
    world = World(house([table], start=(0.8, 1.0, 0.0)))
    robot = Controller(world)
    # The first scan shows the table: the costmap plans around it.
    route = robot.place.plan((0.8, 1.0), (3.3, 1.0))
    assert route is not None and len(route) >= 2 and route[-1] == (3.3, 1.0)
    robot.find_door(ignore=frozenset({"d2"}))
    result = robot.go_to_door("d1")
    assert result.succeeded
    path = np.asarray(world.trajectory)
    boxes = np.array([[2.0, 1.0, 0.4, 0.6, 0.0]])
    # The disc (0.25 m) never touches the table.
    assert point_box_distance(path[:, 0], path[:, 1], boxes).min() > 0.25


def test_every_behavior_respects_its_own_bound():
    cfg = WorldConfig(
        find_door_max_ticks=9, explore_max_ticks=11, go_to_door_max_ticks=13, pass_door_max_ticks=4
    )
    world = World(house(start=(2.0, 2.0, 0.0)), cfg)
    robot = Controller(world)
    assert robot.find_door(ignore=frozenset({"d1", "d2"})).ticks == 9
    assert robot.explore().ticks == 11
    r = robot.go_to_door("d1")
    assert r.outcome is Outcome.TIMED_OUT and r.ticks == 13


def test_find_door_ends_facing_the_door_it_found_when_braking_turned_it_out_of_view():
    # Under a camera that reads a marker in half its frames, the turn that found a
    # door may brake past it; the behavior then turns back to it.
    fov = WorldConfig().door_camera_fov_rad
    found = 0
    for k in range(24):
        world = World(
            house(start=(2.0, 2.0, -math.pi + k * math.pi / 12)),
            WorldConfig(detection_probability=0.5),
            rng=np.random.default_rng(k),
        )
        result = Controller(world).find_door(ignore=frozenset({"d2"}))
        if not result.succeeded or result.ticks == 0:  # a door in view from the start
            continue
        found += 1
        pose = world.pose
        bearing = math.atan2(1.0 - pose.y, 4.0 - pose.x) - pose.theta
        assert abs(math.remainder(bearing, 2 * math.pi)) < fov / 2, k
    assert found >= 12
