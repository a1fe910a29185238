"""HouseLayout: JSON round trip, every validation rule with its JSON path, lookups."""

from __future__ import annotations

import copy
import json
import math
from dataclasses import replace

import pytest

from wrra.cli import main
from wrra.envs.layout import HouseLayout, LayoutLookupError
from wrra.errors import LayoutError, UnknownConceptError


class StandInKB:
    """The part of the KB that validation uses; ``GasStove`` backs off to ``Stove``."""

    rooms = ("BathRoom", "BedRoom", "DiningRoom", "Hallway", "Kitchen", "LivingRoom")
    objects = ("Armchair", "Oven", "Sofa", "Stove", "Table")

    def resolve(self, obj: str) -> str:
        if obj in self.objects:
            return obj
        if obj == "GasStove":
            return "Stove"
        raise UnknownConceptError(f"unknown object class {obj!r}")

    def room_posterior(self, objects, prior="uniform"):
        """Each object votes for its room (an even spread over the rooms otherwise)."""
        home = {"Oven": "Kitchen", "Stove": "Kitchen", "Sofa": "LivingRoom", "Table": "DiningRoom"}
        score = dict.fromkeys(self.rooms, 1.0)
        for obj in objects:
            used = self.resolve(obj)
            for room in self.rooms:
                score[room] *= 0.9 if home.get(used) == room else 0.1
        total = sum(score.values())
        return {room: v / total for room, v in score.items()}


KB = StandInKB()


def base() -> dict:
    """Three rooms in a row, 4 m x 4 m each: a (living) | b (hallway) | c (kitchen)."""
    return {
        "name": "row",
        "target": "Kitchen",
        "start": {"room": "a", "pose": [2.0, 1.5, 0.0]},
        "rooms": [
            {"id": "a", "class": "LivingRoom", "rect": [0.0, 0.0, 4.0, 4.0]},
            {"id": "b", "class": "Hallway", "rect": [4.0, 0.0, 8.0, 4.0]},
            {"id": "c", "class": "Kitchen", "rect": [8.0, 0.0, 12.0, 4.0]},
        ],
        "doors": [
            {"id": "d1", "rooms": ["a", "b"], "position": [4.0, 2.0], "width": 0.9},
            {"id": "d2", "rooms": ["b", "c"], "position": [8.0, 2.0], "width": 0.9},
        ],
        "objects": [
            {
                "id": "sofa",
                "class": "Sofa",
                "room": "a",
                "pose": [1.0, 3.4, 0.0],
                "footprint": [1.6, 0.8],
            },
            {
                "id": "oven",
                "class": "Oven",
                "room": "c",
                "pose": [11.5, 0.5, 0.0],
                "footprint": [0.6, 0.6],
            },
        ],
    }


def test_base_layout_is_valid_and_parsed_into_values():
    layout = HouseLayout.from_json(base(), kb=KB)
    assert [r.id for r in layout.rooms] == ["a", "b", "c"]
    assert layout.rooms[1].rect.x0 == 4.0 and layout.rooms[1].room_class == "Hallway"
    assert layout.doors[0].rooms == ("a", "b") and layout.doors[0].position == (4.0, 2.0)
    assert layout.objects[1].footprint == (0.6, 0.6)
    assert layout.start.pose == (2.0, 1.5, 0.0)
    assert layout.validate(KB) is layout


def test_json_round_trip_is_exact():
    layout = HouseLayout.from_json(base(), kb=KB)
    assert HouseLayout.from_json(layout.to_json(), kb=KB) == layout
    text = layout.to_json_text()
    again = HouseLayout.from_json(json.loads(text), kb=KB)
    assert again == layout and again.to_json_text() == text
    assert json.loads(text) == base()  # nothing lost or renamed


def test_integers_in_json_become_floats_and_round_trip():
    data = base()
    data["rooms"][0]["rect"] = [0, 0, 4, 4]
    layout = HouseLayout.from_json(data, kb=KB)
    assert layout.rooms[0].rect == HouseLayout.from_json(base(), kb=KB).rooms[0].rect
    assert layout.to_json()["rooms"][0]["rect"] == [0.0, 0.0, 4.0, 4.0]


