"""Class-hierarchy backoff and unknown classes."""

from __future__ import annotations

import pytest

from wrra.kb import ClassHierarchy, OmicsKB, Resolution, UnknownConceptError
from wrra.kb.names import KNOWROB_NEW, KNOWROB_OLD


@pytest.fixture(scope="module")
def kb() -> OmicsKB:
    return OmicsKB.load()


@pytest.mark.parametrize(
    ("detected", "used"),
    [
        ("GasStove", "Stove"),
        ("Recliner", "Armchair"),
        ("Loveseat", "Sofa"),
        ("Bonsai", "PottedPlant"),
    ],
)
def test_backoff_to_nearest_ancestor_with_facts(kb, detected, used):
    assert kb.resolve(detected) == Resolution(detected, used, True)
    assert kb.bayes_probability_given(detected) == kb.bayes_probability_given(used)


def test_known_class_does_not_back_off(kb):
    assert kb.resolve("Sofa") == Resolution("Sofa", "Sofa", False)


def test_posterior_says_which_class_answered(kb):
    post = kb.room_posterior(["Recliner", "Sofa"])
    assert post == kb.room_posterior(["Armchair", "Sofa"])
    assert post.resolutions == (
        Resolution("Recliner", "Armchair", True),
        Resolution("Sofa", "Sofa"),
    )
    assert post.backed_off
    assert not kb.room_posterior(["Sofa"]).backed_off


def test_full_iris_under_both_namespaces(kb):
    for ns in (KNOWROB_OLD, KNOWROB_NEW):
        assert kb.probability_given(ns + "Sofa", ns + "LivingRoom") == kb.probability_given(
            "Sofa", "LivingRoom"
        )


def test_class_without_any_ancestor_with_facts(kb):
    with pytest.raises(UnknownConceptError) as info:
        kb.room_posterior(["Stool"])
    message = str(info.value)
    assert "'Stool'" in message and "Seat" in message and "closest known names" in message


def test_misspelt_class_suggests_close_names(kb):
    with pytest.raises(UnknownConceptError, match=r"'Sofaa'.*closest known names: Sofa"):
        kb.resolve("Sofaa")
    with pytest.raises(UnknownConceptError, match="Sofa"):
        kb.resolve("sofa")


def test_unknown_concept_error_is_a_key_error(kb):
    with pytest.raises(KeyError):
        kb.resolve("Spaceship")


def test_nearest_is_breadth_first_and_ties_sort():
    h = ClassHierarchy([("A", "B"), ("B", "C"), ("A", "Z"), ("Z", "C"), ("A", "Y")])
    assert h.ancestors("A") == ("B", "Y", "Z", "C")
    # Y and Z are both one step up; B has no facts; the sorted-first of Y, Z wins.
    assert h.nearest("A", {"Z", "Y", "C"}.__contains__) == "Y"
    assert h.nearest("A", {"C"}.__contains__) == "C"
    assert h.nearest("A", set().__contains__) is None


def test_hierarchy_cycles_terminate():
    h = ClassHierarchy([("A", "B"), ("B", "A")])
    assert h.ancestors("A") == ("B",)


def test_hierarchy_from_rdf_files(tmp_path):
    from kb_files import NEW, knowrob_xml

    facts = tmp_path / "facts.rdf"
    facts.write_text(knowrob_xml([("Kitchen", "Stove"), ("LivingRoom", "Sofa")], ns=NEW), "utf-8")
    classes = tmp_path / "classes.ttl"
    classes.write_text(
        f"@prefix k: <{NEW}> .\n@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "k:GasStove rdfs:subClassOf k:Stove .\n",
        "utf-8",
    )
    kb = OmicsKB.from_rdf(facts, classes)
    assert kb.resolve("GasStove").used == "Stove"
    with pytest.raises(UnknownConceptError):
        OmicsKB.from_rdf(facts).resolve("GasStove")
