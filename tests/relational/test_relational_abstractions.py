"""Choosable φ by name: renaming classes and role classes, through learners and files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fake_env import house_env
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.errors import ConfigError, PolicyFormatError
from wrra.navigation.vocabulary import PREDICATE_ARITY
from wrra.relational import (
    AbstractPolicy,
    Atom,
    SarsaConfig,
    Situation,
    TwoLevelSarsa,
)
from wrra.relational.abstractions import ABSTRACTIONS, RENAMING, ROLES, get_abstraction

P, A = Situation.parse, Atom.parse
ROOM = "inRoom(hall) ∧ nonTargetRoom(hall) ∧ seeDoors() ∧ notAllDoorsVisited()"


def doors(unvisited: int, visited: int = 0) -> Situation:
    atoms = [f"seeNonVisitedDoor(n{i})" for i in range(unvisited)]
    atoms += [f"seeVisitedDoor(v{i})" for i in range(visited)]
    return P(" ∧ ".join([ROOM, *atoms]))


def test_the_registry_selects_each_phi_by_name() -> None:
    assert get_abstraction("roles") is ROLES and get_abstraction("renaming") is RENAMING
    assert len({RENAMING.abstract(doors(n)) for n in (1, 2, 3)}) == 3
    assert len({ROLES.abstract(doors(n, m)) for n in (1, 2, 3, 9) for m in (1, 4)}) == 1


def test_unknown_names() -> None:
    with pytest.raises(ValueError, match="known: renaming, roles"):
        get_abstraction("counting")
    with pytest.raises(ConfigError, match="abstraction"):
        SarsaConfig(abstraction="counting")


POOL = ("a1", "b2", "c3", "d4", "e5", "hall")
FRESH = ("z9", "y8", "x7", "w6", "v5", "u4")


@st.composite
def cases(draw: st.DrawFn) -> tuple[Situation, Atom]:
    atoms = set()
    for name in draw(st.lists(st.sampled_from(sorted(PREDICATE_ARITY)), max_size=10)):
        args = tuple(draw(st.sampled_from(POOL)) for _ in range(PREDICATE_ARITY[name]))
        atoms.add(Atom(name, args))
    s = Situation(frozenset(atoms))
    options = [A("findDoor()")] + [Atom("goToDoor", (c,)) for c in s.constants]
    return s, draw(st.sampled_from(options))


def rename(s: Situation, mapping: dict[str, str]) -> Situation:
    return Situation(frozenset(a.substitute(mapping) for a in s.atoms))


@settings(max_examples=150)
@given(cases(), st.permutations(FRESH), st.sampled_from(sorted(ABSTRACTIONS)))
def test_invariant_under_renaming_and_grounding_is_sound(
    case: tuple[Situation, Atom], image: list[str], name: str
) -> None:
    phi = get_abstraction(name)
    s, b = case
    bijection = dict(zip(POOL, image, strict=True))
    renamed = rename(s, bijection)
    assert phi.abstract(renamed) == phi.abstract(s)
    alpha = phi.abstract_behavior(b, s)
    assert phi.abstract_behavior(b.substitute(bijection), renamed) == alpha
    groundings = phi.grounding(alpha, s)
    assert b in groundings  # complete for what it abstracts
    for g in groundings:  # sound: every grounding abstracts back to α
        assert phi.abstract_behavior(g, s) == alpha


def test_a_learner_on_role_classes_knows_rooms_with_more_doors(tmp_path: Path) -> None:
    config = SarsaConfig(seed=0, abstraction="roles")
    agent = TwoLevelSarsa(config)
    agent.learn(house_env("c1", "c2", "p1"), 60, progress=False)
    agent.save(tmp_path / "policy.json", tmp_path / "q.json")
    policy = AbstractPolicy.load(tmp_path / "policy.json")
    assert policy.abstraction is ROLES
    # The source room had one unvisited and one visited door; three and two are known too.
    s = P(
        f"{ROOM} ∧ seeNonVisitedDoor(k1) ∧ seeNonVisitedDoor(k2) ∧ seeNonVisitedDoor(k3)"
        " ∧ seeVisitedDoor(k8) ∧ seeVisitedDoor(k9)"
    )
    row = policy.row(s)
    assert row is not None and max(row, key=row.__getitem__) == A("goToDoor(Y)")
    valid = [A("findDoor()"), *(A(f"goToDoor(k{i})") for i in (1, 2, 3, 8, 9))]
    probs = policy.probabilities(s, valid)
    assert probs[A("goToDoor(k1)")] == probs[A("goToDoor(k3)")] > probs[A("goToDoor(k8)")]
    renaming = TwoLevelSarsa(SarsaConfig(seed=0, abstraction="renaming"))
    renaming.learn(house_env("c1", "c2", "p1"), 60, progress=False)
    assert renaming.abstract_policy().row(s) is None
    # Q_ab of one φ does not start a learner of another.
    with pytest.raises(ConfigError, match="'roles' abstraction"):
        TwoLevelSarsa.from_transfer(
            SarsaConfig(abstraction="renaming"), tmp_path / "policy.json", tmp_path / "q.json"
        )
    TwoLevelSarsa.from_transfer(config, tmp_path / "policy.json", tmp_path / "q.json")


def test_a_policy_file_names_its_abstraction(tmp_path: Path) -> None:
    path = tmp_path / "p.json"
    content = {
        "format": "wrra.abstract_policy",
        "version": 1,
        "policy": {"inRoom(X)": {"findDoor()": 1.0}},
        "metadata": {"abstraction": "counting"},
    }
    path.write_text(json.dumps(content), encoding="utf-8")
    with pytest.raises(PolicyFormatError, match="unknown abstraction 'counting'"):
        AbstractPolicy.load(path)