def test_save_writes_atomically_and_reloads(tmp_path):
    layout = HouseLayout.from_json(base(), kb=KB)
    path = layout.save(tmp_path / "row.json")
    assert HouseLayout.from_json(path, kb=KB) == layout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["row.json"]  # no temporary left
    with pytest.raises(OSError):
        layout.save(tmp_path / "missing" / "row.json")
    (tmp_path / "folder").mkdir()
    with pytest.raises(OSError, match="not a regular file"):
        layout.save(tmp_path / "folder")
    (tmp_path / "folder").rmdir()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["row.json"]


def test_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(LayoutError, match=r"^.*bad\.json: line 1 column 2"):
        HouseLayout.from_json(bad, kb=KB)
    data = base()
    data["doors"][1]["rooms"][1] = "r9"
    bad.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(LayoutError) as info:
        HouseLayout.from_json(bad, kb=KB)
    assert info.value.faults == (
        f"{bad}: doors[1].rooms[1]: no room 'r9'",
        f"{bad}: rooms[2]: room 'c' is not reachable from the start room 'a' through doors",
    )
    with pytest.raises(LayoutError, match=r"absent\.json: cannot be read"):
        HouseLayout.from_json(tmp_path / "absent.json", kb=KB)


def _set(path, value):
    def change(d):
        *head, last = path
        for key in head:
            d = d[key]
        if value is _DELETE:
            del d[last]
        else:
            d[last] = value

    return change


_DELETE = object()


def _append(section, item):
    return lambda d: d[section].append(item)


def _obj(**kw):
    item = {
        "id": "x",
        "class": "Table",
        "room": "a",
        "pose": [2.0, 0.6, 0.0],
        "footprint": [0.8, 0.6],
    }
    item.update(kw)
    return item


