"""Recovery as move_base has it, and every failure reason the behaviors report."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from houses import chicane_house, hallway_house, island_house, kitchen_house, two_doors

from wrra.baselines.agents import OracleAgent, run_episodes
from wrra.envs import hlc
from wrra.envs.config import WorldConfig
from wrra.envs.costmap import DoorEstimate, LocalMap
from wrra.envs.geometry import point_box_distance
from wrra.envs.hlc import FAILURES, Controller
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout import MIN_DOOR_WIDTH, HouseObject
from wrra.envs.world import World
from wrra.perception.detections import Outcome, Pose

# A box just east of the robot's start: the disc (0.25 m at x = 1.0) touches it.
WEDGE = HouseObject("box1", "Sideboard", "a", (1.65, 1.0, 0.0), (0.8, 1.4))


#: A drive too weak to move the robot (it still turns): every drive stalls.
STUCK = WorldConfig(drive_max_force_n=1e-3)


#: Four pieces of furniture around (1.5, 1.2) in room a of ``two_doors``: no way out.
PEN = (
    HouseObject("w1", "Sideboard", "a", (0.7, 1.2, 0.0), (0.2, 1.8)),
    HouseObject("w2", "Sideboard", "a", (2.3, 1.2, 0.0), (0.2, 1.8)),
    HouseObject("w3", "Sideboard", "a", (1.5, 2.0, 0.0), (1.4, 0.2)),
    HouseObject("w4", "Sideboard", "a", (1.5, 0.4, 0.0), (1.4, 0.2)),
)


def test_a_robot_wedged_against_furniture_gets_out():
    world = World(two_doors([WEDGE], start=(1.0, 1.0, 0.0)))
    robot = Controller(world)
    assert robot.find_door(ignore=frozenset({"d2"})).succeeded
    result = robot.go_to_door("d1")
    assert result.succeeded, result.message
    path = np.asarray(world.trajectory)
    boxes = np.array([[1.65, 1.0, 0.4, 0.7, 0.0]])
    assert point_box_distance(path[:, 0], path[:, 1], boxes).min() > 0.25 - 0.01


def test_recovery_backs_off_rotates_and_replans_in_that_order_then_fails_blocked():
    world = World(two_doors(start=(2.0, 2.0, 0.0)), STUCK)
    robot = Controller(world)
    result = robot.go_to_door("d1")
    assert result.outcome is Outcome.FAILED and result.failure == "blocked"
    steps = robot.last_motion.recoveries
    assert steps == ["back_off", "rotate", "replan"] * world.config.recovery_attempts
    assert len(robot.last_motion.routes) == world.config.recovery_attempts + 1


def test_a_blocked_attempt_is_not_repeated_from_the_same_pose():
    world = World(two_doors(start=(2.0, 2.0, 0.0)), STUCK)
    robot = Controller(world)
    first = robot.go_to_door("d1")
    assert first.failure == "blocked"
    first_routes = robot.last_motion.routes
    robot.go_to_door("d1")
    # The spots that blocked stay marked: every later plan goes another way.
    assert robot.last_motion.routes[0] not in first_routes
    assert len(set(first_routes)) == len(first_routes)


#: A low sideboard along the south wall; the robot at (2.0, 0.87) scrapes its top edge.
BESIDE = HouseObject("box2", "Sideboard", "a", (2.0, 0.45, 0.0), (1.0, 0.3))


@pytest.mark.parametrize(("objects", "marked"), [((BESIDE,), False), ((), True)])
def test_a_stall_is_marked_blocked_only_when_no_mapped_obstacle_explains_it(
    monkeypatch, objects, marked
):
    # Every drive stalls and the recoveries leave the robot where it is.
    monkeypatch.setattr(hlc, "drive", lambda m, way, stop=None: "stalled")
    monkeypatch.setattr(hlc, "back_off", lambda m, distance: None)
    monkeypatch.setattr(hlc, "full_turn", lambda m, stop=None: False)
    start = (2.0, 0.87, 0.0)  # facing d1, the sideboard (if there) beside the disc
    robot = Controller(World(two_doors(list(objects), start=start)))
    assert robot.go_to_door("d1").failure == "blocked"
    # Scraping along mapped furniture is no unseen obstacle: a mark ahead of the disc
    # could close the passage it is in.
    assert bool(robot.place.blocked) is marked


def test_every_failure_reason_is_reachable():
    reasons = {}

    def record(result):
        assert result.outcome is not Outcome.SUCCEEDED
        reasons[result.failure] = result

    # timeout: a tick limit too short for a turn.
    record(Controller(World(two_doors(), WorldConfig(explore_max_ticks=5))).explore())
    # blocked: the drive is too weak to move the robot.
    record(Controller(World(two_doors(start=(2.0, 2.0, 0.0)), STUCK)).go_to_door("d1"))
    # no_route: furniture pens the robot in.
    record(Controller(World(two_doors(PEN, start=(1.5, 1.2, 0.0)))).go_to_door("d1"))
    # not_visible: a door never seen here; not_at_door: seen, but far from its front.
    robot = Controller(World(two_doors(start=(2.0, 2.0, math.pi))))
    record(robot.go_to_door("d1"))
    robot = Controller(World(two_doors(start=(2.0, 2.0, 0.0))))
    record(robot.pass_door("d1"))
    # missed: the front is reached only within the goal tolerance, not the door's.
    cfg = WorldConfig(at_door_distance_m=0.01)
    record(Controller(World(two_doors(start=(2.0, 2.0, 0.0)), cfg)).go_to_door("d1"))
    # not_through: passing ends too close to the door to be beyond it.
    cfg = WorldConfig(pass_depth_m=0.1)
    robot = Controller(World(two_doors(start=(2.0, 2.0, 0.0)), cfg))
    assert robot.go_to_door("d1").succeeded
    record(robot.pass_door("d1"))
    # no_door: every door ignored; nothing_seen: an empty room.
    record(Controller(World(two_doors())).find_door(ignore=frozenset({"d1", "d2"})))
    record(Controller(World(two_doors())).explore())
    assert set(reasons) == set(FAILURES)
    assert reasons["timeout"].outcome is Outcome.TIMED_OUT
    assert all(r.message for r in reasons.values())


def test_failure_reasons_reach_the_env_info_and_are_documented():
    # Room a is empty; the kitchen holds an oven, so that the house is valid.
    oven = HouseObject("oven1", "Oven", "b", (7.5, 3.5, 0.0), (0.6, 0.6))
    env = HouseEnv(layout=two_doors([oven], start=(2.0, 2.0, 0.0)).validate())
    _, info = env.reset(seed=0)
    assert info["failure"] is None
    _, _, _, _, info = env.step("findDoor()")
    _, _, _, _, info = env.step("exploration()")
    assert info["outcome"] == "failed" and info["failure"] == "nothing_seen"
    for reason in FAILURES:
        assert f"``{reason}``" in HouseEnv.__doc__


def test_the_oracle_solves_the_long_kitchen_and_the_long_hallway():
    for layout in (kitchen_house(), hallway_house()):
        (record,) = run_episodes(HouseEnv(layout=layout), OracleAgent(), 1)
        assert record.success, layout.name


@pytest.mark.parametrize("preset", ["ideal", "realistic"])
def test_the_oracle_goes_round_a_table_that_fills_the_room(preset):
    env = HouseEnv(layout=island_house(), world_config=preset)
    records = run_episodes(env, OracleAgent(), 2, reset_seeds=[0, 1])
    assert all(r.success for r in records), [[str(a) for a in r.actions] for r in records]
    assert all("goToDoor(d2)" in map(str, r.actions) for r in records)


@pytest.mark.parametrize("preset", ["ideal", "realistic"])
def test_the_oracle_finds_the_door_that_shelves_hide(preset):
    env = HouseEnv(layout=chicane_house(), world_config=preset)
    records = run_episodes(env, OracleAgent(), 2, reset_seeds=[0, 1])
    assert all(r.success for r in records), [[str(a) for a in r.actions] for r in records]


def test_the_second_door_search_in_vain_looks_behind_the_furniture():
    world = World(chicane_house())
    robot = Controller(world)
    assert robot.find_door().succeeded  # d1, from the living room
    assert robot.go_to_door("d1").succeeded
    assert robot.pass_door("d1").succeeded
    assert robot.explore().succeeded
    first = robot.find_door(ignore=frozenset({"d1"}))
    assert first.failure == "no_door"
    assert not robot.place.hidden_searched and robot.place.no_door_failures == 1
    second = robot.find_door(ignore=frozenset({"d1"}))
    assert second.succeeded, second.message
    assert robot.place.hidden_searched
    assert "d2" in second.doors_seen


def test_the_oracle_passes_doors_of_the_smallest_valid_width():
    layout = kitchen_house()
    narrow = tuple(dataclasses.replace(d, width=MIN_DOOR_WIDTH) for d in layout.doors)
    layout = dataclasses.replace(layout, doors=narrow).validate()
    (record,) = run_episodes(HouseEnv(layout=layout), OracleAgent(), 1)
    assert record.success
    assert [str(a) for a in record.actions] == [
        "exploration()",
        "goToDoor(d1)",
        "goToNextPlace(p2)",
        "goToDoor(d2)",
        "goToNextPlace(p3)",
    ]


def test_exploring_the_long_hallway_sees_both_ends():
    world = World(hallway_house())
    result = Controller(world).explore()
    assert result.succeeded
    # Both ends of the hall; the sofa beyond the door may be glimpsed as well.
    assert {"plant1", "plant2", "rack1"} <= {o.object_id for o in result.objects_seen}


def test_the_oracle_solves_generated_houses_with_noisy_cameras_and_laser():
    noisy = {
        "range_noise_m": 0.1,
        "bearing_noise_rad": 0.03,
        "laser_noise_m": 0.02,
        "detection_probability": 0.8,
    }
    env = HouseEnv(family="eval", houses=50, world_config=noisy)
    records = run_episodes(env, OracleAgent(), 3, reset_seeds=[0, 1, 2])
    assert all(r.success for r in records)


# A phantom pen (hits of scans taken from poses the odometry has drifted from) round
# the robot at (2, 2), between it and door d1, where nothing stands: no way round it.
_SIDE = np.arange(1.0, 3.001, 0.05)
PHANTOM = np.concatenate(
    [
        np.stack([np.full_like(_SIDE, 3.0), _SIDE], 1),
        np.stack([np.full_like(_SIDE, 1.0), _SIDE], 1),
        np.stack([_SIDE, np.full_like(_SIDE, 1.0)], 1),
        np.stack([_SIDE, np.full_like(_SIDE, 3.0)], 1),
    ]
)


def test_phantom_obstacles_are_cleared_before_no_route():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))
    robot = Controller(world)
    robot.place.add_hits(PHANTOM)
    assert robot.place.plan((2.0, 2.0), (3.5, 1.0)) is None
    result = robot.go_to_door("d1")
    assert result.succeeded, result.message
    steps = robot.last_motion.recoveries
    # move_base's clear-costmap recovery: clear, turn so the laser maps the place
    # again, replan; once in the behavior.
    assert steps[:3] == ["clear_costmap", "rotate", "replan"]
    assert steps.count("clear_costmap") == 1
    assert robot.place.clearance_free((3.0, 1.0))


def test_a_real_obstacle_survives_the_clearing_and_fails_no_route():
    # Furniture pens the robot in: the laser maps it again after clearing.
    robot = Controller(World(two_doors(PEN, start=(1.5, 1.2, 0.0))))
    result = robot.go_to_door("d1")
    assert result.failure == "no_route"
    steps = robot.last_motion.recoveries
    # Cleared once in the behavior (bounded), then turned and replanned.
    assert steps.count("clear_costmap") == 1
    k = steps.index("clear_costmap")
    assert steps[k : k + 3] == ["clear_costmap", "rotate", "replan"]
    assert not robot.place.clearance_free((2.3, 1.2))


def test_clearing_keeps_blocked_spots_and_restarts_door_estimates():
    m = LocalMap(0.3)
    m.add_hits(PHANTOM)
    m.mark_blocked((1.0, 1.0))
    m.add_door("d1", (0.0, 0.0, 0.0), 0.0, 4.0)
    m.clear_obstacles()
    assert m.clearance_free((3.0, 2.0))
    assert not m.clearance_free((1.0, 1.0))
    assert m.doors["d1"].center == (4.0, 0.0)  # kept until a new detection ...
    m.add_door("d1", (0.0, 0.0, 0.0), 0.0, 3.0)
    assert m.doors["d1"].center == (3.0, 0.0)  # ... which replaces it


def test_a_door_estimate_follows_its_latest_detections():
    est = DoorEstimate()
    for _ in range(50):
        est.add(1.0, 0.0)
    for _ in range(30):
        est.add(2.0, 0.0)
    # A mean over all 80 would stay at 1.375: the moving average has nearly moved on.
    assert est.center[0] > 1.9


def test_the_map_moves_with_a_pose_correction():
    m = LocalMap(0.3)
    m.add_hits(np.array([[2.0, 0.0]]))
    m.add_door("d1", (0.0, 0.0, 0.0), 0.0, 3.0)
    m.looked_from.append((1.0, 0.0))
    # The estimate was corrected from (0, 0, 0) to (1, 1, pi / 2) for the same reading.
    m.move((0.0, 0.0, 0.0), (1.0, 1.0, math.pi / 2))
    np.testing.assert_allclose(m.points, [[1.0, 3.0]], atol=1e-9)
    np.testing.assert_allclose(m.doors["d1"].center, (1.0, 4.0), atol=1e-9)
    np.testing.assert_allclose(m.looked_from, [(1.0, 2.0)], atol=1e-9)
    assert not m.clearance_free((1.0, 3.0)) and m.clearance_free((2.0, 1.0))


def test_the_controller_moves_its_map_when_the_pose_source_is_corrected():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))
    offset = [0.0]

    def pose():
        p = world.odometer
        return Pose(p.x + offset[0], p.y, p.theta)

    robot = Controller(world, pose)
    robot.find_door(ignore=frozenset({"d2"}))
    before = robot.place.doors["d1"].center
    offset[0] = 0.5  # a door marker corrected the estimate between two behaviors
    # The next behavior starts from the corrected estimate (here it fails at once).
    assert robot.pass_door("d1").failure == "not_at_door"
    after = robot.place.doors["d1"].center
    assert after == pytest.approx((before[0] + 0.5, before[1]), abs=0.01)
    assert robot.go_to_door("d1").succeeded


def test_when_the_spots_that_blocked_close_every_way_they_are_forgotten():
    # Every drive stalls, so each attempt marks the spots ahead of the robot until
    # they close every way from it; the behavior then forgets them and tries again
    # instead of failing no_route from then on (the robot might yet get through).
    world = World(two_doors(start=(2.0, 2.0, 0.0)), STUCK)
    robot = Controller(world)
    failures, forgot = [], False
    for _ in range(8):
        failures.append(robot.go_to_door("d1").failure)
        forgot = forgot or "forget_blocked" in robot.last_motion.recoveries
        assert robot.last_motion.routes, failures
    assert forgot and "no_route" not in failures


class _JumpsAtTheDoor:
    """The odometer, until the robot drives past x = 3.3: from then on 0.25 m ahead
    and 0.08 m to the left of it, as after a correction at a door's marker."""

    def __init__(self, world: World) -> None:
        self.world, self.jumped = world, False

    def __call__(self) -> Pose:
        p = self.world.odometer
        self.jumped = self.jumped or p.x > 3.3
        dx, dy = (0.25, 0.08) if self.jumped else (0.0, 0.0)
        return Pose(p.x + dx, p.y + dy, p.theta)


