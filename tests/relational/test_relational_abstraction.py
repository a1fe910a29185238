"""Abstraction φ, abstract behaviors, grounding and matching."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.navigation.vocabulary import PREDICATE_ARITY
from wrra.relational import (
    Atom,
    Situation,
    abstract,
    abstract_behavior,
    canonical_renaming,
    grounding,
    is_variable,
    match,
)

P = Situation.parse
A = Atom.parse

SIT1 = "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()"
SIT3 = (
    "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "
    "seeNonVisitedDoor(d1) ∧ seeNextPlace(p2)"
)


# --- examples -----------------------------------------------------------------


def test_kitchen_and_livingroom_give_the_same_abstract_situation() -> None:
    kitchen = P(SIT1.replace("livingroom", "kitchen"))
    expected = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors() ∧ notAllDoorsVisited()")
    assert abstract(P(SIT1)) == expected
    assert abstract(kitchen) == expected


def test_paper_situation_3() -> None:
    assert str(abstract(P(SIT3))) == (
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "
        "seeNonVisitedDoor(Y) ∧ seeNextPlace(Z)"
    )


def test_variables_after_z_keep_distinct_names() -> None:
    doors = [f"seeVisitedDoor(d{i})" for i in range(8)]
    s = P(" ∧ ".join(["inRoom(hall)", "seeNonVisitedDoor(x1)", *doors]))
    names = {t for a in abstract(s).atoms for t in a.args}
    assert len(names) == 10 and all(is_variable(n) for n in names)
    assert {"X", "Y"} <= names  # the room, then the unvisited door


def test_canonical_renaming_maps_s_onto_phi_s() -> None:
    s = P(SIT3)
    mapping = canonical_renaming(s)
    assert mapping == {"livingroom": "X", "d1": "Y", "p2": "Z"}


def test_abstract_behavior_and_grounding_in_situation_3() -> None:
    s = P(SIT3)
    assert abstract_behavior(A("goToNextPlace(p2)"), s) == A("goToNextPlace(Z)")
    assert abstract_behavior(A("goToDoor(d1)"), s) == A("goToDoor(Y)")
    assert grounding(A("goToNextPlace(Z)"), s) == (A("goToNextPlace(p2)"),)
    assert grounding(A("findDoor()"), s) == (A("findDoor()"),)


def test_interchangeable_doors_share_one_abstract_behavior() -> None:
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d2) ∧ seeNonVisitedDoor(d1) ∧ seeVisitedDoor(d3)")
    a1 = abstract_behavior(A("goToDoor(d1)"), s)
    a2 = abstract_behavior(A("goToDoor(d2)"), s)
    a3 = abstract_behavior(A("goToDoor(d3)"), s)
    assert a1 == a2 == A("goToDoor(Y)")
    assert a3 == A("goToDoor(U)")
    assert grounding(a1, s) == (A("goToDoor(d1)"), A("goToDoor(d2)"))
    assert grounding(a3, s) == (A("goToDoor(d3)"),)


def test_unbound_arguments() -> None:
    s = P("inRoom(hall) ∧ seeNonVisitedDoor(d1)")
    # A constant the situation does not have becomes a fresh variable ...
    assert abstract_behavior(A("goToNextPlace(p9)"), s) == A("goToNextPlace(Z)")
    # ... and a variable φ(s) does not have grounds to nothing.
    assert grounding(A("goToNextPlace(Z)"), s) == ()
    assert grounding(A("goToDoor(W)"), s) == ()


def test_binary_atoms_are_told_apart_by_refinement() -> None:
    # a -> b -> c: the three terms have different roles.
    s = P("conn(a, b) ∧ conn(b, c)")
    t = P("conn(q, r) ∧ conn(p, q)")
    assert abstract(s) == abstract(t)
    mapping = canonical_renaming(s)
    assert len(set(mapping.values())) == 3
    # a two-cycle and a path of length two are not renamings of each other
    assert abstract(P("conn(a, b) ∧ conn(b, a)")) != abstract(P("conn(a, b) ∧ conn(b, c)"))


def test_empty_and_zero_arity_situations() -> None:
    assert abstract(Situation()) == Situation()
    assert abstract(P("seeDoors() ∧ inTargetRoom()")) == P("seeDoors() ∧ inTargetRoom()")


# --- match --------------------------------------------------------------------


def test_match_is_partial_and_lists_every_substitution() -> None:
    s = P(
        "inRoom(hall) ∧ nonTargetRoom(hall) ∧ seeNonVisitedDoor(d2) ∧ seeNonVisitedDoor(d1) ∧ "
        "seeNextPlace(p3)"
    )
    assert match(P("seeNonVisitedDoor(Y) ∧ seeNextPlace(Z)"), s) == [
        {"Y": "d1", "Z": "p3"},
        {"Y": "d2", "Z": "p3"},
    ]
    assert match([A("inRoom(X)"), A("nonTargetRoom(X)")], s) == [{"X": "hall"}]


def test_match_constants_repeated_variables_and_failure() -> None:
    s = P("conn(a, a) ∧ conn(a, b) ∧ seeDoors()")
    assert match(P("conn(X, X)"), s) == [{"X": "a"}]
    assert match(P("conn(a, Y)"), s) == [{"Y": "a"}, {"Y": "b"}]
    assert match(P("seeDoors()"), s) == [{}]
    assert match(Situation(), s) == [{}]
    assert match(P("seeNoDoors()"), s) == []
    assert match(P("conn(X, Y) ∧ conn(Y, c)"), s) == []
    # two variables may bind the same constant
    assert {"X": "a", "Y": "a"} in match(P("conn(X, Y)"), s)


# --- properties ---------------------------------------------------------------

POOL = ("a1", "b2", "c3", "d4", "e5", "kitchen", "hall")
FRESH = ("z9", "y8", "x7", "w6", "v5", "u4", "t3")


@st.composite
def situations(draw: st.DrawFn, pool: tuple[str, ...] = POOL) -> Situation:
    atoms = set()
    for name in draw(st.lists(st.sampled_from(sorted(PREDICATE_ARITY)), max_size=8)):
        args = tuple(draw(st.sampled_from(pool)) for _ in range(PREDICATE_ARITY[name]))
        atoms.add(Atom(name, args))
    return Situation(frozenset(atoms))


@st.composite
def situation_and_behavior(draw: st.DrawFn) -> tuple[Situation, Atom]:
    s = draw(situations())
    constants = s.constants
    options = [Atom("findDoor"), Atom("exploration")]
    options += [Atom(b, (c,)) for b in ("goToDoor", "goToNextPlace") for c in constants]
    return s, draw(st.sampled_from(options))


def rename(s: Situation, mapping: dict[str, str]) -> Situation:
    return Situation(frozenset(a.substitute(mapping) for a in s.atoms))


@settings(max_examples=150)
@given(situation_and_behavior())
def test_grounding_gives_back_the_abstracted_behavior(case: tuple[Situation, Atom]) -> None:
    s, b = case
    alpha = abstract_behavior(b, s)
    assert alpha.is_ground is (b.arity == 0)
    assert b in grounding(alpha, s)


@settings(max_examples=150)
@given(situation_and_behavior(), st.permutations(FRESH))
def test_phi_is_invariant_under_renaming_constants(
    case: tuple[Situation, Atom], image: list[str]
) -> None:
    s, b = case
    bijection = dict(zip(POOL, image, strict=True))
    renamed = rename(s, bijection)
    assert abstract(renamed) == abstract(s)
    assert abstract_behavior(b.substitute(bijection), renamed) == abstract_behavior(b, s)


@settings(max_examples=150)
@given(situations())
def test_phi_keeps_the_atoms_and_is_idempotent(s: Situation) -> None:
    sigma = abstract(s)
    assert len(sigma) == len(s)
    assert all(is_variable(t) for a in sigma.atoms for t in a.args)
    assert abstract(sigma) == sigma
    assert rename(s, canonical_renaming(s)) == sigma


def _isomorphic(s: Situation, t: Situation) -> bool:
    """Brute force over every bijection of the terms (independent of φ)."""
    ts, tt = s.constants, t.constants
    if len(ts) != len(tt) or len(s) != len(t):
        return False
    return any(
        rename(s, dict(zip(ts, perm, strict=True))) == t for perm in itertools.permutations(tt)
    )


@st.composite
def graphs(draw: st.DrawFn) -> Situation:
    nodes = ("a", "b", "c", "d", "e")[: draw(st.integers(1, 5))]
    edges = draw(st.sets(st.tuples(st.sampled_from(nodes), st.sampled_from(nodes)), max_size=7))
    marks = draw(st.sets(st.sampled_from(nodes), max_size=2))
    atoms = {Atom("conn", e) for e in edges} | {Atom("seeVisitedDoor", (m,)) for m in marks}
    return Situation(frozenset(atoms))


@settings(max_examples=200)
@given(graphs(), graphs())
def test_phi_equal_exactly_for_renamings_with_binary_atoms(s: Situation, t: Situation) -> None:
    assert (abstract(s) == abstract(t)) == _isomorphic(s, t)


@settings(max_examples=60)
@given(graphs(), st.permutations(FRESH[:5]))
def test_phi_invariant_with_binary_atoms(s: Situation, image: list[str]) -> None:
    renamed = rename(s, dict(zip(("a", "b", "c", "d", "e"), image, strict=True)))
    assert abstract(renamed) == abstract(s)


@pytest.mark.parametrize(
    ("situation", "behavior"),
    [
        (SIT1, "findDoor()"),
        (SIT3, "goToNextPlace(p2)"),
        ("seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2) ∧ seeNonVisitedDoor(d3)", "goToDoor(d3)"),
    ],
)
def test_groundings_are_exactly_the_behaviors_with_that_abstraction(
    situation: str, behavior: str
) -> None:
    s = P(situation)
    alpha = abstract_behavior(A(behavior), s)
    same = [
        b
        for b in (Atom(A(behavior).predicate, (c,)) for c in s.constants)
        if A(behavior).arity and abstract_behavior(b, s) == alpha
    ] or [A(behavior)]
    assert list(grounding(alpha, s)) == sorted(same, key=str)


def test_ties_refinement_cannot_split_are_searched() -> None:
    # Every term has one successor and one predecessor, so colour refinement leaves
    # a 3-cycle and a 2-cycle in one cell; the result must not depend on which term
    # sorts first (here in the 3-cycle, there in the 2-cycle).
    s = P("conn(a, b) ∧ conn(b, c) ∧ conn(c, a) ∧ conn(d, e) ∧ conn(e, d)")
    t = P("conn(x, y) ∧ conn(y, z) ∧ conn(z, x) ∧ conn(a, b) ∧ conn(b, a)")
    assert abstract(s) == abstract(t)


@st.composite
def permutation_graphs(draw: st.DrawFn) -> Situation:
    """conn(v, π(v)) for a random permutation π: isomorphic iff same cycle type."""
    nodes = ("a", "b", "c", "d", "e", "f")[: draw(st.integers(1, 6))]
    image = draw(st.permutations(nodes))
    return Situation(frozenset(Atom("conn", (v, w)) for v, w in zip(nodes, image, strict=True)))


@settings(max_examples=100)
@given(permutation_graphs(), permutation_graphs())
def test_phi_on_graphs_refinement_cannot_split(s: Situation, t: Situation) -> None:
    assert (abstract(s) == abstract(t)) == _isomorphic(s, t)
