"""Situation inference on small hand-made episodes: exact expected atom sets."""

from __future__ import annotations

import pytest
from perception_stubs import TableKB, obj, percept, result

from wrra.errors import UnknownConceptError
from wrra.perception import PerceptionError, SituationInference
from wrra.perception.detections import Outcome
from wrra.relational.logic import Atom, Situation

FIND = Atom("findDoor")
EXPLORE = Atom("exploration")
SOFA = obj("sofa1", "Sofa")
BED = obj("bed1", "Bed")


def go_to(door: str) -> Atom:
    return Atom("goToDoor", (door,))


def go_next(place: str) -> Atom:
    return Atom("goToNextPlace", (place,))


def S(text: str) -> Situation:
    return Situation.parse(text)


@pytest.fixture
def inference() -> SituationInference:
    return SituationInference(TableKB(), "Kitchen")


def test_no_object_and_not_explored_is_only_inunknownroom(
    inference: SituationInference,
) -> None:
    assert inference.reset(percept(doors=["d1"], at_door="d1")) == S("inUnknownRoom()")
    assert inference.valid_behaviors() == (EXPLORE, FIND, go_to("d1"))
    # No seeNextPlace atom, so nothing was reserved beyond d1.
    assert [p.id for p in inference.semantic_map.places] == ["p1"]


def test_explored_empty_place_gets_door_atoms(inference: SituationInference) -> None:
    inference.reset(percept())
    s = inference.update(EXPLORE, result(doors=["d2", "d1"]))
    assert s == S(
        "inUnknownRoom() ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)"
    )
    s = inference.update(go_to("d2"), result(doors=["d2"], at_door="d2"))
    assert s == S(
        "inUnknownRoom() ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(d2)"
        " ∧ seeNextPlace(p2)"
    )
    assert inference.valid_behaviors() == (
        EXPLORE,
        FIND,
        go_to("d2"),
        go_next("p2"),
    )


def test_explored_flag_is_per_place(inference: SituationInference) -> None:
    inference.reset(percept())
    inference.update(EXPLORE, result(doors=["d1"], at_door="d1"))
    assert inference.is_explored("p1")
    s = inference.update(go_next("p2"), result(crossed="d1", doors=["d1"]))
    assert s == S("inUnknownRoom()")
    assert not inference.is_explored()


def test_all_doors_visited_only_after_a_survey(inference: SituationInference) -> None:
    inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    inference.update(go_next("p2"), result(crossed="d1", seen=[BED], doors=["d1"]))
    # In p2 the only door known is d1, just passed; nobody has looked for others yet.
    assert inference.situation == S(
        "inRoom(bedroom) ∧ nonTargetRoom(bedroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeVisitedDoor(d1)"
    )
    s = inference.update(Atom("exploration"), result(doors=[], doors_during=["d1"]))
    # Looked around: d1 is the only door, and it is visited.
    assert s == S("inRoom(bedroom) ∧ nonTargetRoom(bedroom) ∧ seeNoDoors() ∧ allDoorsVisited()")
    s = inference.update(go_to("d1"), result(doors=["d1"], at_door="d1"))
    # Beyond d1 from p2 is p1, known from the crossing: no new place.
    assert s == S(
        "inRoom(bedroom) ∧ nonTargetRoom(bedroom) ∧ seeDoors() ∧ allDoorsVisited()"
        " ∧ seeVisitedDoor(d1) ∧ seeNextPlace(p1)"
    )
    assert inference.door_to("p1") == "d1"
    s = inference.update(go_next("p1"), result(crossed="d1", doors=["d1"]))
    assert inference.current_place == "p1"
    assert s == S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeVisitedDoor(d1)"
    )
    # A findDoor that searched in vain is a survey too.
    s = inference.update(Atom("findDoor"), result(doors=["d1"], outcome=Outcome.FAILED))
    assert s == S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ allDoorsVisited()"
        " ∧ seeVisitedDoor(d1)"
    )
    assert [p.id for p in inference.semantic_map.places] == ["p1", "p2"]


def test_doors_seen_during_a_behavior_become_known(inference: SituationInference) -> None:
    inference.reset(percept([SOFA]))
    s = inference.update(Atom("exploration"), result(doors=[], doors_during=["d1", "d2"]))
    assert inference.known_doors() == frozenset({"d1", "d2"})
    assert "notAllDoorsVisited()" in s


