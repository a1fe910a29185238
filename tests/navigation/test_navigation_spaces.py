"""The env's spaces: navigation bindings of the core spaces, masked by valid behaviors."""

from __future__ import annotations

import gymnasium

import wrra  # noqa: F401  (registers the ids)
from wrra.navigation import NAVIGATION, BehaviorSpace, SituationSpace
from wrra.relational import Atom


def test_door_and_place_arguments_come_from_the_bounds() -> None:
    space = BehaviorSpace(max_doors=2, max_places=3, seed=0)
    args = {(b.predicate, a) for b in (space.sample() for _ in range(300)) for a in b.args}
    assert {a for p, a in args if p == "goToDoor"} == {"d1", "d2"}
    assert {a for p, a in args if p == "goToNextPlace"} == {"p1", "p2", "p3"}
    assert space.vocabulary is NAVIGATION


def test_situation_samples_are_navigation_situations() -> None:
    space = SituationSpace(seed=2)
    for _ in range(30):
        NAVIGATION.check_situation(space.sample())
    assert SituationSpace() == SituationSpace() != SituationSpace(abstract=True)


def test_random_actions_masked_by_valid_behaviors_are_always_applicable() -> None:
    env = gymnasium.make("wrra/PaperHouse-v0")
    try:
        _, info = env.reset(seed=0)
        for _ in range(4):
            action = env.action_space.sample(mask=info["valid_behaviors"])
            assert isinstance(action, Atom) and action in info["valid_behaviors"]
            _, _, terminated, truncated, info = env.step(action)
            assert not info["invalid_behavior"]
            if terminated or truncated:
                break
    finally:
        env.close()
