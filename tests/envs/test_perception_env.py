"""The env's perception: noise presets, beliefs in info, reset never terminal, no step
after the end."""

from __future__ import annotations

import math

import gymnasium
import pytest

import wrra  # noqa: F401  (registers the ids)
from wrra.baselines.agents import OracleAgent
from wrra.envs.config import NOISE_PRESETS, WorldConfig
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.registration import ENV_IDS
from wrra.errors import ConfigError

NOISE_FIELDS = (
    "false_detection_rate",
    "range_noise_m",
    "bearing_noise_rad",
    "laser_noise_m",
    "odometer_noise_m",
    "odometer_noise_rad",
    "odometer_turn_noise_rad",
)


def test_presets_are_valid_documented_and_ordered():
    configs = {name: WorldConfig.preset(name) for name in ("ideal", "realistic", "hard")}
    assert configs["ideal"] == WorldConfig()
    for name, fields in NOISE_PRESETS.items():
        for field, (value, source) in fields.items():
            assert getattr(configs[name], field) == value
            assert len(source) > 10, f"{name}.{field} has no source"
    for field in NOISE_FIELDS:
        values = [getattr(configs[n], field) for n in ("ideal", "realistic", "hard")]
        assert values[0] == 0 and values[0] < values[1] < values[2], field
    p = [configs[n].detection_probability for n in ("ideal", "realistic", "hard")]
    assert p[0] == 1.0 and p[0] > p[1] > p[2]


def test_bad_presets_and_overrides_are_errors():
    with pytest.raises(ConfigError, match="unknown preset 'noisy'"):
        WorldConfig.preset("noisy")
    with pytest.raises(ConfigError, match="unknown field 'range_noise'"):
        WorldConfig.preset("hard", range_noise=0.1)
    with pytest.raises(ConfigError, match="detection_probability"):
        WorldConfig.preset("hard", detection_probability=1.5)
    assert WorldConfig.preset("hard", range_noise_m=0.2).range_noise_m == 0.2


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("preset", ["ideal", "realistic", "hard"])
def test_every_env_id_accepts_a_preset(env_id, preset):
    env = gymnasium.make(env_id, world_config=WorldConfig.preset(preset)).unwrapped
    assert env.world_config == WorldConfig.preset(preset)
    situation, info = env.reset(seed=0)
    assert info["valid_behaviors"]
    assert set(info["atom_probabilities"]) >= {str(a) for a in situation.atoms}
    assert info["place"] in info["places"]


def test_default_noise_per_env_id():
    assert gymnasium.make("wrra/PaperHouse-v0").unwrapped.world_config == WorldConfig()
    for env_id in ("wrra/House-v0", "wrra/HouseEval-v0"):
        cfg = gymnasium.make(env_id).unwrapped.world_config
        assert cfg == WorldConfig.preset("realistic")


def start_beside_an_oven() -> HouseLayout:
    """A valid house whose start room, a living room, holds only an oven in view."""
    return HouseLayout(
        "oven-start",
        (
            Room("a", "Kitchen", Rect(0, 0, 4, 4)),
            Room("b", "LivingRoom", Rect(4, 0, 8, 4)),
            Room("c", "Kitchen", Rect(8, 0, 12, 4)),
        ),
        (
            Door("d1", ("a", "b"), (4.0, 2.0), 0.9),
            Door("d2", ("b", "c"), (8.0, 2.0), 0.9),
        ),
        (
            HouseObject("oven0", "Oven", "a", (1.0, 0.5, 0.0), (0.6, 0.6)),
            HouseObject("oven1", "Oven", "b", (6.0, 0.5, 0.0), (0.6, 0.6)),
            HouseObject("oven2", "Oven", "c", (10.0, 3.3, 0.0), (0.6, 0.6)),
        ),
        Start("b", (6.0, 2.5, -math.pi / 2)),
        "Kitchen",
    )


def test_reset_is_never_terminal_even_in_a_room_that_looks_like_the_target():
    env = HouseEnv(layout=start_beside_an_oven())
    situation, info = env.reset(seed=0)
    assert info["believed_room"] == "Kitchen"
    assert not situation.holds("inTargetRoom")
    assert situation.holds("uncertainRoom") and info["valid_behaviors"]


