"""Every preset is solvable: following the oracle's doors with the behaviors reaches a
room of the target class."""

from __future__ import annotations

import pytest

from wrra.envs.hlc import Controller
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import PRESETS, load_preset
from wrra.envs.world import World


@pytest.mark.parametrize("name", PRESETS)
def test_preset_is_solved_by_the_oracle_route(name):
    layout = load_preset(name)
    route = oracle_route(layout)
    world = World(layout)
    robot = Controller(world)
    for door, room in zip(route.doors, route.rooms[:-1], strict=True):
        assert world.current_room() == room
        others = frozenset(d.id for d in layout.doors if room in d.rooms and d.id != door)
        # Look for this door (the behavior that makes it known), then go and pass.
        assert robot.find_door(ignore=others).succeeded, f"{name}: {door} not found"
        went = robot.go_to_door(door)
        assert went.succeeded, f"{name}: goToDoor({door}): {went.message}"
        passed = robot.pass_door(door)
        assert passed.succeeded, f"{name}: pass {door}: {passed.message}"
        assert passed.crossed_door == door
    assert world.current_room() == route.rooms[-1]
    assert layout.room(world.current_room()).room_class == layout.target
