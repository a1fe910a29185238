"""CoarseFallback: thinly supported rows of a transferred π_ab lean on their role pattern."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from wrra.relational import AbstractPolicy, Atom, SarsaConfig, Situation, TwoLevelSarsa
from wrra.relational.fallback import CoarseFallback, source_visits

P = Situation.parse
A = Atom.parse
ROOM = "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited()"
ONE = P(f"{ROOM} ∧ seeUnvisitedDoor(Y)")
TWO = P(f"{ROOM} ∧ seeUnvisitedDoor(Y) ∧ seeUnvisitedDoor(Z)")


def policy(visits_one: int = 90, visits_two: int | None = 10) -> AbstractPolicy:
    """One door in view: go to it (0.9); two in view: uniform, seen rarely."""
    table = {
        ONE: {A("goToDoor(Y)"): 0.9, A("exploration()"): 0.1},
        TWO: {A("goToDoor(Y)"): 0.5, A("exploration()"): 0.5},
    }
    visits = {str(ONE): visits_one}
    if visits_two is not None:
        visits[str(TWO)] = visits_two
    return AbstractPolicy(table, metadata={"visits": visits})


def ground(doors: int) -> tuple[Situation, list[Atom]]:
    atoms = "inRoom(r) ∧ nonTargetRoom(r) ∧ seeDoors() ∧ notAllDoorsVisited()"
    names = [f"d{i}" for i in range(doors)]
    s = P(atoms + "".join(f" ∧ seeUnvisitedDoor({d})" for d in names))
    return s, [A("exploration()"), *(A(f"goToDoor({d})") for d in names)]


def test_a_rare_row_is_shrunk_toward_its_role_pattern_by_its_visits() -> None:
    fallback = CoarseFallback(policy(), strength=10.0)
    s, valid = ground(2)
    # Pattern "some unvisited door in view": (90·0.9 + 10·0.5) / 100 = 0.86 on goToDoor.
    # The two-door row met 10 times: (10·0.5 + 10·0.86) / 20 = 0.68 on goToDoor.
    probs = fallback.probabilities(s, valid)
    assert probs[A("goToDoor(d0)")] == pytest.approx(0.34)
    assert probs[A("goToDoor(d1)")] == pytest.approx(0.34)
    assert probs[A("exploration()")] == pytest.approx(0.32)
    alpha = fallback.abstract_probabilities(s, valid)
    assert alpha is not None and alpha[A("goToDoor(Y)")] == pytest.approx(0.68)


def test_an_unseen_row_acts_as_its_role_pattern() -> None:
    fallback = CoarseFallback(policy(), strength=10.0)
    s, valid = ground(5)  # five doors in view: no row in the table
    assert policy().abstract_probabilities(s, valid) is None
    probs = fallback.probabilities(s, valid)
    assert probs[A("exploration()")] == pytest.approx(0.14)
    for i in range(5):
        assert probs[A(f"goToDoor(d{i})")] == pytest.approx(0.86 / 5)


def test_a_well_visited_row_keeps_nearly_its_own_probabilities() -> None:
    fallback = CoarseFallback(policy(visits_one=100_000), strength=10.0)
    s, valid = ground(1)
    assert fallback.probabilities(s, valid)[A("goToDoor(d0)")] == pytest.approx(0.9, abs=1e-3)


def test_no_pattern_leaves_the_policy_as_it_is() -> None:
    fallback = CoarseFallback(policy(), strength=10.0)
    s = P("inRoom(r) ∧ targetRoom(r)")
    valid = [A("exploration()")]
    assert fallback.probabilities(s, valid) == policy().probabilities(s, valid)
    assert fallback.abstract_probabilities(s, valid) is None


def test_rows_without_visits_do_not_make_the_pattern() -> None:
    fallback = CoarseFallback(policy(visits_two=None), strength=10.0)
    s, valid = ground(3)
    assert fallback.probabilities(s, valid)[A("exploration()")] == pytest.approx(0.1)


@given(st.permutations(["d0", "d1", "d2", "d3"]), st.integers(1, 4))
def test_renaming_the_doors_renames_the_probabilities(names: list[str], doors: int) -> None:
    fallback = CoarseFallback(policy(), strength=3.0)
    s, valid = ground(doors)
    renaming = {f"d{i}": names[i] for i in range(doors)}
    s2 = Situation(frozenset(a.substitute(renaming) for a in s.atoms))
    valid2 = [a.substitute(renaming) for a in valid]
    probs, probs2 = fallback.probabilities(s, valid), fallback.probabilities(s2, valid2)
    assert math.isclose(sum(probs.values()), 1.0)
    for a in valid:
        assert probs[a] == pytest.approx(probs2[a.substitute(renaming)])
        assert set(probs) == set(valid)  # grounding stays within the valid behaviors


def test_bad_strength_and_visits_are_refused() -> None:
    with pytest.raises(ValueError, match="strength"):
        CoarseFallback(policy(), strength=0.0)
    bad = AbstractPolicy(policy().table, metadata={"visits": {str(ONE): -1}})
    with pytest.raises(ValueError, match="visits of"):
        source_visits(bad)


def test_the_learner_wraps_a_transferred_policy_when_configured() -> None:
    plain = TwoLevelSarsa(SarsaConfig(prior_fallback=0.0), abstract_policy=policy())
    wrapped = TwoLevelSarsa(SarsaConfig(prior_fallback=10.0), abstract_policy=policy())
    assert isinstance(wrapped.prior, CoarseFallback) and not isinstance(plain.prior, CoarseFallback)
    alone = SarsaConfig(prior_fallback=10.0, kappa=math.inf, transfer_kappa=math.inf)
    agent = TwoLevelSarsa(alone, abstract_policy=policy())
    s, valid = ground(5)
    probs = agent.probabilities(s, valid)
    assert probs[A("exploration()")] == pytest.approx(0.14)
