"""Property tests: random walks through random tree-shaped houses.

In a tree-shaped house every place the robot enters is a distinct room, so the test
can check the inferred situation against the ground truth it tracks itself.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from perception_stubs import TABLE, TableKB, obj, percept, result

from wrra.perception import SituationInference
from wrra.perception.situation_inference import BELIEF_THRESHOLD
from wrra.relational.logic import Atom

ROOMS = TableKB.rooms
CLASSES = sorted(TABLE)


@st.composite
def houses(draw: st.DrawFn) -> tuple[dict[str, tuple[int, int]], dict[int, list[tuple[str, str]]]]:
    """Doors ``d<i>`` joining room i to an earlier room; each room's objects."""
    n = draw(st.integers(2, 5))
    doors = {f"d{i}": (draw(st.integers(0, i - 1)), i) for i in range(1, n)}
    objects = {
        r: [
            (f"o{r}_{k}", cls)
            for k, cls in enumerate(draw(st.lists(st.sampled_from(CLASSES), max_size=3)))
        ]
        for r in range(n)
    }
    return doors, objects


def expected_room(classes: list[str]) -> str | None:
    if not classes:
        return None
    scores = {r: math.prod(TABLE[c][r] for c in classes) for r in ROOMS}
    return max(sorted(ROOMS), key=lambda r: scores[r])


def expected_confidence(classes: list[str], room: str) -> float:
    scores = {r: math.prod(TABLE[c][r] for c in classes) for r in ROOMS}
    return scores[room] / sum(scores.values())


@settings(max_examples=60)
@given(house=houses(), data=st.data())
def test_random_walk_matches_ground_truth(house, data) -> None:
    doors, objects = house
    target = data.draw(st.sampled_from(ROOMS))
    inference = SituationInference(TableKB(), target)
    room = 0
    seen_in: dict[int, dict[str, str]] = {r: {} for r in objects}
    crossed: set[str] = set()
    place_of_room: dict[int, str] = {}
    known_doors: dict[int, set[str]] = {r: set() for r in objects}
    explored: set[int] = set()

    def sample_view(r: int) -> tuple[list, list[str], str | None]:
        mine = sorted(d for d, ends in doors.items() if r in ends)
        shown = data.draw(st.lists(st.sampled_from(objects[r]), unique=True)) if objects[r] else []
        seen_doors = data.draw(st.lists(st.sampled_from(mine), unique=True)) if mine else []
        at = data.draw(st.sampled_from([None, *seen_doors]))
        return [obj(i, c) for i, c in shown], seen_doors, at

    shown, seen_doors, at = sample_view(room)
    situation = inference.reset(percept(shown, seen_doors, at))
    for step in range(data.draw(st.integers(0, 8)) + 1):
        for d in shown:
            seen_in[room][d.object_id] = d.object_class
        known_doors[room] |= set(seen_doors)
        place_of_room.setdefault(room, inference.current_place)
        # The place-to-room map is a bijection in a tree-shaped house.
        assert place_of_room[room] == inference.current_place
        assert len(set(place_of_room.values())) == len(place_of_room)
        places = [p.id for p in inference.semantic_map.places]
        assert places == [f"p{i + 1}" for i in range(len(places))]

        classes = list(seen_in[room].values())
        believed = expected_room(classes)
        assert inference.believed_room == believed
        atoms = situation.atoms
        # inRoom at the belief threshold, or below it once the room has been explored
        # (nothing more to see there); never terminal at reset.
        confident = believed is not None and (
            expected_confidence(classes, believed) >= BELIEF_THRESHOLD - 1e-12 or room in explored
        )
        if believed == target and step == 0:
            confident = False
        assert not (Atom("uncertainRoom") in atoms and any(a.predicate == "inRoom" for a in atoms))
        if believed is None:
            assert Atom("inUnknownRoom") in atoms
            with_doors = room in explored
        elif not confident:
            assert Atom("uncertainRoom") in atoms
            assert not any(a.predicate in ("inRoom", "inTargetRoom") for a in atoms)
            with_doors = True
        else:
            assert Atom("inRoom", (believed.lower(),)) in atoms
            if believed == target:
                assert str(situation) == f"inRoom({believed.lower()}) ∧ inTargetRoom()"
                assert inference.valid_behaviors() == ()
                return
            assert Atom("nonTargetRoom", (believed.lower(),)) in atoms
            with_doors = True
        expected = set()
        if with_doors:
            expected.add(Atom("seeDoors") if seen_doors else Atom("seeNoDoors"))
            for d in seen_doors:
                expected.add(Atom("seeVisitedDoor" if d in crossed else "seeNonVisitedDoor", (d,)))
            # Only a place whose doors were surveyed (here: explored) can have them all.
            all_visited = room in explored and known_doors[room] and known_doors[room] <= crossed
            expected.add(Atom("allDoorsVisited" if all_visited else "notAllDoorsVisited"))
        room_atoms = {
            a
            for a in atoms
            if a.predicate in ("inRoom", "nonTargetRoom", "inUnknownRoom", "uncertainRoom")
        }
        next_atoms = {a for a in atoms if a.predicate == "seeNextPlace"}
        assert atoms - room_atoms - next_atoms == expected
        assert len(next_atoms) == (1 if with_doors and at is not None else 0)
        valid = inference.valid_behaviors()
        assert list(valid) == sorted(valid, key=str)
        for a in next_atoms:
            assert Atom("goToNextPlace", a.args) in valid
            assert inference.door_to(a.args[0]) == at
            far = doors[at][0] if doors[at][1] == room else doors[at][1]
            if far in place_of_room:
                assert a.args[0] == place_of_room[far]

        # Next behavior: maybe cross a door of this room.
        mine = sorted(d for d, ends in doors.items() if room in ends)
        door = data.draw(st.sampled_from([None, *mine]))
        behavior = data.draw(st.sampled_from([Atom("findDoor"), Atom("exploration")]))
        before = []
        if door is not None:
            before, _, _ = sample_view(room)
            for d in before:
                seen_in[room][d.object_id] = d.object_class
            crossed.add(door)
            room = doors[door][0] if doors[door][1] == room else doors[door][1]
        shown, seen_doors, at = sample_view(room)
        if behavior.predicate == "exploration":
            explored.add(room)
        situation = inference.update(
            behavior, result(seen=shown, doors=seen_doors, at_door=at, crossed=door, before=before)
        )
        assert step < 9
