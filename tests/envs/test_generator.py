"""Procedural houses: every family's houses validate, round-trip and are plausible;
families are disjoint and each shows what it is for."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.envs.dimensions import DOOR_CLEARANCE, MIN_DOOR_WIDTH, WALL_THICKNESS
from wrra.envs.floor_plans import RetryDraw
from wrra.envs.furnishing import furnish_to_the_limits
from wrra.envs.generator import (
    FAMILIES,
    FAMILY_ROOMS,
    HELD_OUT_FAMILIES,
    MAX_ROOMS,
    SOURCE_FAMILY,
    draw_layout,
    family_layouts,
    generate_layout,
)
from wrra.envs.layout import HouseLayout
from wrra.envs.layout_types import Door, Rect, Room
from wrra.envs.planar import point_polygon_distance
from wrra.errors import LayoutError
from wrra.kb import OmicsKB


@pytest.fixture(scope="module")
def kb():
    return OmicsKB.load()


def reachable(layout):
    seen, todo = {layout.start.room}, [layout.start.room]
    while todo:
        here = todo.pop()
        for d in layout.doors:
            if here in d.rooms:
                for there in d.rooms:
                    if there not in seen:
                        seen.add(there)
                        todo.append(there)
    return seen


def check_common(layout, kb, family, seed, rooms):
    """What every family's houses share: valid, round-trip exactly, connected, plausible."""
    assert layout.validate(kb) is layout
    text = json.dumps(layout.to_json())
    again = HouseLayout.from_json(json.loads(text))
    assert again == layout and json.dumps(again.to_json()) == text
    low, high = FAMILY_ROOMS[family]
    assert low <= len(layout.rooms) <= high
    if rooms is not None:
        assert len(layout.rooms) == rooms
    assert layout.name == f"{family}-{seed}" + ("" if rooms is None else f"-r{rooms}")
    assert reachable(layout) == {r.id for r in layout.rooms}
    assert len(layout.doors) >= len(layout.rooms) - 1
    for room in layout.rooms:
        typical = set(kb.typical_objects(room.room_class))
        held = [o.object_class for o in layout.objects if o.room == room.id]
        assert set(held) <= typical
        # Every room can be recognised: its objects point to its class.
        assert held and kb.most_likely_room(held) == room.room_class, (layout.name, room.id)
    assert len(layout.rooms_of_class("Kitchen")) <= 1
    assert layout.room(layout.start.room).room_class != layout.target
    assert layout.rooms_of_class(layout.target)


@st.composite
def family_seed_rooms(draw):
    family = draw(st.sampled_from(FAMILIES))
    low, high = FAMILY_ROOMS[family]
    return family, draw(st.integers(0, 2**32 - 1)), draw(st.none() | st.integers(low, high))


@settings(max_examples=40, deadline=None)
@given(args=family_seed_rooms())
def test_generated_layouts_of_every_family_are_valid_and_plausible(args):
    family, seed, rooms = args
    kb = OmicsKB.load()
    layout = generate_layout(seed, family=family, rooms=rooms)
    check_common(layout, kb, family, seed, rooms)
    if family in ("train", "eval"):
        for room in layout.rooms:
            assert room.rect.width >= 3.0 - 1e-9 and room.rect.height >= 3.0 - 1e-9
            assert 1 <= len(layout.objects_in(room.id)) <= 4


def test_stress_houses_are_narrow_long_with_the_narrowest_doors(kb):
    houses = family_layouts("stress", 30, kb=kb)
    for seed, house in enumerate(houses):
        check_common(house, kb, "stress", seed, None)
    assert {d.width for h in houses for d in h.doors} == {MIN_DOOR_WIDTH}
    sides = [min(r.rect.width, r.rect.height) for h in houses for r in h.rooms]
    longs = [max(r.rect.width, r.rect.height) for h in houses for r in h.rooms if h.rooms[0] != r]
    assert min(sides) == pytest.approx(1.0) and max(longs) <= 12.0 + 1e-9
    assert max(longs) > 10.0
    assert max(len(h.rooms) for h in houses) > MAX_ROOMS
    # Furniture reaches the limit: a passage of barely MIN_DOOR_WIDTH across some room.
    tight = 0
    for h in houses:
        for r in h.rooms:
            inner = min(r.rect.width, r.rect.height) - WALL_THICKNESS
            objs = h.objects_in(r.id)
            across = [min(o.footprint) for o in objs]
            if len(across) >= 2 and inner - sum(sorted(across)[-2:]) < MIN_DOOR_WIDTH + 0.1:
                tight += 1
    assert tight >= 3


@pytest.mark.parametrize("family", HELD_OUT_FAMILIES)
def test_most_first_draws_validate(kb, family):
    # `wrra layout survey --family stress --houses 1000` measures the rate on more seeds.
    valid = 0
    for seed in range(60):
        try:
            draw_layout(seed, family, kb=kb).validate(kb)
            valid += 1
        except LayoutError as exc:
            assert all(f.startswith("rooms[") for f in exc.faults), exc.faults
    assert valid >= 0.95 * 60


def test_large_houses_have_two_hallways_with_six_doors_or_more(kb):
    for house in family_layouts("large", 10, kb=kb):
        halls = house.rooms_of_class("Hallway")
        assert len(halls) == 2
        assert all(len(house.doors_of(h.id)) >= 6 for h in halls)
        assert 9 <= len(house.rooms) <= 14


