"""Properties over generated houses and random behavior sequences: the robot stays in
the house, never overlaps a wall by more than 1 cm, every behavior ends within its
bound, and the same seed gives the same trajectory."""

from __future__ import annotations

import functools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.envs.config import WorldConfig
from wrra.envs.generator import generate_layout
from wrra.envs.hlc import Controller
from wrra.envs.world import World
from wrra.perception.detections import Outcome

BOUNDS = {
    "find_door": "find_door_max_ticks",
    "go_to_door": "go_to_door_max_ticks",
    "pass_door": "pass_door_max_ticks",
    "explore": "explore_max_ticks",
}


@functools.lru_cache(maxsize=64)
def _layout(seed: int):
    return generate_layout(seed, "train")


def _run(layout, choices: list[tuple[str, int]], seed: int, config: WorldConfig):
    """Run behaviors chosen by ``choices`` (name, index into the room's doors)."""
    world = World(layout, config, rng=np.random.default_rng(seed))
    robot = Controller(world)
    results = []
    for name, k in choices:
        doors = sorted(d.id for d in layout.doors if world.current_room() in d.rooms)
        door = doors[k % len(doors)]
        if name == "find_door":
            results.append((name, robot.find_door(ignore=frozenset(doors[: k % len(doors)]))))
        elif name == "explore":
            results.append((name, robot.explore()))
        elif name == "cross":  # look for the door, go to it and pass it
            others = frozenset(doors) - {door}
            results.append(("find_door", robot.find_door(ignore=others)))
            results.append(("go_to_door", robot.go_to_door(door)))
            results.append(("pass_door", robot.pass_door(door)))
        else:
            results.append((name, getattr(robot, name)(door)))
    return world, results


def _wall_clearance(world: World) -> np.ndarray:
    """Distance of every trajectory point to the nearest wall centre line."""
    p = np.asarray(world.trajectory)
    ax, ay, bx, by = world.geometry.walls.T
    dx, dy = bx - ax, by - ay
    t = np.clip(((p[:, :1] - ax) * dx + (p[:, 1:] - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(ax + t * dx - p[:, :1], ay + t * dy - p[:, 1:]).min(axis=1)


behaviors = st.lists(
    st.tuples(st.sampled_from([*sorted(BOUNDS), "cross", "cross"]), st.integers(0, 3)),
    min_size=1,
    max_size=6,
)
noisy = WorldConfig(
    detection_probability=0.8, false_detection_rate=0.3, range_noise_m=0.05, bearing_noise_rad=0.02
)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 40), choices=behaviors, noise=st.booleans())
def test_robot_stays_inside_clear_of_walls_and_within_bounds(seed, choices, noise):
    layout = _layout(seed)
    config = noisy if noise else WorldConfig()
    world, results = _run(layout, choices, seed, config)
    for x, y in world.trajectory:
        assert any(r.rect.contains(x, y) for r in layout.rooms), (x, y)
    limit = config.robot_radius_m + config.wall_radius_m - 0.01
    assert _wall_clearance(world).min() >= limit
    for name, r in results:
        assert 0 <= r.ticks <= getattr(config, BOUNDS[name])
        assert (r.outcome is Outcome.TIMED_OUT) <= (r.ticks == getattr(config, BOUNDS[name]))
        if name != "pass_door":
            assert r.crossed_door is None
    assert world.total_ticks == sum(r.ticks for _, r in results)


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 40), choices=behaviors)
def test_same_seed_same_trajectory(seed, choices):
    layout = _layout(seed)
    a, ra = _run(layout, choices, seed, noisy)
    b, rb = _run(layout, choices, seed, noisy)
    assert a.trajectory == b.trajectory
    assert [(r.outcome, r.ticks, r.objects_seen) for _, r in ra] == [
        (r.outcome, r.ticks, r.objects_seen) for _, r in rb
    ]
