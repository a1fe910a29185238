"""SituationSpace and BehaviorSpace over a vocabulary: membership, seeded sampling and
masked sampling (Gymnasium-style, from ``info["valid_behaviors"]``)."""

from __future__ import annotations

from collections import Counter

import pytest
from fake_env import house_env

from wrra.navigation import NAVIGATION
from wrra.relational import Atom, BehaviorSpace, Situation, SituationSpace, Symbol, Vocabulary

A = Atom.parse
BLOCKS = Vocabulary(
    predicates=(Symbol("on", ("block", "block")), Symbol("clear", ("block",)), Symbol("empty")),
    behaviors=(Symbol("unstack", ("block", "block")), Symbol("wait")),
)


def test_behavior_space_contains_exactly_well_formed_behaviors() -> None:
    ground, abstract = BehaviorSpace(BLOCKS), BehaviorSpace(BLOCKS, abstract=True)
    assert ground.contains(A("unstack(a, b)")) and ground.contains(A("wait()"))
    assert not ground.contains(A("unstack(a)"))  # wrong arity
    assert not ground.contains(A("fly()"))  # unknown
    assert not ground.contains(A("unstack(X, b)"))  # a variable in a ground space
    assert not ground.contains("unstack(a, b)")  # text is not an Atom
    assert abstract.contains(A("unstack(X, Y)")) and not abstract.contains(A("unstack(a, Y)"))


def test_situation_space_contains_exactly_situations_over_the_predicates() -> None:
    ground = SituationSpace(BLOCKS)
    assert ground.contains(Situation.parse("on(a, b) ∧ clear(a) ∧ empty()"))
    assert ground.contains(Situation())
    assert not ground.contains(Situation.parse("holding(a)"))
    assert not ground.contains(Situation.parse("on(a)"))
    assert not ground.contains(Situation.parse("clear(X)"))
    assert SituationSpace(BLOCKS, abstract=True).contains(Situation.parse("clear(X)"))


def test_samples_are_members_and_follow_the_seed() -> None:
    for abstract in (False, True):
        b1, b2 = BehaviorSpace(BLOCKS, abstract, seed=3), BehaviorSpace(BLOCKS, abstract, seed=3)
        s1, s2 = SituationSpace(BLOCKS, abstract, seed=3), SituationSpace(BLOCKS, abstract, seed=3)
        behaviors = [b1.sample() for _ in range(50)]
        situations = [s1.sample() for _ in range(50)]
        assert behaviors == [b2.sample() for _ in range(50)]
        assert situations == [s2.sample() for _ in range(50)]
        assert all(b1.contains(b) for b in behaviors)
        assert all(s1.contains(s) for s in situations)
        assert len(set(behaviors)) > 3 and len(set(situations)) > 3


def test_sample_draws_arguments_of_each_type_from_its_constants() -> None:
    space = BehaviorSpace(BLOCKS, constants={"block": ("red", "blue")}, seed=0)
    args = {a for _ in range(100) for a in space.sample().args}
    assert args == {"red", "blue"}


def test_masked_sample_draws_only_valid_behaviors_uniformly() -> None:
    space = BehaviorSpace(BLOCKS, seed=1)
    valid = [A("wait()"), A("unstack(a, b)"), A("unstack(b, c)")]
    counts = Counter(space.sample(mask=valid) for _ in range(3000))
    assert set(counts) == set(valid)
    assert min(counts.values()) > 850  # 1000 expected for each
    # The draw depends on the seed, not on the order the mask lists the behaviors in.
    first = [BehaviorSpace(BLOCKS, seed=7).sample(mask=valid) for _ in range(1)]
    second = [BehaviorSpace(BLOCKS, seed=7).sample(mask=valid[::-1]) for _ in range(1)]
    assert first == second


def test_masks_from_valid_behaviors_of_an_env() -> None:
    env = house_env("d1", "d2", "p2")
    space = BehaviorSpace(NAVIGATION, seed=0)
    _, info = env.reset(seed=0)
    for _ in range(20):
        action = space.sample(mask=info["valid_behaviors"])
        assert action in info["valid_behaviors"]
        _, _, terminated, truncated, info = env.step(action)  # the fake env raises if invalid
        if terminated or truncated:
            _, info = env.reset()


@pytest.mark.parametrize(
    ("mask", "error", "problem"),
    [
        ([], ValueError, "allows no behavior"),
        ([A("fly()")], ValueError, "not in the space"),
        ("wait()", ValueError, "collection of behaviors"),
        (A("wait()"), ValueError, "collection of behaviors"),
    ],
)
def test_bad_masks(mask: object, error: type[Exception], problem: str) -> None:
    with pytest.raises(error, match=problem):
        BehaviorSpace(BLOCKS).sample(mask=mask)  # type: ignore[arg-type]


def test_probabilities_and_situation_masks_are_not_supported() -> None:
    with pytest.raises(NotImplementedError):
        BehaviorSpace(BLOCKS).sample(probability=[0.5, 0.5])
    with pytest.raises(NotImplementedError):
        SituationSpace(BLOCKS).sample(mask=())


def test_equality_needs_the_same_vocabulary_and_level() -> None:
    assert BehaviorSpace(BLOCKS) == BehaviorSpace(BLOCKS)
    assert BehaviorSpace(BLOCKS) != BehaviorSpace(BLOCKS, abstract=True)
    assert BehaviorSpace(BLOCKS) != BehaviorSpace(NAVIGATION)
    assert SituationSpace(BLOCKS) == SituationSpace(BLOCKS)
    assert SituationSpace(BLOCKS) != SituationSpace(NAVIGATION)