def test_known_unvisited_door_not_seen_now_keeps_notalldoorsvisited(
    inference: SituationInference,
) -> None:
    inference.reset(percept([SOFA], doors=["d1", "d2"]))
    inference.update(go_to("d1"), result(doors=["d1"], at_door="d1"))
    s = inference.update(go_next("p2"), result(crossed="d1"))
    s = inference.update(go_next("p1"), result(crossed="d1", doors=["d1"]))
    assert s == S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeVisitedDoor(d1)"
    )
    assert inference.known_doors() == frozenset({"d1", "d2"})


def test_reserved_place_id_is_used_when_passing(inference: SituationInference) -> None:
    inference.reset(percept([SOFA], doors=["d1", "d2"], at_door="d1"))
    assert "seeNextPlace(p2)" in inference.situation
    inference.update(go_to("d2"), result(doors=["d1", "d2"], at_door="d2"))
    assert "seeNextPlace(p3)" in inference.situation
    # Back at d1, the place beyond it is still p2.
    inference.update(go_to("d1"), result(doors=["d1", "d2"], at_door="d1"))
    assert inference.situation.with_predicate("seeNextPlace") == (Atom("seeNextPlace", ("p2",)),)
    inference.update(go_next("p2"), result(crossed="d1"))
    assert inference.current_place == "p2"
    assert [p.id for p in inference.semantic_map.places] == ["p1", "p2", "p3"]


def test_crossing_an_unannounced_door_makes_a_new_place(
    inference: SituationInference,
) -> None:
    inference.reset(percept([SOFA]))
    s = inference.update(FIND, result(crossed="d4", doors=["d4"]))
    assert inference.current_place == "p2"
    assert s == S("inUnknownRoom()")
    assert inference.semantic_map.door("d4").visited


def test_objects_before_crossing_go_to_the_old_place(inference: SituationInference) -> None:
    inference.reset(percept())
    inference.update(
        EXPLORE,
        result(before=[obj("oven1", "Oven")], crossed="d1", seen=[SOFA], final_objects=[SOFA]),
    )
    assert inference.objects("p1") == (("oven1", "Oven"),)
    assert inference.objects() == (("sofa1", "Sofa"),)
    assert inference.believed_room == "LivingRoom"


def test_target_room_is_whole_situation(inference: SituationInference) -> None:
    s = inference.reset(percept([obj("oven1", "Oven")], doors=["d1"]))
    # Never terminal at reset: the robot looks before it commits.
    assert s == S("uncertainRoom() ∧ seeDoors() ∧ seeNonVisitedDoor(d1) ∧ notAllDoorsVisited()")
    assert not inference.is_terminal and EXPLORE in inference.valid_behaviors()
    s = inference.update(EXPLORE, result(doors=["d1"]))
    assert s == S("inRoom(kitchen) ∧ inTargetRoom()")
    assert inference.is_terminal
    assert inference.valid_behaviors() == ()


def test_objects_accumulate_over_visits(inference: SituationInference) -> None:
    inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    assert inference.believed_room == "LivingRoom"
    inference.update(go_next("p2"), result(crossed="d1", doors=["d1"], at_door="d1"))
    inference.update(go_next("p1"), result(crossed="d1"))
    # Sofa and bed: products 0.2·0.8, 0.7·0.15, 0.1·0.05 → Bedroom wins 0.16 to 0.105.
    inference.update(EXPLORE, result(seen=[BED]))
    assert inference.current_place == "p1"
    assert inference.objects() == (("sofa1", "Sofa"), ("bed1", "Bed"))
    assert inference.believed_room == "Bedroom"
    total = 0.16 + 0.105 + 0.005
    assert inference.posterior == pytest.approx(
        {"Bedroom": 0.16 / total, "LivingRoom": 0.105 / total, "Kitchen": 0.005 / total}
    )


def test_every_object_instance_counts_once(inference: SituationInference) -> None:
    # Two sofas and a bed: 0.7·0.7·0.15 = 0.0735 beats 0.2·0.2·0.8 = 0.032.
    inference.reset(percept([SOFA, obj("sofa2", "Sofa"), BED]))
    assert inference.believed_room == "LivingRoom"
    # Seeing the same ids again changes nothing.
    inference.update(EXPLORE, result(seen=[SOFA, obj("sofa2", "Sofa")], final_objects=[SOFA]))
    assert inference.objects() == (("sofa1", "Sofa"), ("sofa2", "Sofa"), ("bed1", "Bed"))
    assert inference.believed_room == "LivingRoom"


