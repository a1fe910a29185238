"""Broken and hostile layouts: every fault reported with its place, never a traceback."""

from __future__ import annotations

import copy
import dataclasses
import json
import re

import pytest

from wrra.cli import main
from wrra.envs.dimensions import MAX_COORDINATE, MAX_LAYOUT_ROOMS, MAX_ROTATION
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout import HouseLayout, validate_layout
from wrra.envs.layout_validation import id_fault
from wrra.envs.presets import load_layout, load_preset, preset_path
from wrra.errors import LayoutError
from wrra.relational.logic import Situation


def paper() -> dict:
    return json.loads(preset_path("paper").read_text(encoding="utf-8"))


def faults_of(data) -> tuple[str, ...]:
    with pytest.raises(LayoutError) as info:
        HouseLayout.from_json(data)
    assert str(info.value) == "\n".join(info.value.faults)
    return info.value.faults


def test_every_fault_is_reported_each_with_its_path():
    data = paper()
    data["rooms"][1]["class"] = "Kitchenn"
    data["doors"][2]["width"] = 0.3
    data["objects"][0]["room"] = "nowhere"
    data["start"]["room"] = "kitchen"
    assert faults_of(data) == (
        "rooms[1].class: unknown room class 'Kitchenn' (did you mean 'Kitchen'?)",
        "doors[2].width: door 'd3' is 0.3 m wide; the robot needs at least 0.6 m "
        "(its 0.5 m plus clearance)",
        "objects[0].room: no room 'nowhere'",
        "target: no room of class 'Kitchen'",
        "start.pose: (2.5, 2) is outside the start room 'kitchen'",
    )


def test_structural_faults_are_all_reported():
    data = paper()
    data["rooms"][0]["rect"] = [0, 0, "5", 5]
    data["doors"][1]["width"] = None
    del data["objects"][2]["class"]
    data["colour"] = "red"
    assert [f.split(": ")[0] for f in faults_of(data)] == [
        "colour",
        "rooms[0].rect[2]",
        "doors[1].width",
        "objects[2].class",
    ]


@pytest.mark.parametrize("bad_id", ["d-1", "ドア1", "d 1", "1d", "D1", "Door"])
def test_ids_must_be_constants_of_the_vocabulary(bad_id):
    data = paper()
    data["doors"][0]["id"] = bad_id
    (fault,) = faults_of(data)
    assert fault.startswith(f"doors[0].id: {bad_id!r} ")
    assert id_fault(bad_id) is not None


def test_valid_ids_parse_in_a_situation():
    for door in load_preset("paper").doors:
        assert id_fault(door.id) is None
        assert Situation.parse(f"seeNonVisitedDoor({door.id})")


@pytest.mark.parametrize(
    ("place", "value", "expected"),
    [
        (("rooms", 0, "rect", 2), 1e308, "rooms[0].rect[2]: 1e+308 m is beyond +-1000 m"),
        (("doors", 0, "position", 1), -2e3, "doors[0].position[1]: -2000 m is beyond"),
        (("objects", 0, "footprint", 0), 1e9, "objects[0].footprint[0]: 1e+09 m is beyond"),
        (("objects", 0, "pose", 2), 1e17, "objects[0].pose[2]: angle 1e+17 rad is beyond"),
        (("start", "pose", 2), 1e17, "start.pose[2]: angle 1e+17 rad is beyond"),
        (("start", "pose", 0), 10**400, "start.pose[0]: is too large"),
    ],
)
def test_numbers_are_bounded(place, value, expected):
    data = paper()
    target = data
    for key in place[:-1]:
        target = target[key]
    target[place[-1]] = value
    faults = faults_of(data)
    assert any(f.startswith(expected) for f in faults), faults


def test_bounds_are_the_documented_ones():
    data = paper()
    data["start"]["pose"][2] = MAX_ROTATION  # two turns is still accepted
    assert HouseLayout.from_json(data).start.pose[2] == MAX_ROTATION
    assert MAX_COORDINATE == 1000.0


def test_nan_and_infinity_built_in_python_are_faults():
    layout = load_preset("paper")
    start = dataclasses.replace(layout.start, pose=(float("nan"), 1.0, float("inf")))
    with pytest.raises(LayoutError) as info:
        validate_layout(dataclasses.replace(layout, start=start))
    assert info.value.faults == (
        "start.pose[0]: must be finite, got nan",
        "start.pose[2]: must be finite, got inf",
    )


def test_room_count_is_limited():
    data = paper()
    room = data["rooms"][0]
    data["rooms"] = [
        dict(room, id=f"r{i}", rect=[5.0 * i, 0.0, 5.0 * i + 5.0, 5.0])
        for i in range(MAX_LAYOUT_ROOMS + 1)
    ]
    assert faults_of(data) == (
        f"rooms: {MAX_LAYOUT_ROOMS + 1} rooms; a layout has at most {MAX_LAYOUT_ROOMS} rooms",
    )


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b'{"name": "a", "name": "b"}', "duplicate key 'name'"),
        (b'{"name": 1' + b"0" * 400 + b"}", "an integer of 401 digits"),
        (b"[" * 100_000 + b"]" * 100_000, "nested deeper than 64 levels"),
        ('{"name": "é"}'.encode("latin-1"), "not UTF-8 text"),
        (b"", "line 1 column 1"),
        (b"[1, 2]", "$: expected an object, got a list"),
    ],
)
def test_hostile_files_are_layout_errors_and_rc_2(tmp_path, capsys, content, expected):
    path = tmp_path / "bad.json"
    path.write_bytes(content)
    with pytest.raises(LayoutError, match=re.escape(expected)) as info:
        HouseLayout.from_json(path)
    assert all(f.startswith(f"{path}: ") for f in info.value.faults)
    assert main(["layout", "validate", str(path)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"wrra layout: error: {f}" for f in info.value.faults]


def test_cli_prints_one_line_per_fault_and_a_success_line(tmp_path, capsys):
    data = paper()
    data["doors"][0]["id"] = "d-1"
    data["doors"][1]["width"] = 0.2
    path = tmp_path / "two.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    assert main(["layout", "validate", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith(f"wrra layout: error: {path}: doors[0].id: 'd-1'")
    assert lines[1].startswith(f"wrra layout: error: {path}: doors[1].width:")
    assert main(["layout", "validate", "paper"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("valid: paper: 8 rooms") and out.endswith("\n")


def test_house_env_validates_a_layout_built_in_python():
    layout = load_preset("paper")
    narrow = dataclasses.replace(
        layout, doors=(dataclasses.replace(layout.doors[0], width=0.2), *layout.doors[1:])
    )
    with pytest.raises(LayoutError, match=r"^doors\[0\]\.width: door 'd1' is 0\.2 m wide"):
        HouseEnv(layout=narrow)
    with pytest.raises(LayoutError, match=r"^doors\[0\]\.width"):
        load_layout(narrow)
    assert load_layout(layout) is layout
    equal = dataclasses.replace(layout)
    assert load_layout(equal) is equal  # validated from the cache, returned as given


def test_layout_error_survives_pickling():
    import pickle

    err = LayoutError.of(["a: one", "b: two"])
    again = pickle.loads(pickle.dumps(err))
    assert again.faults == err.faults and str(again) == str(err)


def test_a_valid_copy_still_validates():
    data = copy.deepcopy(paper())
    assert HouseLayout.from_json(data) == load_preset("paper")
