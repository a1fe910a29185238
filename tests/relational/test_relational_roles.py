"""The role abstraction: invariance, generalization over counts, sound grounding."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.navigation.vocabulary import PREDICATE_ARITY
from wrra.relational import Atom, Situation, abstract, is_variable
from wrra.relational.roles import (
    abstract_behavior_roles,
    abstract_roles,
    collapse,
    grounding_roles,
    role_classes,
)

P = Situation.parse
A = Atom.parse

ROOM = "inRoom(hall) ∧ nonTargetRoom(hall) ∧ seeDoors() ∧ notAllDoorsVisited()"


def doors(n: int, visited: int = 0) -> Situation:
    atoms = [f"seeNonVisitedDoor(d{i})" for i in range(n)]
    atoms += [f"seeVisitedDoor(v{i})" for i in range(visited)]
    return P(" ∧ ".join([ROOM, *atoms]))


# --- examples -----------------------------------------------------------------


def test_the_number_of_doors_in_view_does_not_change_sigma() -> None:
    one = abstract_roles(doors(1))
    assert one == P(
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(Y)"
    )
    assert {abstract_roles(doors(n)) for n in range(1, 10)} == {one}
    assert {abstract_roles(doors(n, v)) for n in (1, 3, 9) for v in (1, 2, 5)} == {
        abstract_roles(doors(1, 1))
    }
    # the renaming φ tells every count apart
    assert len({abstract(doors(n)) for n in range(1, 10)}) == 9


def test_terms_that_differ_in_one_predicate_stay_apart() -> None:
    s = P(f"{ROOM} ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2) ∧ likely(d2)")
    assert role_classes(s) == (("d1",), ("d2",), ("hall",))
    assert abstract_roles(s) != abstract_roles(doors(2))
    go1, go2 = (
        abstract_behavior_roles(A("goToDoor(d1)"), s),
        abstract_behavior_roles(A("goToDoor(d2)"), s),
    )
    assert go1 != go2
    assert grounding_roles(go2, s) == (A("goToDoor(d2)"),)


def test_an_abstract_behavior_grounds_to_its_whole_class() -> None:
    s = doors(3, 2)
    go = abstract_behavior_roles(A("goToDoor(d2)"), s)
    assert go == abstract_behavior_roles(A("goToDoor(d0)"), s)
    assert grounding_roles(go, s) == (A("goToDoor(d0)"), A("goToDoor(d1)"), A("goToDoor(d2)"))
    back = abstract_behavior_roles(A("goToDoor(v1)"), s)
    assert grounding_roles(back, s) == (A("goToDoor(v0)"), A("goToDoor(v1)"))
    assert grounding_roles(A("findDoor()"), s) == (A("findDoor()"),)
    # a variable σ does not have grounds to nothing; an unseen constant is fresh
    assert grounding_roles(A("goToNextPlace(W)"), s) == ()
    assert abstract_behavior_roles(A("goToNextPlace(p9)"), s).args[0] not in {
        t for a in abstract_roles(s).atoms for t in a.args
    }


def test_binary_atoms_refine_roles_by_sets_not_counts() -> None:
    # a hub connected to two leaves and a hub connected to three: same roles
    two = P("conn(h, a) ∧ conn(h, b) ∧ hub(h)")
    three = P("conn(h, a) ∧ conn(h, b) ∧ conn(h, c) ∧ hub(h)")
    assert abstract_roles(two) == abstract_roles(three) == P("conn(X, Y) ∧ hub(X)")
    # a path a -> b -> c has three roles
    assert len(role_classes(P("conn(a, b) ∧ conn(b, c)"))) == 3


def test_the_quotient_keeps_one_member_per_class() -> None:
    view = collapse(doors(3))
    assert view.classes == (("d0", "d1", "d2"), ("hall",))
    assert view.situation == doors(1)
    assert view.behavior(A("goToDoor(d2)")) == A("goToDoor(d0)")
    assert view.members("d0") == ("d0", "d1", "d2") and view.members("zz") == ("zz",)


# --- properties ---------------------------------------------------------------

POOL = ("a1", "b2", "c3", "d4", "e5", "kitchen", "hall")
FRESH = ("z9", "y8", "x7", "w6", "v5", "u4", "t3")
ARITY = {**PREDICATE_ARITY, "conn": 2}


@st.composite
def situations(draw: st.DrawFn) -> Situation:
    atoms = set()
    for name in draw(st.lists(st.sampled_from(sorted(ARITY)), max_size=9)):
        args = tuple(draw(st.sampled_from(POOL)) for _ in range(ARITY[name]))
        atoms.add(Atom(name, args))
    return Situation(frozenset(atoms))


@st.composite
def situation_and_behavior(draw: st.DrawFn) -> tuple[Situation, Atom]:
    s = draw(situations())
    options = [Atom("findDoor"), Atom("exploration")]
    options += [Atom(b, (c,)) for b in ("goToDoor", "goToNextPlace") for c in s.constants]
    options += [Atom("link", (c, d)) for c, d in itertools.product(s.constants[:3], repeat=2)]
    return s, draw(st.sampled_from(options))


def rename(s: Situation, mapping: dict[str, str]) -> Situation:
    return Situation(frozenset(a.substitute(mapping) for a in s.atoms))


@settings(max_examples=200)
@given(situation_and_behavior(), st.permutations(FRESH))
def test_invariant_under_renaming(case: tuple[Situation, Atom], image: list[str]) -> None:
    s, b = case
    bijection = dict(zip(POOL, image, strict=True))
    renamed = rename(s, bijection)
    assert abstract_roles(renamed) == abstract_roles(s)
    assert abstract_behavior_roles(b.substitute(bijection), renamed) == abstract_behavior_roles(
        b, s
    )


@settings(max_examples=200)
@given(situation_and_behavior())
def test_grounding_is_sound_and_complete(case: tuple[Situation, Atom]) -> None:
    s, b = case
    alpha = abstract_behavior_roles(b, s)
    found = grounding_roles(alpha, s)
    # complete: the behavior is among the groundings of its abstraction ...
    assert b in found
    # ... sound: every grounding abstracts back to the same α ...
    assert all(abstract_behavior_roles(g, s) == alpha for g in found)
    # ... and exactly the behaviors over the same classes are groundings
    classes = {t: cls for cls in role_classes(s) for t in cls}
    options = [classes.get(x, (x,)) for x in b.args]
    same = {Atom(b.predicate, args) for args in itertools.product(*options)}
    assert set(found) == same


@settings(max_examples=150)
@given(situations())
def test_sigma_is_abstract_idempotent_and_a_fixed_point_of_renaming_phi(s: Situation) -> None:
    sigma = abstract_roles(s)
    assert all(is_variable(t) for a in sigma.atoms for t in a.args)
    assert abstract_roles(sigma) == sigma
    assert abstract(sigma) == sigma
    assert len(sigma) <= len(s)


@settings(max_examples=150)
@given(situations(), st.integers(1, 4))
def test_copies_of_a_term_do_not_change_sigma(s: Situation, copies: int) -> None:
    """Adding terms that repeat an existing term's atoms (another door like one in
    view) changes neither σ nor the abstract behaviors of the original terms."""
    if not s.constants:
        return
    term = s.constants[0]
    extra = set()
    for k in range(copies):
        twin = f"twin{k}"
        extra |= {a.substitute({term: twin}) for a in s.atoms if term in a.args}
    bigger = s.union(extra)
    # a binary atom between the term and itself gains cross links in the copies;
    # only compare when the copies' atoms mirror the original's exactly
    if any(a.arity > 1 and term in a.args for a in s.atoms):
        return
    assert abstract_roles(bigger) == abstract_roles(s)
    b = Atom("goToDoor", (term,))
    assert abstract_behavior_roles(b, bigger) == abstract_behavior_roles(b, s)
    twin_b = Atom("goToDoor", ("twin0",))
    assert twin_b in grounding_roles(abstract_behavior_roles(b, s), bigger)