BAD = [
    # structure and types
    (lambda d: d.clear() or d.update({"x": 1}), "x: unknown field"),
    (_set(["target"], _DELETE), "target: missing field"),
    (_set(["name"], 3), "name: expected a string, got a int"),
    (_set(["name"], " "), "name: must not be empty"),
    (_set(["rooms"], {}), "rooms: expected a list, got an object"),
    (_set(["rooms", 1, "rect"], [4, 0, 8]), "rooms[1].rect: expected 4 numbers, got 3"),
    (_set(["rooms", 1, "rect", 2], "8"), "rooms[1].rect[2]: expected a number, got a string"),
    (_set(["rooms", 1, "rect", 2], True), "rooms[1].rect[2]: expected a number, got a boolean"),
    (_set(["rooms", 1, "rect", 2], float("nan")), "rooms[1].rect[2]: must be finite"),
    (_set(["rooms", 2, "colour"], "red"), "rooms[2].colour: unknown field"),
    (_set(["rooms", 2, "class"], _DELETE), "rooms[2].class: missing field"),
    (_set(["doors", 0, "rooms"], ["a"]), "doors[0].rooms: expected 2 room ids, got 1"),
    (_set(["doors", 0, "position"], None), "doors[0].position: expected a list, got null"),
    (_set(["objects", 1], []), "objects[1]: expected an object, got a list"),
    (_set(["start", "pose", 2], "north"), "start.pose[2]: expected a number"),
    (_set(["start"], _DELETE), "start: missing field"),
    # ids
    (_set(["rooms", 2, "id"], "a"), "rooms[2].id: duplicate room id 'a' (also rooms[0])"),
    (_set(["doors", 1, "id"], "d1"), "doors[1].id: duplicate door id 'd1'"),
    (_set(["objects", 1, "id"], "sofa"), "objects[1].id: duplicate object id 'sofa'"),
    # classes
    (
        _set(["rooms", 1, "class"], "Hallwya"),
        "rooms[1].class: unknown room class 'Hallwya' (did you mean 'Hallway'?)",
    ),
    (
        _set(["objects", 0, "class"], "Spaceship"),
        "objects[0].class: unknown object class 'Spaceship'",
    ),
    (_set(["target"], "Garage"), "target: unknown room class 'Garage'"),
    # rooms
    (_set(["rooms", 1, "rect"], [4.0, 0.0, 4.5, 4.0]), "rooms[1].rect: room 'b' is 0.5 m x 4 m"),
    (
        _set(["rooms", 2, "rect"], [7.0, 0.0, 12.0, 4.0]),
        "rooms[2].rect: room 'c' overlaps room 'b' (rooms[1])",
    ),
    # doors
    (_set(["doors", 1, "rooms", 1], "r9"), "doors[1].rooms[1]: no room 'r9'"),
    (_set(["doors", 1, "rooms"], ["b", "b"]), "doors[1].rooms: a door joins two different rooms"),
    (_set(["doors", 1, "rooms"], ["a", "c"]), "doors[1].rooms: rooms 'a' and 'c' share no wall"),
    (
        _set(["doors", 1, "rooms"], ["b", "a"]),
        "doors[1].rooms: rooms 'b' and 'a' are already joined by door 'd1'",
    ),
    (
        _set(["doors", 1, "position"], [8.3, 2.0]),
        "doors[1].position: (8.3, 2) is not on the wall that 'b' and 'c' share",
    ),
    (_set(["doors", 1, "position"], [8.0, 5.0]), "doors[1].position: (8, 5) is not on the wall"),
    (
        _set(["doors", 1, "position"], [8.0, 0.5]),
        "doors[1].width: door 'd2' (0.9 m at (8, 0.5)) does not fit",
    ),
    (_set(["doors", 1, "width"], 3.8), "doors[1].width: door 'd2' (3.8 m at (8, 2)) does not fit"),
    (_set(["doors", 1, "width"], 0.4), "doors[1].width: door 'd2' is 0.4 m wide"),
    # objects
    (_set(["objects", 1, "room"], "zz"), "objects[1].room: no room 'zz'"),
    (_set(["objects", 1, "footprint"], [0.6, 0.0]), "objects[1].footprint: must be positive"),
    (
        _set(["objects", 1, "room"], "b"),
        "objects[1].pose: object 'oven' at (11.5, 0.5) is outside its room 'b'",
    ),
    (
        _set(["objects", 1, "pose"], [11.5, 0.32, 0.0]),
        "objects[1].pose: object 'oven' overlaps a wall of room 'c'",
    ),
    (
        _set(["objects", 0, "pose"], [1.0, 3.4, 0.5]),
        "objects[0].pose: object 'sofa' overlaps a wall of room 'a'",
    ),
    (
        _append("objects", _obj(pose=[1.0, 2.8, 0.0])),
        "objects[2]: object 'x' overlaps object 'sofa' (objects[0])",
    ),
    (
        _append("objects", _obj(pose=[3.3, 2.0, 0.0])),
        "objects[2].pose: object 'x' is within 1.2 m of the centre of door 'd1'",
    ),
    # target and start
    (_set(["target"], "BedRoom"), "target: no room of class 'BedRoom'"),
    (_set(["start", "room"], "q"), "start.room: no room 'q'"),
    (
        lambda d: d["start"].update(room="c", pose=[10.0, 2.0, 0.0]),
        "start.room: the start room 'c' is of the target class 'Kitchen'",
    ),
    (
        _set(["start", "pose"], [6.0, 1.5, 0.0]),
        "start.pose: (6, 1.5) is outside the start room 'a'",
    ),
    (
        _set(["start", "pose"], [0.2, 1.5, 0.0]),
        "start.pose: (0.2, 1.5) is too close to a wall of room 'a'",
    ),
    (
        _set(["start", "pose"], [1.0, 2.9, 0.0]),
        "start.pose: the robot at (1, 2.9) overlaps object 'sofa' (objects[0])",
    ),
    # reachability
    (
        lambda d: d["doors"].pop(),
        "rooms[2]: room 'c' is not reachable from the start room 'a' through doors",
    ),
]


@pytest.mark.parametrize(
    ("mutate", "expected"), BAD, ids=[e.split(":")[0] + ":" + e.split(":")[1][:25] for _, e in BAD]
)
def test_each_rule_names_the_json_path(mutate, expected):
    data = copy.deepcopy(base())
    mutate(data)
    with pytest.raises(LayoutError) as info:
        HouseLayout.from_json(data, kb=KB)
    assert str(info.value).startswith(expected), str(info.value)