@pytest.mark.parametrize("preset", ["ideal", "realistic", "hard"])
def test_reset_is_never_terminal_in_generated_houses(preset):
    env = gymnasium.make("wrra/HouseEval-v0", world_config=preset).unwrapped
    for seed in range(25):
        situation, info = env.reset(seed=seed)
        assert not situation.holds("inTargetRoom"), (seed, info["layout"])
        assert info["valid_behaviors"]


def test_with_false_detections_the_first_look_confirms_what_is_in_view():
    # An object counts once seen in two frames under false detections; at reset the
    # robot reads its cameras that often standing still, so the start room is as
    # recognised as without them (it was inUnknownRoom, and the first behavior had to
    # be an exploration).
    clean = HouseEnv(layout="paper")
    flaky = HouseEnv(layout="paper", world_config={"false_detection_rate": 0.5})
    expected, expected_info = clean.reset(seed=0)
    assert not expected.holds("inUnknownRoom")
    situation, info = flaky.reset(seed=0)
    assert flaky.perception.min_sightings == 2
    assert situation == expected
    assert info["believed_room"] == expected_info["believed_room"]
    assert flaky.world.path_length == 0.0 and flaky.world.total_ticks > 0


def test_the_oracle_starts_afresh_in_every_episode_after_a_first_look():
    # The oracle told a new episode by a world at tick 0; the first look takes ticks,
    # so it now tells it by the new world that reset builds.
    env = gymnasium.make("wrra/HouseEval-v0", world_config="realistic").unwrapped
    agent = OracleAgent()

    def episode() -> list[str]:
        situation, info = env.reset(seed=3)
        assert env.world.total_ticks > 0  # the first look took ticks
        behaviors = []
        terminated = truncated = False
        while not (terminated or truncated):
            behavior = agent(env, situation, tuple(info["valid_behaviors"]))
            behaviors.append(str(behavior))
            situation, _, terminated, truncated, info = env.step(behavior)
        assert info["success"]
        return behaviors

    first = episode()
    agent._explored["hallway1"] = 2  # what an episode may leave behind
    assert episode() == first  # the same episode again
    assert "hallway1" not in agent._explored  # nothing kept from the first


def test_stepping_after_termination_raises():
    env = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    agent = OracleAgent()
    situation, info = env.reset(seed=0)
    terminated = truncated = False
    while not (terminated or truncated):
        behavior = agent(env, situation, tuple(info["valid_behaviors"]))
        situation, reward, terminated, truncated, info = env.step(behavior)
    assert terminated and info["success"] and reward > 0
    with pytest.raises(RuntimeError, match=r"terminated.*reset"):
        env.step("exploration()")
    situation, info = env.reset(seed=1)
    assert not situation.holds("inTargetRoom")


def test_pose_estimate_follows_the_robot_under_realistic_noise():
    env = gymnasium.make("wrra/HouseEval-v0").unwrapped
    agent = OracleAgent()
    situation, info = env.reset(seed=4)
    worst = 0.0
    for _ in range(30):
        situation, _, terminated, truncated, info = env.step(
            agent(env, situation, info["valid_behaviors"])
        )
        est, true = info["pose_estimate"], env.world.pose
        worst = max(worst, math.hypot(est.x - true.x, est.y - true.y))
        if terminated or truncated:
            break
    assert 0.0 < worst < 0.5
    assert env.pose_estimator.pose == info["pose_estimate"]


def test_the_behaviors_steer_by_an_estimate_corrected_while_they_run():
    # A long search (exploration of a hallway, with many turns) under realistic noise:
    # the odometer's heading drift alone bends the pose by a metre over such a
    # behavior; door markers seen along the way keep the pose the controller steers
    # by close to the truth at every tick, not only once the behavior has ended.
    env = HouseEnv(family="eval", world_config="realistic")
    worst = 0.0
    for house in (4, 14):
        env.reset(seed=2, options={"house": house})
        source = env.controller.pose
        errors = []

        def recorded(source=source, errors=errors):
            p, t = source(), env.world.pose
            errors.append(math.hypot(p.x - t.x, p.y - t.y))
            return p

        env.controller.pose = recorded
        env.step("exploration()")
        assert len(errors) > 100
        worst = max(worst, *errors)
    assert worst < 0.3


