"""The paper's case study (section 3, situations 1 to 5) from hand-made records."""

from __future__ import annotations

import pytest
from perception_stubs import TableKB, obj, percept, result

from wrra.perception import SituationInference
from wrra.relational.logic import Atom, Situation

S1 = "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()"
S2 = (
    "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
    " ∧ seeNonVisitedDoor(d1)"
)
S3 = S2 + " ∧ seeNextPlace(p2)"
S4 = "inUnknownRoom()"
S5 = "inRoom(kitchen) ∧ inTargetRoom()"


def _behaviors(*texts: str) -> tuple[Atom, ...]:
    return tuple(Atom.parse(t) for t in texts)


def run_case_study(inference: SituationInference) -> list[Situation]:
    """Feed the five steps of the case study; return the five situations."""
    s1 = inference.reset(percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")]))
    s2 = inference.update(Atom("findDoor"), result(doors=["d1"]))
    s3 = inference.update(Atom("goToDoor", ("d1",)), result(doors=["d1"], at_door="d1"))
    # The door marker of d1 is mounted on both sides, so it is seen right after the
    # crossing: the situation must still be inUnknownRoom() alone.
    s4 = inference.update(Atom("goToNextPlace", ("p2",)), result(crossed="d1", doors=["d1"]))
    s5 = inference.update(
        Atom("exploration"), result(seen=[obj("oven1", "Oven"), obj("freezer1", "Freezer")])
    )
    return [s1, s2, s3, s4, s5]


@pytest.fixture
def inference() -> SituationInference:
    return SituationInference(TableKB(), "Kitchen")


def test_the_five_situations_come_out_exactly(inference: SituationInference) -> None:
    situations = run_case_study(inference)
    assert [str(s) for s in situations] == [S1, S2, S3, S4, S5]
    assert situations == [Situation.parse(t) for t in (S1, S2, S3, S4, S5)]


def test_valid_behaviors_follow_the_case_study(inference: SituationInference) -> None:
    inference.reset(percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")]))
    assert inference.valid_behaviors() == _behaviors("exploration()", "findDoor()")
    inference.update(Atom("findDoor"), result(doors=["d1"]))
    assert inference.valid_behaviors() == _behaviors("exploration()", "findDoor()", "goToDoor(d1)")
    inference.update(Atom("goToDoor", ("d1",)), result(doors=["d1"], at_door="d1"))
    assert inference.valid_behaviors() == _behaviors(
        "exploration()", "findDoor()", "goToDoor(d1)", "goToNextPlace(p2)"
    )
    assert inference.door_to("p2") == "d1"
    inference.update(Atom("goToNextPlace", ("p2",)), result(crossed="d1"))
    assert inference.current_place == "p2"
    assert inference.valid_behaviors() == _behaviors("exploration()", "findDoor()")
    inference.update(
        Atom("exploration"), result(seen=[obj("oven1", "Oven"), obj("freezer1", "Freezer")])
    )
    assert inference.is_terminal
    assert inference.valid_behaviors() == ()


def test_beliefs_along_the_case_study(inference: SituationInference) -> None:
    inference.reset(percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")]))
    assert inference.current_place == "p1"
    assert inference.believed_room == "LivingRoom"
    # Products 0.7·0.6, 0.2·0.3, 0.1·0.1 = 0.42, 0.06, 0.01; sum 0.49.
    assert inference.posterior == pytest.approx(
        {"LivingRoom": 42 / 49, "Bedroom": 6 / 49, "Kitchen": 1 / 49}
    )
    assert not inference.is_terminal
    inference.update(Atom("findDoor"), result(doors=["d1"]))
    inference.update(Atom("goToDoor", ("d1",)), result(doors=["d1"], at_door="d1"))
    inference.update(Atom("goToNextPlace", ("p2",)), result(crossed="d1"))
    assert inference.believed_room is None
    assert inference.posterior == {}
    inference.update(
        Atom("exploration"), result(seen=[obj("oven1", "Oven"), obj("freezer1", "Freezer")])
    )
    # Products 0.8·0.7, 0.1·0.2, 0.1·0.1 = 0.56, 0.02, 0.01; sum 0.59.
    assert inference.believed_room == "Kitchen"
    assert inference.posterior == pytest.approx(
        {"Kitchen": 56 / 59, "LivingRoom": 2 / 59, "Bedroom": 1 / 59}
    )


def test_map_after_the_case_study(inference: SituationInference) -> None:
    run_case_study(inference)
    m = inference.semantic_map
    assert [p.id for p in m.places] == ["p1", "p2"]
    p1, p2 = m.places
    assert (p1.room, p1.objects, p1.doors, p1.visited, p1.explored) == (
        "LivingRoom",
        ("sofa1", "armchair1"),
        ("d1",),
        True,
        False,
    )
    assert (p2.room, p2.objects, p2.doors, p2.visited, p2.explored) == (
        "Kitchen",
        ("oven1", "freezer1"),
        ("d1",),
        True,
        True,
    )
    assert [(d.id, d.visited, d.places) for d in m.doors] == [("d1", True, ("p1", "p2"))]
    assert [(c.a, c.b, c.door) for c in m.connections] == [("p1", "p2", "d1")]
    assert {(o.id, o.object_class, o.places) for o in m.objects} == {
        ("sofa1", "Sofa", ("p1",)),
        ("armchair1", "Armchair", ("p1",)),
        ("oven1", "Oven", ("p2",)),
        ("freezer1", "Freezer", ("p2",)),
    }
    assert m.current_place == "p2"


def test_situation_three_puts_the_next_place_in_the_map(inference: SituationInference) -> None:
    inference.reset(percept([obj("sofa1", "Sofa")]))
    inference.update(Atom("findDoor"), result(doors=["d1"]))
    assert [p.id for p in inference.semantic_map.places] == ["p1"]
    inference.update(Atom("goToDoor", ("d1",)), result(doors=["d1"], at_door="d1"))
    m = inference.semantic_map
    assert [(p.id, p.visited) for p in m.places] == [("p1", True), ("p2", False)]
    assert [(c.a, c.b, c.door) for c in m.connections] == [("p1", "p2", "d1")]
    assert m.door("d1").visited is False