def test_validate_on_a_value_uses_the_same_paths():
    layout = HouseLayout.from_json(base(), kb=KB)
    no_bath = HouseLayout(
        layout.name, layout.rooms, layout.doors, layout.objects, layout.start, "BathRoom"
    )
    with pytest.raises(LayoutError, match=r"^target: no room of class .BathRoom."):
        no_bath.validate(KB)
    dining = HouseLayout(
        layout.name, layout.rooms, layout.doors, layout.objects, layout.start, "DiningRoom"
    )
    with pytest.raises(LayoutError, match=r"^target: no room of class .DiningRoom."):
        dining.validate(KB)
    rooms = (*layout.rooms[:2], replace(layout.rooms[2], room_class="DiningRoom"))
    objects = (layout.objects[0], replace(layout.objects[1], object_class="Table"))
    dining = replace(dining, rooms=rooms, objects=objects)
    assert dining.validate(KB) is dining


def test_a_target_room_must_be_recognisable_by_its_objects():
    data = base()
    data["objects"] = data["objects"][:1]  # the kitchen empty
    with pytest.raises(LayoutError) as caught:
        HouseLayout.from_json(data, kb=KB)
    assert caught.value.faults == (
        "target: no room of class 'Kitchen' can be recognised, and a room is recognised "
        "only by the objects in it: 'c' holds no object",
    )
    # A sofa in the kitchen points to a living room, not a kitchen.
    data["objects"].append(_obj(id="couch", room="c", pose=[11.0, 3.4, 0.0]) | {"class": "Sofa"})
    with pytest.raises(LayoutError, match=r"the objects in 'c' \(Sofa\) point to 'LivingRoom'"):
        HouseLayout.from_json(data, kb=KB)
    # Two stoves (one through backoff) outweigh the sofa.
    for ident, cls, x in (("s1", "Stove", 10.5), ("s2", "GasStove", 9.8)):
        stove = _obj(id=ident, room="c", pose=[x, 0.5, 0.0], footprint=[0.5, 0.5])
        data["objects"].append(stove | {"class": cls})
    assert len(HouseLayout.from_json(data, kb=KB).objects_in("c")) == 3


def test_one_recognisable_target_room_is_enough():
    data = base()
    data["rooms"][1]["class"] = "Kitchen"  # an empty kitchen on the way to one with an oven
    layout = HouseLayout.from_json(data, kb=KB)
    assert [r.id for r in layout.rooms_of_class("Kitchen")] == ["b", "c"]
    data["objects"] = data["objects"][:1]
    with pytest.raises(LayoutError, match=r"'b' holds no object; 'c' holds no object$"):
        HouseLayout.from_json(data, kb=KB)


def test_subclass_accepted_through_backoff():
    data = base()
    data["objects"][1]["class"] = "GasStove"
    assert HouseLayout.from_json(data, kb=KB).objects[1].object_class == "GasStove"


def test_touching_objects_do_not_overlap_but_rotated_ones_can():
    data = base()
    data["objects"].append(_obj(pose=[2.2, 3.4, 0.0], footprint=[0.8, 0.8]))  # x from 1.8: touches
    HouseLayout.from_json(data, kb=KB)
    data["objects"][-1]["pose"] = [2.3, 3.25, math.pi / 4]  # corner swings into the sofa
    with pytest.raises(LayoutError, match=r"^objects\[2\]: object 'x' overlaps object 'sofa'"):
        HouseLayout.from_json(data, kb=KB)


def test_lookups():
    layout = HouseLayout.from_json(base(), kb=KB)
    assert layout.room("b").room_class == "Hallway"
    assert layout.door("d2").rooms == ("b", "c")
    assert [r.id for r in layout.rooms_of_class("Kitchen")] == ["c"]
    assert [d.id for d in layout.doors_of("b")] == ["d1", "d2"]
    assert [d.id for d in layout.doors_of("a")] == ["d1"]
    assert layout.room_at(1.0, 1.0).id == "a"
    assert layout.room_at(9.0, 3.9).id == "c"
    assert layout.room_at(13.0, 1.0) is None
    assert layout.door_normal("d1", "a") == (-1.0, 0.0)
    assert layout.door_normal("d1", "b") == (1.0, 0.0)
    assert layout.door_front("d1", "a") == pytest.approx((3.3, 2.0))
    assert layout.door_front("d2", "c", distance=0.9) == pytest.approx((8.9, 2.0))
    assert layout.other_room("d2", "c") == "b"
    (p, q) = layout.door_segment("d1")
    assert (*p, *q) == pytest.approx((4.0, 1.55, 4.0, 2.45))
    with pytest.raises(LayoutLookupError, match="no room 'zz'"):
        layout.room("zz")
    with pytest.raises(LayoutLookupError, match="does not open into room 'c'"):
        layout.door_normal("d1", "c")


