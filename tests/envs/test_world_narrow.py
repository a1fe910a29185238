"""The behaviors in a house at the stress limits: a 1 m wide room, whose doors have
no front point ``door_front_m`` away that the disc fits in, behind a door at the
narrowest width."""

from __future__ import annotations

import math

from wrra.baselines.agents import OracleAgent
from wrra.envs.dimensions import MIN_DOOR_WIDTH
from wrra.envs.hlc import Controller
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.llc import Motion, drive
from wrra.envs.world import World


def narrow_house() -> HouseLayout:
    """Room a = [0,1]x[0,5] (1 m wide) with door d1 in its long side to b = [1,4]x[0,5];
    a sideboard along a's outer wall leaves a passage of ``MIN_DOOR_WIDTH`` between
    the start and the door."""
    inner = 0.05  # half the wall's thickness
    depth = 1.0 - 2 * inner - MIN_DOOR_WIDTH
    sideboard = HouseObject(
        "sideboard1", "Sideboard", "a", (inner + depth / 2, 3.8, 0.0), (depth, 0.6)
    )
    return HouseLayout(
        "narrow",
        (Room("a", "Hallway", Rect(0, 0, 1, 5)), Room("b", "Kitchen", Rect(1, 0, 4, 5))),
        (Door("d1", ("a", "b"), (1.0, 2.45), MIN_DOOR_WIDTH),),
        (sideboard,),
        Start("a", (0.6, 4.6, -math.pi / 2)),
        "Kitchen",
    )


def test_go_to_a_door_of_a_one_metre_room_stops_mid_room_and_passes():
    world = World(narrow_house())
    robot = Controller(world)
    assert robot.find_door().succeeded
    went = robot.go_to_door("d1")
    assert went.succeeded, went.message
    # Mid-room: the middle between the door's wall and the opposite wall's face.
    assert abs(world.pose.x - 0.475) < world.config.at_door_distance_m
    assert abs(world.pose.y - 2.45) < 0.1
    passed = robot.pass_door("d1")
    assert passed.succeeded, passed.message
    assert world.current_room() == "b"


def test_the_front_of_a_door_in_a_deep_room_is_door_front_m_away():
    layout = narrow_house()
    c = World(layout).config
    deep = HouseLayout(
        layout.name,
        layout.rooms,
        layout.doors,
        (),
        Start("b", (1.0 + c.door_front_m, 2.45, math.pi)),
        "Hallway",
    )
    assert World(deep).at_door() == "d1"
    beside = HouseLayout(
        layout.name,
        layout.rooms,
        layout.doors,
        (),
        Start("b", (1.0 + c.door_front_m + 0.3, 2.45, math.pi)),
        "Hallway",
    )
    assert World(beside).at_door() is None


def narrow_bedroom() -> HouseLayout:
    """A corridor [0,6.7]x[9,10] that runs on past the bedroom [2.9,4.4]x[0,9] below it
    (door d1 at its top), where a bed and a desk leave a passage just wider than
    ``MIN_DOOR_WIDTH`` across the room (the house of ``stress-12`` before its fix)."""
    return HouseLayout(
        "narrow-bedroom",
        (
            Room("hall", "Hallway", Rect(0.0, 9.0, 6.7, 10.0)),
            Room("bed", "BedRoom", Rect(2.9, 0.0, 4.4, 9.0)),
        ),
        (Door("d1", ("hall", "bed"), (3.65, 9.0), MIN_DOOR_WIDTH),),
        (
            HouseObject("desk1", "Desk", "bed", (4.02, 6.948, math.pi / 2), (1.2, 0.6)),
            HouseObject("bed1", "Bed", "bed", (3.04, 6.767, math.pi / 2), (2.0, 0.12)),
        ),
        Start("hall", (3.65, 9.5, -math.pi / 2)),
        "BedRoom",
    ).validate()


def test_exploring_past_a_tight_spot_never_leaves_the_place():
    world = World(narrow_bedroom())
    robot = Controller(world)
    assert robot.go_to_door("d1").succeeded
    assert robot.pass_door("d1").succeeded
    crossed = len(world.trajectory)
    result = robot.explore()
    assert result.succeeded, result.message
    # Unseen space counts as free: without the door's gap closed on the costmap, the
    # plan past the bed went out through d1 and round the bedroom's unseen wall.
    inside = [world.layout.room_at(x, y) for x, y in world.trajectory[crossed:]]
    assert {r.id for r in inside if r is not None} == {"bed"}
    assert {o.object_id for o in result.objects_seen} == {"desk1", "bed1"}