def test_posterior_is_asked_only_when_objects_change() -> None:
    kb = TableKB()
    inference = SituationInference(kb, "Kitchen")
    inference.reset(percept([SOFA, BED]))
    asked = [c for c in kb.calls if len(c) > 1]
    assert asked == [("Bed", "Sofa")]
    for _ in range(3):
        inference.update(FIND, result(seen=[SOFA], doors=["d1"]))
    assert [c for c in kb.calls if len(c) > 1] == [("Bed", "Sofa")]
    inference.update(EXPLORE, result(seen=[obj("armchair1", "Armchair")]))
    assert [c for c in kb.calls if len(c) > 1] == [("Bed", "Sofa"), ("Armchair", "Bed", "Sofa")]


def test_at_door_not_seen_gives_no_next_place(inference: SituationInference) -> None:
    s = inference.reset(percept([SOFA], doors=["d2"], at_door="d1"))
    assert s == S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeNonVisitedDoor(d2)"
    )
    with pytest.raises(PerceptionError, match="not at a door"):
        inference.door_to("p2")


def test_door_to_names_the_door_it_is_at(inference: SituationInference) -> None:
    inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    with pytest.raises(PerceptionError, match=r"'p7'.*door d1, which leads to p2"):
        inference.door_to("p7")


def test_reset_starts_a_new_episode(inference: SituationInference) -> None:
    inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    inference.update(go_next("p2"), result(crossed="d1"))
    # The same id may be a different class in a new layout.
    s = inference.reset(percept([obj("sofa1", "Oven")]))
    assert s == S("uncertainRoom() ∧ seeNoDoors() ∧ notAllDoorsVisited()")
    assert inference.believed_room == "Kitchen"
    assert inference.current_place == "p1"
    assert [p.id for p in inference.semantic_map.places] == ["p1"]


def test_behavior_may_be_given_as_text(inference: SituationInference) -> None:
    inference.reset(percept())
    s = inference.update("exploration()", result(doors=["d1"]))
    assert "seeDoors()" in s


def test_update_before_reset_is_an_error(inference: SituationInference) -> None:
    with pytest.raises(PerceptionError, match=r"reset"):
        inference.update(FIND, result())
    with pytest.raises(PerceptionError, match=r"reset"):
        _ = inference.situation


def test_unknown_target_is_an_error() -> None:
    with pytest.raises(UnknownConceptError, match=r"'Garage'.*Bedroom, Kitchen, LivingRoom"):
        SituationInference(TableKB(), "Garage")


def test_unknown_object_class_changes_nothing(inference: SituationInference) -> None:
    before = inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    with pytest.raises(UnknownConceptError, match="Unicorn"):
        inference.update(
            go_next("p2"),
            result(before=[BED], crossed="d1", seen=[obj("u1", "Unicorn")]),
        )
    assert inference.situation == before
    assert inference.current_place == "p1"
    assert inference.objects() == (("sofa1", "Sofa"),)
    assert not inference.semantic_map.door("d1").visited


def test_object_changing_class_is_an_error(inference: SituationInference) -> None:
    inference.reset(percept([SOFA]))
    with pytest.raises(PerceptionError, match=r"'sofa1'.*'Bed'.*'Sofa'"):
        inference.update(EXPLORE, result(seen=[obj("sofa1", "Bed")]))
    with pytest.raises(PerceptionError, match=r"'bed2'.*both"):
        inference.update(EXPLORE, result(seen=[obj("bed2", "Bed"), obj("bed2", "Sofa")]))
    assert inference.objects() == (("sofa1", "Sofa"),)


def test_pickling_keeps_the_episode(inference: SituationInference) -> None:
    import pickle

    inference.reset(percept([SOFA], doors=["d1"], at_door="d1"))
    copy = pickle.loads(pickle.dumps(inference))
    assert copy.situation == inference.situation
    s = copy.update(go_next("p2"), result(crossed="d1"))
    assert s == S("inUnknownRoom()")
    assert copy.current_place == "p2"
    assert inference.current_place == "p1"
