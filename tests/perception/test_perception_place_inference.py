"""Place inference: the argmax of the KB's product-rule posterior, memoized."""

from __future__ import annotations

import doctest

import pytest
from perception_stubs import TableKB

import wrra.perception.place_inference as place_inference
import wrra.perception.situation_inference as situation_inference
from wrra.perception import PlaceInference, RoomKB, most_likely_room


def test_argmax_of_the_posterior() -> None:
    belief = PlaceInference(TableKB()).infer(["Oven", "Sofa"])
    # Products: Kitchen 0.08, LivingRoom 0.07, Bedroom 0.02; sum 0.17.
    assert belief.room == "Kitchen"
    assert [name for name, _ in belief.posterior] == ["Bedroom", "Kitchen", "LivingRoom"]
    assert [p for _, p in belief.posterior] == pytest.approx(
        [0.02 / 0.17, 0.08 / 0.17, 0.07 / 0.17]
    )
    assert belief.probability("LivingRoom") == pytest.approx(0.07 / 0.17)
    assert belief.probability("Garage") == 0.0


def test_no_objects_is_unknown_without_asking() -> None:
    kb = TableKB()
    belief = PlaceInference(kb).infer([])
    assert belief.room is None
    assert not belief.is_known
    assert belief.as_dict() == {}
    assert kb.calls == []


def test_memo_is_by_multiset_of_classes() -> None:
    kb = TableKB()
    inference = PlaceInference(kb)
    first = inference.infer(["Sofa", "Bed", "Sofa"])
    again = inference.infer(["Bed", "Sofa", "Sofa"])
    assert again == first
    assert kb.calls == [("Bed", "Sofa", "Sofa")]
    inference.infer(["Bed", "Sofa"])
    assert len(kb.calls) == 2


def test_memo_is_bounded() -> None:
    kb = TableKB()
    inference = PlaceInference(kb, cache_size=1)
    inference.infer(["Sofa"])
    inference.infer(["Bed"])
    inference.infer(["Sofa"])
    assert kb.calls == [("Sofa",), ("Bed",), ("Sofa",)]
    with pytest.raises(ValueError, match="cache_size"):
        PlaceInference(kb, cache_size=0)


def test_ties_go_to_the_first_room_class() -> None:
    assert most_likely_room({"LivingRoom": 0.5, "Kitchen": 0.5}) == "Kitchen"
    assert most_likely_room({"Kitchen": 0.25, "LivingRoom": 0.75}) == "LivingRoom"
    with pytest.raises(ValueError, match="empty"):
        most_likely_room({})


def test_stand_in_kb_satisfies_the_protocol() -> None:
    assert isinstance(TableKB(), RoomKB)


@pytest.mark.parametrize("module", [place_inference, situation_inference])
def test_docstring_examples(module: object) -> None:
    failures, tried = doctest.testmod(module)
    assert tried > 0
    assert failures == 0
