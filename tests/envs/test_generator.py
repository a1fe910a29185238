"""Procedural houses: every one validates, round-trips and is plausible; families differ."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.envs.generator import FAMILIES, MAX_ROOMS, MIN_ROOMS, family_layouts, generate_layout
from wrra.envs.layout import HouseLayout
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


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    family=st.sampled_from(FAMILIES),
    rooms=st.none() | st.integers(MIN_ROOMS, MAX_ROOMS),
)
def test_generated_layouts_are_valid_and_plausible(seed, family, rooms):
    kb = OmicsKB.load()
    layout = generate_layout(seed, family=family, rooms=rooms)
    assert layout.validate(kb) is layout
    text = json.dumps(layout.to_json())
    again = HouseLayout.from_json(json.loads(text))
    assert again == layout and json.dumps(again.to_json()) == text
    assert MIN_ROOMS <= len(layout.rooms) <= MAX_ROOMS
    if rooms is not None:
        assert len(layout.rooms) == rooms
    assert layout.name == f"{family}-{seed}" + ("" if rooms is None else f"-r{rooms}")
    assert reachable(layout) == {r.id for r in layout.rooms}
    assert len(layout.doors) >= len(layout.rooms) - 1
    for room in layout.rooms:
        assert room.rect.width >= 3.0 - 1e-9 and room.rect.height >= 3.0 - 1e-9
        inside = [o for o in layout.objects if o.room == room.id]
        assert 1 <= len(inside) <= 4
        typical = set(kb.typical_objects(room.room_class))
        assert {o.object_class for o in inside} <= typical
    assert len(layout.rooms_of_class("Kitchen")) <= 1
    assert layout.room(layout.start.room).room_class != layout.target
    assert layout.rooms_of_class(layout.target)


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
    ],
)
def test_bad_arguments(kwargs, match, kb):
    with pytest.raises(LayoutError, match=match):
        generate_layout(kb=kb, **kwargs)