def three_rooms_in_a_row() -> HouseLayout:
    """A living room, a kitchen and a bathroom in a row, their doors in line: from
    the living room a shower in the bathroom is seen through both doors."""
    return HouseLayout(
        "two-doors",
        (
            Room("living", "LivingRoom", Rect(0, 0, 6, 4)),
            Room("kitchen", "Kitchen", Rect(6, 0, 9, 4)),
            Room("bath", "BathRoom", Rect(9, 0, 12, 4)),
        ),
        (
            Door("d1", ("living", "kitchen"), (6.0, 2.0), 0.9),
            Door("d2", ("kitchen", "bath"), (9.0, 2.2), 1.0),
        ),
        (
            HouseObject("tv1", "Television", "living", (4.6, 0.25, 0.0), (1.0, 0.4)),
            HouseObject("fridge1", "Refrigerator", "kitchen", (6.4, 3.6, 0.0), (0.7, 0.7)),
            HouseObject("shower1", "Shower", "bath", (11.0, 2.2, 0.0), (0.9, 0.9)),
        ),
        Start("living", (2.0, 2.0, 0.0)),
        "BathRoom",
    )


@pytest.mark.parametrize("preset", ["ideal", "realistic"])
def test_an_object_glimpsed_through_two_doors_leaves_the_room_between_once_measured(preset):
    env = HouseEnv(layout=three_rooms_in_a_row(), world_config=preset)
    situation, info = env.reset(seed=0)
    situation, *_ = env.step("goToDoor(d1)")
    # Seen through d1 (and on through d2): taken for the place beyond d1 for now.
    assert situation.holds("targetLikelyBehind", "d1")
    assert env.perception.map_builder.place_of("shower1") == "p2"
    situation, _, terminated, _, info = env.step("goToNextPlace(p2)")
    # In p2 the laser measures its far wall: the shower lies beyond it.
    assert info["place"] == "p2"
    assert env.perception.map_builder.place_of("shower1") != "p2"
    assert "shower1" not in env.semantic_map.place("p2").objects
    assert not terminated and not situation.holds("inRoom", "bathroom")


def test_the_walls_keep_the_heading_estimate_under_hard_noise():
    # Explorations turn the robot round in place again and again: under "hard" turn
    # noise the odometer's heading drifts by degrees a turn, and the walls in the
    # laser scans take it back.
    def heading_errors(walls: bool) -> list[float]:
        env = HouseEnv(family="eval", world_config="hard")
        out = []
        for seed in range(4):
            env.reset(seed=seed)
            env.perception.estimator.wall_heading = walls
            for _ in range(3):
                env.step("exploration()")
                est, true = env.perception.pose_estimate, env.world.pose
                out.append(abs(math.remainder(est.theta - true.theta, 2 * math.pi)))
        return out

    with_walls, without = heading_errors(True), heading_errors(False)
    assert max(with_walls) < 0.05
    assert sum(with_walls) < 0.5 * sum(without)


def test_a_door_found_or_reached_stays_in_view_under_a_camera_that_misses_half_its_frames():
    # A camera that reads a marker in half its frames, and an odometer that drifts:
    # a findDoor that found a door leaves a door in view, and a goToDoor that arrived
    # leaves its door in view and the next place reachable.
    config = WorldConfig.preset("realistic", detection_probability=0.5)
    env = HouseEnv(family="eval", world_config=config)
    agent = OracleAgent()
    arrived = found = 0
    for seed in range(6):
        situation, info = env.reset(seed=seed)
        for _ in range(12):
            behavior = agent(env, situation, tuple(info["valid_behaviors"]))
            situation, _, terminated, truncated, info = env.step(behavior)
            behavior = str(behavior)
            if behavior == "findDoor()" and info["failure"] is None:
                found += 1
                assert situation.holds("seeDoors"), (seed, behavior)
            if behavior.startswith("goToDoor") and info["failure"] is None:
                arrived += 1
                door = behavior[len("goToDoor(") : -1]
                assert situation.holds("seeNonVisitedDoor", door) or situation.holds(
                    "seeVisitedDoor", door
                ), (seed, behavior)
                assert any(str(b).startswith("goToNextPlace") for b in info["valid_behaviors"])
            if terminated or truncated:
                break
    assert arrived >= 10 and found >= 3