def test_door_normal_on_a_horizontal_wall():
    data = base()
    data["rooms"][2]["rect"] = [4.0, 4.0, 8.0, 8.0]  # c above b now
    data["doors"][1]["position"] = [6.0, 4.0]
    data["objects"][1]["pose"] = [7.5, 7.5, 0.0]  # the oven goes along with its kitchen
    layout = HouseLayout.from_json(data, kb=KB)
    assert layout.door_normal("d2", "c") == (0.0, 1.0)
    assert layout.door_normal("d2", "b") == (0.0, -1.0)


def test_wall_segments_share_walls_once_and_cut_gaps():
    layout = HouseLayout.from_json(base(), kb=KB)
    walls = set(layout.wall_segments())
    expected = {
        ((0.0, 0.0), (0.0, 4.0)),
        ((12.0, 0.0), (12.0, 4.0)),
        ((0.0, 0.0), (12.0, 0.0)),
        ((0.0, 4.0), (12.0, 4.0)),
        ((4.0, 0.0), (4.0, 1.55)),
        ((4.0, 2.45), (4.0, 4.0)),
        ((8.0, 0.0), (8.0, 1.55)),
        ((8.0, 2.45), (8.0, 4.0)),
    }
    assert len(layout.wall_segments()) == len(expected)
    for seg in expected:
        assert any(
            all(math.isclose(a, b) for a, b in zip(sum(seg, ()), sum(w, ()), strict=True))
            for w in walls
        ), seg


def test_cli_validate_and_generate(tmp_path, capsys):
    good = tmp_path / "row.json"
    HouseLayout.from_json(base(), kb=KB).save(good)
    out = tmp_path / "gen.json"
    assert (
        main(
            [
                "layout",
                "generate",
                "--seed",
                "5",
                "--rooms",
                "6",
                "--family",
                "eval",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert HouseLayout.from_json(out).name == "eval-5-r6"
    assert main(["layout", "validate", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("valid: eval-5-r6: 6 rooms")
    bad = tmp_path / "bad.json"
    data = base()
    data["doors"][1]["rooms"][1] = "r9"
    bad.write_text(json.dumps(data), encoding="utf-8")
    assert main(["layout", "validate", str(bad)]) == 2
    assert "doors[1].rooms[1]: no room 'r9'" in capsys.readouterr().err
    assert main(["layout", "generate", "--seed", "1", "--rooms", "30", "--out", str(out)]) == 2


def test_cli_survey_counts_the_valid_draws_and_lists_the_rejected(capsys, monkeypatch):
    from wrra.commands import layout as command
    from wrra.envs.generator import draw_layout

    rejected = {"stress-1"}
    real_validate = HouseLayout.validate

    def validate(self, kb=None):  # reject one house to see it listed
        if self.name in rejected:
            raise LayoutError.of(["rooms[2]: closed", "doors[0].width: narrow"])
        return real_validate(self, kb)

    monkeypatch.setattr(HouseLayout, "validate", validate)
    assert main(["layout", "survey", "--family", "stress", "--houses", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [
        "rejected stress-1: rooms[2]: closed; doors[0].width: narrow",
        "stress: 2 of 3 draws valid (66.7%)",
    ]
    assert command.draw_layout is draw_layout


def test_cli_generate_writes_held_out_families_and_refuses_odd_targets(tmp_path, capsys):
    out = tmp_path / "grid.json"
    assert main(["layout", "generate", "--seed", "2", "--family", "grid", "--out", str(out)]) == 0
    assert HouseLayout.from_json(out).name == "grid-2"
    for target, why in (
        (tmp_path, "not a regular file"),
        (tmp_path / "no" / "x.json", "no folder"),
    ):
        assert main(["layout", "generate", "--seed", "2", "--out", str(target)]) == 2
        assert why in capsys.readouterr().err
    assert tmp_path.is_dir() and sorted(p.name for p in tmp_path.iterdir()) == ["grid.json"]
