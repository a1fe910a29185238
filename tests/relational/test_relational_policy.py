"""PaperPolicy, AbstractPolicy and RandomPolicy: distributions and sampling."""

from __future__ import annotations

import numpy as np
import pytest

from wrra.navigation import PaperPolicy
from wrra.relational import AbstractPolicy, Atom, RandomPolicy, Situation

P = Situation.parse
A = Atom.parse

LIVING = "inRoom(livingroom) ∧ nonTargetRoom(livingroom)"
CASE_STUDY = [
    # (situation, valid behaviors, the paper's behavior)
    (
        f"{LIVING} ∧ seeNoDoors() ∧ notAllDoorsVisited()",
        ["exploration()", "findDoor()"],
        "findDoor()",
    ),
    (
        f"{LIVING} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(d1)",
        ["exploration()", "findDoor()", "goToDoor(d1)"],
        "goToDoor(d1)",
    ),
    (
        f"{LIVING} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(d1) ∧ seeNextPlace(p2)",
        ["exploration()", "findDoor()", "goToDoor(d1)", "goToNextPlace(p2)"],
        "goToNextPlace(p2)",
    ),
    ("inUnknownRoom()", ["exploration()", "findDoor()"], "exploration()"),
]


def atoms(texts: list[str]) -> list[Atom]:
    return [A(t) for t in texts]


@pytest.mark.parametrize(("situation", "valid", "expected"), CASE_STUDY)
def test_paper_policy_on_the_case_study(situation: str, valid: list[str], expected: str) -> None:
    probs = PaperPolicy().probabilities(P(situation), atoms(valid))
    assert probs == {b: (1.0 if str(b) == expected else 0.0) for b in atoms(valid)}
    rng = np.random.default_rng(0)
    assert PaperPolicy().sample(P(situation), atoms(valid), rng) == A(expected)


@pytest.mark.parametrize(
    ("situation", "valid", "expected"),
    [
        # every door of this place used: go back through one
        (
            f"{LIVING} ∧ seeDoors() ∧ allDoorsVisited() ∧ seeVisitedDoor(d1)",
            ["exploration()", "findDoor()", "goToDoor(d1)"],
            {"goToDoor(d1)": 1.0},
        ),
        (
            f"{LIVING} ∧ seeDoors() ∧ allDoorsVisited() ∧ seeVisitedDoor(d1) ∧ seeNextPlace(p1)",
            ["findDoor()", "goToDoor(d1)", "goToNextPlace(p1)"],
            {"goToNextPlace(p1)": 1.0},
        ),
        (
            f"{LIVING} ∧ seeNoDoors() ∧ allDoorsVisited()",
            ["exploration()", "findDoor()"],
            {"findDoor()": 1.0},
        ),
        # doors known, none unvisited in view: look for the unvisited one
        (
            f"{LIVING} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeVisitedDoor(d1)",
            ["exploration()", "findDoor()", "goToDoor(d1)"],
            {"findDoor()": 1.0},
        ),
        # an explored room that holds no object: leave through its doors, do not
        # explore it again
        (
            "inUnknownRoom() ∧ seeNoDoors() ∧ notAllDoorsVisited()",
            ["exploration()", "findDoor()"],
            {"findDoor()": 1.0},
        ),
        (
            "inUnknownRoom() ∧ seeDoors() ∧ allDoorsVisited() ∧ seeVisitedDoor(d1)",
            ["exploration()", "findDoor()", "goToDoor(d1)"],
            {"goToDoor(d1)": 1.0},
        ),
        # every door used and the room still uncertain: look at it before leaving
        (
            "uncertainRoom() ∧ seeDoors() ∧ allDoorsVisited() ∧ seeVisitedDoor(d1)",
            ["exploration()", "findDoor()", "goToDoor(d1)"],
            {"exploration()": 1.0},
        ),
        # two unvisited doors: either, as in the paper's example
        (
            f"{LIVING} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(d1) ∧ "
            "seeNonVisitedDoor(d2)",
            ["findDoor()", "goToDoor(d1)", "goToDoor(d2)"],
            {"goToDoor(d1)": 0.5, "goToDoor(d2)": 0.5},
        ),
    ],
)
def test_paper_policy_finishes_any_house(
    situation: str, valid: list[str], expected: dict[str, float]
) -> None:
    probs = PaperPolicy().probabilities(P(situation), atoms(valid))
    assert {str(b): p for b, p in probs.items() if p > 0} == expected
    assert sum(probs.values()) == pytest.approx(1.0)


def test_paper_policy_skips_rules_without_a_valid_grounding() -> None:
    # seeNonVisitedDoor(d1) matches, but goToDoor(d1) is not valid here
    s = P(f"{LIVING} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(d1)")
    probs = PaperPolicy().probabilities(s, atoms(["exploration()", "findDoor()"]))
    assert probs == {A("exploration()"): 0.0, A("findDoor()"): 1.0}