def test_a_drive_along_a_wall_the_disc_touches_is_not_stopped_by_it():
    """After a contact the disc touches the side wall of a 1 m wide room; the beams
    just ahead of its side see the wall a sliver inside its width. A drive that
    veers away from the wall must not take that wall for an obstacle ahead."""
    inner = 0.05  # half the wall's thickness
    radius = World(narrow_house()).config.robot_radius_m
    layout = HouseLayout(
        "wall-hug",
        (Room("a", "Hallway", Rect(0, 2, 1, 9)), Room("b", "Kitchen", Rect(0, 0, 3, 2))),
        (Door("d1", ("a", "b"), (0.5, 2.0), MIN_DOOR_WIDTH),),
        (),
        Start("a", (inner + radius, 6.0, -math.pi / 2 + 0.05)),
        "Kitchen",
    )
    world = World(layout)
    robot = Controller(world)
    m = Motion(world, robot.pose, robot.place, 2000)
    assert drive(m, ((0.36, 4.0),)) == "arrived"
    assert world.pose.y < 4.0 + world.config.goal_tolerance_m


def test_passing_into_a_one_metre_hallway_stops_before_the_door_across_it():
    """The hallway h = [0,4]x[4,5] has doors d1 (from s, below) and d2 (to n, above)
    face to face. The laser measures h's depth through d2's gap, so only the door
    camera shows where h ends: goToNextPlace stops mid-hallway, not in d2's gap."""
    layout = HouseLayout(
        "opposite-doors",
        (
            Room("s", "BathRoom", Rect(0, 0, 2, 4)),
            Room("h", "Hallway", Rect(0, 4, 4, 5)),
            Room("n", "BedRoom", Rect(0, 5, 2, 9)),
        ),
        (
            Door("d1", ("s", "h"), (1.0, 4.0), MIN_DOOR_WIDTH),
            Door("d2", ("h", "n"), (1.0, 5.0), MIN_DOOR_WIDTH),
        ),
        (
            HouseObject("sink1", "Sink", "s", (0.4, 0.3, 0.0), (0.6, 0.45)),
            HouseObject("rack1", "ShoeRack", "h", (3.5, 4.26, 0.0), (0.8, 0.35)),
            HouseObject("bed1", "Bed", "n", (1.0, 8.42, 0.0), (1.8, 1.0)),
        ),
        Start("s", (1.0, 2.0, math.pi / 2)),
        "BedRoom",
    ).validate()
    world = World(layout)
    robot = Controller(world)
    assert robot.find_door().succeeded
    assert robot.go_to_door("d1").succeeded
    passed = robot.pass_door("d1")
    assert passed.succeeded, passed.message
    assert world.current_room() == "h"
    assert abs(world.pose.y - 4.5) < 0.1  # the hallway's middle
    assert robot.explore().succeeded
    assert world.current_room() == "h"


def test_a_bed_that_hides_the_far_wall_is_in_the_room_it_stands_in():
    """The bed spans the bedroom's far wall, so the laser's extent of the room ends
    at the bed's face and the bed's centre lies half its depth beyond: the bed is
    still the bedroom's (the camera cannot see through the wall), and the oracle
    recognises the room."""
    layout = HouseLayout(
        "bed-hides-wall",
        (Room("h", "Hallway", Rect(0, 0, 3, 2)), Room("n", "BedRoom", Rect(0, 2, 2.5, 6.1))),
        (Door("d1", ("h", "n"), (1.05, 2.0), MIN_DOOR_WIDTH),),
        (
            HouseObject("rack1", "ShoeRack", "h", (2.5, 0.26, 0.0), (0.8, 0.35)),
            HouseObject("bed1", "Bed", "n", (1.25, 5.52, 0.0), (2.0, 1.0)),
        ),
        Start("h", (1.5, 1.0, math.pi / 2)),
        "BedRoom",
    ).validate()
    env = HouseEnv(layout=layout, max_behaviors=10)
    agent = OracleAgent()
    situation, info = env.reset(seed=0)
    done = False
    while not done:
        behavior = agent(env, situation, tuple(info["valid_behaviors"]))
        situation, _, terminated, truncated, info = env.step(behavior)
        done = terminated or truncated
    assert info["success"]
    assert "bed1" in dict(env.perception.objects())
