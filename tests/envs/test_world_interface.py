"""The behaviors use the world only through the public robot interface: no layout, no
true pose, no private attribute; the import graph has no cycle; a failed behavior
keeps what it saw."""

from __future__ import annotations

import math

import grimp
import networkx as nx
import pytest
from houses import kitchen_house, two_doors

from wrra.envs.hlc import Controller
from wrra.envs.layout import HouseObject
from wrra.envs.robot import Robot
from wrra.envs.world import World
from wrra.perception.detections import Outcome, Pose

#: The members of the robot interface (the Robot protocol), and nothing else.
INTERFACE = frozenset(
    name for name in dir(Robot) if not name.startswith("_") and name not in dir(object)
)


class Guarded:
    """A world seen through the robot interface only: anything else raises."""

    def __init__(self, world: World) -> None:
        object.__setattr__(self, "_world", world)

    def __getattr__(self, name: str):
        if name not in INTERFACE:
            raise AssertionError(f"a behavior read World.{name}, outside the robot interface")
        return getattr(object.__getattribute__(self, "_world"), name)


def test_the_interface_is_sensors_a_velocity_command_and_a_tick():
    assert {"odometer", "laser", "objects", "doors", "tick", "velocity"} <= INTERFACE
    assert not INTERFACE & {"layout", "pose", "geometry", "current_room", "space", "trajectory"}


def test_the_guard_catches_a_read_of_the_layout_or_the_true_pose():
    guarded = Guarded(World(two_doors()))
    for name in ("layout", "pose", "current_room", "_room", "geometry"):
        with pytest.raises(AssertionError, match=f"World.{name}"):
            getattr(guarded, name)


def test_behaviors_run_through_the_interface_alone():
    layout = kitchen_house()
    world = World(layout)
    robot = Controller(Guarded(world))
    results = [
        robot.explore(),
        robot.find_door(),
        robot.go_to_door("d1"),
        robot.pass_door("d1"),
        robot.explore(),
        robot.go_to_door("d2"),
        robot.pass_door("d2"),
    ]
    assert [r.outcome for r in results] == [Outcome.SUCCEEDED] * len(results)
    assert world.current_room() == "bedroom"


def test_the_behaviors_steer_by_the_pose_source_handed_in():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))
    calls = []

    def believed() -> Pose:
        calls.append(world.total_ticks)
        return world.odometer

    robot = Controller(world, believed)
    result = robot.go_to_door("d1")
    assert result.succeeded
    # Read once per tick, after the tick: never a stale pose.
    assert set(range(1, world.total_ticks + 1)) <= set(calls)


def test_no_import_cycle_in_the_package():
    graph = grimp.build_graph("wrra", exclude_type_checking_imports=False)
    g = nx.DiGraph(
        (m, i) for m in graph.modules for i in graph.find_modules_directly_imported_by(m)
    )
    assert list(nx.simple_cycles(g)) == []


def test_a_failed_behavior_still_reports_the_doors_it_saw():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))  # an empty room: nothing to see
    result = Controller(world).explore()
    assert result.outcome is Outcome.FAILED and result.failure == "nothing_seen"
    assert result.doors_seen == ("d1", "d2")


def test_the_costmap_holds_what_the_laser_saw_not_the_layout():
    table = HouseObject("table1", "Table", "a", (2.0, 1.0, 0.0), (0.8, 1.2))
    robot = Controller(World(two_doors([table], start=(0.8, 1.0, 0.0))))
    # Facing the table, the laser sees its west face; nothing is known behind the robot.
    pts = robot.place.points
    assert ((abs(pts[:, 0] - 1.6) < 0.06) & (abs(pts[:, 1] - 1.0) < 0.5)).sum() >= 3
    assert not (pts[:, 0] < 0.7).any()
    robot.explore()
    # After a full turn the west wall is there too, at its face (0.05 m from its centre).
    west = robot.place.points[:, 0]
    assert math.isclose(west.min(), 0.05, abs_tol=0.06)