def test_a_pass_that_backs_out_of_the_gap_crossed_nothing():
    # The narrowest door: with the estimate 8 cm aside the disc catches a jamb,
    # its estimate already past the wall line, and backs off into the room it left.
    layout = two_doors(start=(2.0, 1.0, 0.0))
    d1 = dataclasses.replace(layout.doors[0], width=MIN_DOOR_WIDTH)
    world = World(dataclasses.replace(layout, doors=(d1, layout.doors[1])))
    robot = Controller(world, pose=_JumpsAtTheDoor(world))
    assert robot.go_to_door("d1").succeeded
    before = robot.place
    result = robot.pass_door("d1")
    assert not result.succeeded
    assert "back_off" in robot.last_motion.recoveries
    assert world.current_room() == "a"
    assert result.crossed_door is None
    assert robot.place is before


def test_the_doors_are_barred_again_after_the_blocked_spots_are_forgotten():
    # Forgetting the blocked spots clears every sensed obstacle, the door bars
    # among them: the plan that follows must draw them again, or it may leave the
    # place through a door's gap.
    world = World(two_doors(start=(2.0, 2.0, 0.0)), STUCK)
    robot = Controller(world)
    for _ in range(8):
        robot.go_to_door("d1")
        if "forget_blocked" in robot.last_motion.recoveries:
            break
    assert "forget_blocked" in robot.last_motion.recoveries
    pts = robot.place.points
    # d1's gap, at x = 4 between y = 0.55 and 1.45, closed by its bar.
    in_gap = (np.abs(pts[:, 0] - 4.0) < 0.05) & (np.abs(pts[:, 1] - 1.0) < 0.3)
    assert in_gap.sum() >= 5
