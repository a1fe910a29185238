"""π_ab in the paper's notation: printed most visited first, read back exactly."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.errors import PolicyFormatError
from wrra.navigation import NAVIGATION
from wrra.relational import AbstractPolicy, Atom, Situation, abstract
from wrra.relational.policy_text import format_policy, parse_policy_text

P, A = Situation.parse, Atom.parse
DOORS = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ seeNonVisitedDoor(Y)")
NO_DOORS = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors() ∧ notAllDoorsVisited()")


def policy_with_visits() -> AbstractPolicy:
    return AbstractPolicy(
        {
            DOORS: {A("goToDoor(Y)"): 0.7, A("findDoor()"): 0.3},
            NO_DOORS: {A("findDoor()"): 0.9, A("exploration()"): 0.1},
            P("inUnknownRoom()"): {A("exploration()"): 1.0},
        },
        metadata={"visits": {str(NO_DOORS): 40, str(DOORS): 12}, "episodes": 5},
    )


def test_most_visited_first_and_likeliest_behavior_first() -> None:
    lines = format_policy(policy_with_visits()).splitlines()
    assert lines[0].startswith("# π_ab: 3 abstract situations, most visited first")
    body = [line for line in lines if line.startswith("π_ab(")]
    assert body == [
        f"π_ab({NO_DOORS}, findDoor()) = 0.9",
        f"π_ab({NO_DOORS}, exploration()) = 0.1",
        f"π_ab({DOORS}, goToDoor(Y)) = 0.7",
        f"π_ab({DOORS}, findDoor()) = 0.3",
        "π_ab(inUnknownRoom(), exploration()) = 1",
    ]
    assert "# σ1, visited 40 times" in lines and "# σ3" in lines


def test_top_keeps_the_most_visited() -> None:
    text = format_policy(policy_with_visits(), top=1)
    assert "showing 1" in text.splitlines()[0]
    assert str(DOORS) not in text and parse_policy_text(text).row(NO_DOORS) is not None


def test_output_parses_back() -> None:
    policy = policy_with_visits()
    back = parse_policy_text(format_policy(policy), vocabulary=NAVIGATION)
    assert back.table.keys() == policy.table.keys()
    for sigma, row in policy.table.items():
        assert back.table[sigma] == pytest.approx(row, abs=1e-6)


ALPHAS = [A("findDoor()"), A("exploration()"), A("goToDoor(Y)"), A("goToNextPlace(Z)")]
SIGMAS = [
    DOORS,
    NO_DOORS,
    P("inUnknownRoom()"),
    P("inRoom(X) ∧ seeNonVisitedDoor(Y) ∧ seeNextPlace(Z)"),
    P("seeVisitedDoor(Y) ∧ seeVisitedDoor(Z) ∧ allDoorsVisited()"),
]


@st.composite
def policies(draw: st.DrawFn) -> AbstractPolicy:
    table = {}
    for sigma in draw(st.lists(st.sampled_from(SIGMAS), min_size=1, max_size=5, unique=True)):
        terms = {t for a in sigma.atoms for t in a.args}
        usable = [a for a in ALPHAS if set(a.args) <= terms]
        chosen = draw(st.lists(st.sampled_from(usable), min_size=1, unique=True))
        weights = [draw(st.floats(0.01, 1.0)) for _ in chosen]
        table[sigma] = {a: w / sum(weights) for a, w in zip(chosen, weights, strict=True)}
    return AbstractPolicy(table)


@settings(max_examples=80)
@given(policies())
def test_any_policy_round_trips_through_the_text(policy: AbstractPolicy) -> None:
    back = parse_policy_text(format_policy(policy))
    assert back.table.keys() == policy.table.keys()
    for sigma, row in policy.table.items():
        assert back.table[sigma] == pytest.approx(row, rel=1e-5)


def test_renamed_variables_read_as_the_same_policy() -> None:
    text = "π_ab(inRoom(R) ∧ seeNonVisitedDoor(D), goToDoor(D)) = 1"
    assert parse_policy_text(text).row(abstract(P("inRoom(r) ∧ seeNonVisitedDoor(d)"))) == {
        A("goToDoor(Y)"): 1.0
    }


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("", "no π_ab line"),
        ("π_ab(inRoom(X), findDoor()) = 0.5", "sum to 0.5"),
        ("pi(inRoom(X), findDoor()) = 1", "line 1: expected"),
        ("π_ab(inRoom(X, findDoor()) = 1", "line 1"),
        ("π_ab(inRoom(X), findDoor()) = x", "line 1"),
        ("π_ab(inRoom(X), fly()) = 1", "unknown behavior 'fly'"),
        ("π_ab(inRoom(X), goToDoor(Q)) = 1", "variable(s) Q"),
        ("π_ab(inRoom(X), findDoor()) = 0.5\nπ_ab(inRoom(X), findDoor()) = 0.5", "line 2"),
    ],
)
def test_bad_text(text: str, problem: str) -> None:
    with pytest.raises(PolicyFormatError, match=problem.replace("(", r"\(").replace(")", r"\)")):
        parse_policy_text(text, vocabulary=NAVIGATION, where="t.txt")