def test_paper_policy_without_an_applicable_rule_is_uniform() -> None:
    probs = PaperPolicy().probabilities(P("inTargetRoom()"), atoms(["exploration()", "findDoor()"]))
    assert probs == {A("exploration()"): 0.5, A("findDoor()"): 0.5}


def test_paper_policy_as_a_table() -> None:
    situations = [P(s) for s, _, _ in CASE_STUDY] + [P(CASE_STUDY[0][0].replace("living", "bed"))]
    table = PaperPolicy().to_table(situations).table
    assert len(table) == 4
    assert table[P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors() ∧ notAllDoorsVisited()")] == {
        A("findDoor()"): 1.0
    }
    sigma3 = P(
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "
        "seeNonVisitedDoor(Y) ∧ seeNextPlace(Z)"
    )
    assert table[sigma3] == {A("goToNextPlace(Z)"): 1.0}
    assert table[P("inUnknownRoom()")] == {A("exploration()"): 1.0}


def test_abstract_policy_splits_alpha_over_its_groundings() -> None:
    sigma = P("inRoom(X) ∧ seeNonVisitedDoor(Y) ∧ seeNonVisitedDoor(Z)")
    policy = AbstractPolicy({sigma: {A("goToDoor(Y)"): 0.8, A("findDoor()"): 0.2}})
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)")
    valid = atoms(["exploration()", "findDoor()", "goToDoor(d1)", "goToDoor(d2)"])
    probs = policy.probabilities(s, valid)
    assert probs == pytest.approx(
        {valid[0]: 0.0, valid[1]: 0.2, valid[2]: 0.4, valid[3]: 0.4}, abs=1e-12
    )
    # only findDoor valid: the row is renormalized onto it
    assert policy.probabilities(s, [A("findDoor()")]) == {A("findDoor()"): 1.0}


def test_abstract_policy_default_is_uniform_over_abstract_behaviors() -> None:
    policy = AbstractPolicy({})
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)")
    valid = atoms(["findDoor()", "goToDoor(d1)", "goToDoor(d2)"])
    # two abstract behaviors, findDoor() and goToDoor(Y); the latter has two groundings
    assert policy.probabilities(s, valid) == {valid[0]: 0.5, valid[1]: 0.25, valid[2]: 0.25}
    assert policy.abstract_probabilities(s, valid) is None


def test_abstract_policy_keys_are_canonical() -> None:
    # variables named freely, and interchangeable doors named both ways, are merged
    policy = AbstractPolicy(
        {
            P("seeNonVisitedDoor(B) ∧ seeNonVisitedDoor(A) ∧ inRoom(R)"): {
                A("goToDoor(A)"): 0.5,
                A("goToDoor(B)"): 0.5,
            }
        }
    )
    assert policy.table == {
        P("inRoom(X) ∧ seeNonVisitedDoor(Y) ∧ seeNonVisitedDoor(Z)"): {A("goToDoor(Y)"): 1.0}
    }


@pytest.mark.parametrize(
    ("table", "problem"),
    [
        ({P("inRoom(kitchen)"): {A("findDoor()"): 1.0}}, "has constants"),
        ({P("inRoom(X)"): {A("goToDoor(d1)"): 1.0}}, "has constants"),
        ({P("inRoom(X)"): {A("findDoor()"): 0.5}}, "sum to"),
        ({P("inRoom(X)"): {A("findDoor()"): 1.5, A("exploration()"): -0.5}}, "not in [0, 1]"),
        ({P("inRoom(X)"): {}}, "empty"),
        ({P("inRoom(X)"): {A("findDoor()"): 1.0}, P("inRoom(Y)"): {A("findDoor()"): 1.0}}, "same"),
    ],
)
def test_abstract_policy_rejects_bad_tables(table: dict, problem: str) -> None:
    with pytest.raises(ValueError, match=problem.replace("[", r"\[").replace("]", r"\]")):
        AbstractPolicy(table)


def test_sampling_follows_the_probabilities() -> None:
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)")
    valid = atoms(["findDoor()", "goToDoor(d1)", "goToDoor(d2)"])
    rng = np.random.default_rng(5)
    draws = [RandomPolicy().sample(s, valid, rng) for _ in range(3000)]
    counts = [draws.count(b) / len(draws) for b in valid]
    assert counts == pytest.approx([1 / 3] * 3, abs=0.04)
    assert RandomPolicy().probabilities(s, valid) == dict.fromkeys(valid, 1 / 3)
    with pytest.raises(ValueError, match="no valid behavior"):
        RandomPolicy().sample(s, [], rng)


def test_same_seed_same_samples() -> None:
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)")
    valid = atoms(["findDoor()", "goToDoor(d1)", "goToDoor(d2)"])
    first = [PaperPolicy().sample(s, valid, rng) for rng in [np.random.default_rng(3)] * 20]
    second = [PaperPolicy().sample(s, valid, rng) for rng in [np.random.default_rng(3)] * 20]
    assert first == second
    assert set(first) == {A("goToDoor(d1)"), A("goToDoor(d2)")}