def test_grid_houses_are_grids_with_many_loops(kb):
    loops = []
    for house in family_layouts("grid", 20, kb=kb):
        xs = {r.rect.x0 for r in house.rooms}
        ys = {r.rect.y0 for r in house.rooms}
        assert 2 <= min(len(xs), len(ys)) <= max(len(xs), len(ys)) <= min(len(xs), len(ys)) + 2
        assert len(xs) * len(ys) - len(house.rooms) <= max(len(xs), len(ys)) // 2
        loops.append(len(house.doors) - (len(house.rooms) - 1))
    assert min(loops) >= 1 and sum(loops) / len(loops) >= 2.5


def test_every_pair_of_families_is_disjoint(kb):
    shapes = {f: {_shape(h) for h in family_layouts(f, 8, kb=kb)} for f in FAMILIES}
    names = {f: {h.name for h in family_layouts(f, 8, kb=kb)} for f in FAMILIES}
    for a in FAMILIES:
        for b in FAMILIES:
            if a < b:
                assert not shapes[a] & shapes[b] and not names[a] & names[b]
    assert HELD_OUT_FAMILIES == ("eval", "stress", "large", "grid")
    assert SOURCE_FAMILY == "train"


def test_same_arguments_same_house(kb):
    assert generate_layout(11, "train", kb=kb) == generate_layout(11, "train", kb=kb)
    assert generate_layout(11, "eval", rooms=7, kb=kb) == generate_layout(
        11, "eval", rooms=7, kb=kb
    )
    assert generate_layout(11, "train", kb=kb) != generate_layout(12, "train", kb=kb)


def _shape(layout):
    data = layout.to_json()
    del data["name"]
    return json.dumps(data, sort_keys=True)


def test_train_and_eval_families_are_disjoint(kb):
    train = family_layouts("train", 30, kb=kb)
    evals = family_layouts("eval", 30, kb=kb)
    assert not {t.name for t in train} & {e.name for e in evals}
    assert not {_shape(t) for t in train} & {_shape(e) for e in evals}
    assert len({_shape(t) for t in train}) == 30


def test_family_layouts_are_consecutive_seeds(kb):
    houses = family_layouts("eval", 3, start=5, kb=kb)
    assert [h.name for h in houses] == ["eval-5", "eval-6", "eval-7"]
    assert houses[1] == generate_layout(6, "eval", kb=kb)


def test_houses_vary_in_shape_and_connectivity(kb):
    houses = family_layouts("train", 60, kb=kb)
    counts = {len(h.rooms) for h in houses}
    assert len(counts) >= 6
    with_hall = [h for h in houses if h.rooms_of_class("Hallway")]
    assert 0 < len(with_hall) < len(houses)
    trees = [h for h in houses if len(h.doors) == len(h.rooms) - 1]
    assert 0 < len(trees) < len(houses)  # the others have loops
    areas = [r.rect.width * r.rect.height for h in houses for r in h.rooms]
    assert min(areas) < 12.0 < 30.0 < max(areas)
    assert len({h.target for h in houses}) >= 3


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": 1, "family": "test"}, "^family: unknown family 'test'"),
        ({"seed": -1}, "^seed: expected a non-negative integer"),
        ({"seed": 1.5}, "^seed: expected a non-negative integer"),
        ({"seed": 1, "rooms": 3}, "^rooms: expected an integer from 4 to 12, got 3"),
        ({"seed": 1, "rooms": 13}, "^rooms: expected an integer from 4 to 12, got 13"),
        ({"seed": 1, "family": "large", "rooms": 8}, "^rooms: expected an integer from 9 to 14"),
        ({"seed": 1, "family": "stress", "rooms": 15}, "^rooms: expected an integer from 4 to 14"),
    ],
)
def test_bad_arguments(kwargs, match, kb):
    with pytest.raises(LayoutError, match=match):
        generate_layout(kb=kb, **kwargs)


def test_a_narrow_stress_room_gets_an_object_clear_of_its_doors(kb):
    # 1 m x 2 m with its door in the middle of a short wall: one spot far enough.
    room = Room("bathroom1", "BathRoom", Rect(0.0, 0.0, 1.0, 2.0))
    door = Door("d1", ("bathroom1", "hallway1"), (0.5, 0.0), MIN_DOOR_WIDTH)
    for seed in range(20):
        placed = furnish_to_the_limits(np.random.default_rng(seed), room, [door], kb)
        assert placed
        for o in placed:
            assert point_polygon_distance(0.5, 0.0, o.corners()) >= DOOR_CLEARANCE
            assert o.object_class in kb.typical_objects("BathRoom")


def test_a_stress_room_that_can_hold_nothing_is_drawn_again(kb):
    # 1 m x 1.2 m: every point lies within DOOR_CLEARANCE of the door.
    room = Room("bathroom1", "BathRoom", Rect(0.0, 0.0, 1.0, 1.2))
    door = Door("d1", ("bathroom1", "hallway1"), (0.5, 0.0), MIN_DOOR_WIDTH)
    with pytest.raises(RetryDraw):
        furnish_to_the_limits(np.random.default_rng(0), room, [door], kb)


@pytest.mark.parametrize("family", ["train", "stress"])
def test_a_house_drawn_again_with_the_shipped_kb_is_the_same_house(family):
    first = generate_layout(11, family=family)
    assert generate_layout(11, family=family) is first  # drawn once, not every reset
    assert generate_layout(11, family=family, kb=OmicsKB.load()) == first
    assert generate_layout(12, family=family) != first


def test_a_bad_seed_is_still_refused_with_the_shipped_kb():
    with pytest.raises(LayoutError):
        generate_layout(-1, family="train")
    with pytest.raises(LayoutError):
        generate_layout(1, family="nowhere")
