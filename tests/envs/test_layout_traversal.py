"""The footprint check: furniture that closes a passage is rejected, naming the place."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_layout import KB, base

from wrra.envs.dimensions import MIN_DOOR_WIDTH
from wrra.envs.layout import HouseLayout
from wrra.envs.traversal import TRAVERSAL_CELL
from wrra.errors import LayoutError

INNER_Y0, INNER_Y1 = 0.05, 3.95  # the hallway b's wall faces (b is 4 m x 4 m at x 4..8)


def hallway_with_a_barrier(gap: float, start=None) -> dict:
    """``base()`` with a 0.5 m thick barrier across hallway b leaving ``gap`` metres at
    its bottom wall, halfway between its doors d1 (x = 4) and d2 (x = 8)."""
    data = base()
    length = INNER_Y1 - INNER_Y0 - gap
    data["objects"].append(
        {
            "id": "barrier",
            "class": "Table",
            "room": "b",
            "pose": [6.0, INNER_Y0 + gap + length / 2.0, 0.0],
            "footprint": [0.5, length],
        }
    )
    if start is not None:
        data["start"] = start
    return data


def test_a_gap_of_the_narrowest_door_is_open():
    layout = HouseLayout.from_json(hallway_with_a_barrier(MIN_DOOR_WIDTH), kb=KB)
    assert layout.object("barrier").room == "b"


@pytest.mark.parametrize("gap", [0.0, 0.3, MIN_DOOR_WIDTH - TRAVERSAL_CELL - 0.01])
def test_a_closed_passage_names_the_room_the_doors_and_the_blocker(gap):
    with pytest.raises(LayoutError) as info:
        HouseLayout.from_json(hallway_with_a_barrier(gap), kb=KB)
    assert info.value.faults == (
        "rooms[1]: furniture in room 'b' leaves no passage 0.6 m wide for the robot from "
        "door 'd1' to door 'd2' (blocked by 'barrier')",
    )


def test_the_start_cut_off_from_a_door_is_named():
    start = {"room": "b", "pose": [5.0, 2.0, 0.0]}
    with pytest.raises(LayoutError) as info:
        HouseLayout.from_json(hallway_with_a_barrier(0.2, start=start), kb=KB)
    assert info.value.faults == (
        "rooms[1]: furniture in room 'b' leaves no passage 0.6 m wide for the robot from "
        "door 'd1' and the start to door 'd2' (blocked by 'barrier')",
    )


@settings(max_examples=30, deadline=None)
@given(gap=st.floats(0.0, 1.5))
def test_open_exactly_when_the_robot_fits(gap):
    data = hallway_with_a_barrier(gap)
    if gap >= MIN_DOOR_WIDTH:
        HouseLayout.from_json(data, kb=KB)
    elif gap < MIN_DOOR_WIDTH - TRAVERSAL_CELL:
        with pytest.raises(LayoutError, match=r"^rooms\[1\]: furniture in room 'b'"):
            HouseLayout.from_json(data, kb=KB)


def test_furniture_away_from_the_path_is_fine():
    data = base()
    data["objects"].append(
        {"id": "t", "class": "Table", "room": "b", "pose": [6.0, 3.5, 0.0], "footprint": [1.0, 0.8]}
    )
    assert len(HouseLayout.from_json(data, kb=KB).objects) == 3
