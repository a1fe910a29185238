"""The paper's case study with the shipped knowledge base (skipped until it ships)."""

from __future__ import annotations

import pytest
from perception_stubs import obj, percept, result

from wrra.errors import KnowledgeBaseError, UnknownConceptError
from wrra.perception import SituationInference
from wrra.relational.logic import Atom


@pytest.fixture(scope="module")
def kb():
    omics = pytest.importorskip("wrra.kb.omics")
    try:
        return omics.OmicsKB.load()
    except KnowledgeBaseError as exc:
        pytest.skip(f"shipped knowledge base not available: {exc}")


def test_case_study_with_the_omics_kb(kb) -> None:
    inference = SituationInference(kb, "Kitchen")
    s1 = inference.reset(percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")]))
    assert str(s1) == (
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()"
    )
    assert sum(inference.posterior.values()) == pytest.approx(1.0)
    inference.update(Atom("findDoor"), result(doors=["d1"]))
    inference.update(Atom("goToDoor", ("d1",)), result(doors=["d1"], at_door="d1"))
    s4 = inference.update(Atom("goToNextPlace", ("p2",)), result(crossed="d1"))
    assert str(s4) == "inUnknownRoom()"
    s5 = inference.update(
        Atom("exploration"), result(seen=[obj("oven1", "Oven"), obj("freezer1", "Freezer")])
    )
    assert str(s5) == "inRoom(kitchen) ∧ inTargetRoom()"


def test_unknown_class_is_refused_by_the_kb(kb) -> None:
    inference = SituationInference(kb, "Kitchen")
    with pytest.raises(UnknownConceptError):
        inference.reset(percept([obj("x1", "NoSuchThingAtAll")]))


def test_posterior_from_a_small_omicskb() -> None:
    omics = pytest.importorskip("wrra.kb.omics")
    kb = omics.OmicsKB.from_counts(
        {"LivingRoom": {"Sofa": 3, "Armchair": 2}, "Kitchen": {"Oven": 3, "Freezer": 2}}
    )
    inference = SituationInference(kb, "Kitchen")
    s = inference.reset(percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")]))
    assert str(s) == (
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()"
    )
    # Lidstone, λ = 0.5, V = 4: P̂(Sofa | L) = 3.5/7, P̂(Sofa | K) = 0.5/7, so
    # P(L | Sofa) = 7/8; likewise P(L | Armchair) = 2.5/3 = 5/6. Product rule:
    # L ∝ 35/48, K ∝ 1/48, so P(L | Sofa, Armchair) = 35/36.
    assert inference.posterior == pytest.approx({"LivingRoom": 35 / 36, "Kitchen": 1 / 36})
    assert inference.semantic_map.place("p1").room == "LivingRoom"
