"""AbstractSituations and FlatFeatures: on a tiny fake env, and on the real env under
SB3's and Gymnasium's checkers."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from fake_env import FakeRelationalEnv

import wrra  # noqa: F401
from wrra.navigation import NAVIGATION, FlatFeatures
from wrra.relational import AbstractSituations, Atom, Situation

S = Situation.parse
ROOMS = ("kitchen", "livingroom")


def two_door_env() -> FakeRelationalEnv:
    """Living room with doors d1 (to the kitchen) and d2 (a dead end)."""
    start = S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)"
    )
    at_d1 = S(
        "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeNonVisitedDoor(d1) ∧ seeNextPlace(p2)"
    )
    goal = S("inRoom(kitchen) ∧ inTargetRoom()")
    find, explore = Atom("findDoor"), Atom("exploration")
    return FakeRelationalEnv(
        situations={"start": start, "at_d1": at_d1, "goal": goal},
        transitions={
            "start": {
                Atom("goToDoor", ("d1",)): ("at_d1", -1.0),
                Atom("goToDoor", ("d2",)): ("start", -1.0),
                find: ("start", -1.0),
                explore: ("start", -1.0),
            },
            "at_d1": {
                Atom("goToNextPlace", ("p2",)): ("goal", 10.0),
                find: ("start", -1.0),
                explore: ("at_d1", -1.0),
                Atom("goToDoor", ("d1",)): ("at_d1", -1.0),
            },
        },
        start="start",
        outcomes={"goal": True},
    )


def test_abstract_observation_and_seeded_grounding():
    env = AbstractSituations(two_door_env(), vocabulary=NAVIGATION)
    obs, info = env.reset(seed=4)
    assert obs == S(
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited()"
        " ∧ seeNonVisitedDoor(Y) ∧ seeNonVisitedDoor(Z)"
    )
    # The two doors are interchangeable: one abstract behavior covers both.
    assert Atom("goToDoor", ("Y",)) in info["valid_abstract_behaviors"]
    assert Atom("goToDoor", ("Z",)) not in info["valid_abstract_behaviors"]
    chosen = set()
    for seed in range(12):
        env.reset(seed=seed)
        _, _, _, _, step_info = env.step(Atom("goToDoor", ("Y",)))
        chosen.add(step_info["grounding"])
    assert chosen == {Atom("goToDoor", ("d1",)), Atom("goToDoor", ("d2",))}
    # Same seed, same grounding.
    picks = []
    for _ in range(2):
        env.reset(seed=7)
        picks.append(env.step("goToDoor(Y)")[4]["grounding"])
    assert picks[0] == picks[1]


def test_abstract_behavior_without_grounding_is_passed_on_as_inapplicable():
    env = AbstractSituations(gymnasium.make("wrra/PaperHouse-v0").unwrapped)
    obs, _ = env.reset(seed=0)
    obs2, _, _, _, info = env.step(Atom("goToNextPlace", ("Z",)))
    assert info["grounding"] == Atom("goToNextPlace", ("unbound",))
    assert info["invalid_behavior"] is True
    assert obs2 == obs


def test_abstract_wrapper_rejects_ground_behaviors():
    env = AbstractSituations(two_door_env(), vocabulary=NAVIGATION)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="abstract"):
        env.step(Atom("goToDoor", ("d1",)))


def test_flat_features_encoding_and_masks():
    env = FlatFeatures(two_door_env(), max_doors=3, rooms=ROOMS)
    x, info = env.reset(seed=0)
    assert env.observation_space.contains(x)
    n_rooms = len(ROOMS)
    flag_bits = x[n_rooms : n_rooms + len(FlatFeatures.FLAGS)]
    flags = dict(zip(FlatFeatures.FLAGS, flag_bits, strict=True))
    assert x[ROOMS.index("livingroom")] == 1 and x[ROOMS.index("kitchen")] == 0
    assert flags["nonTargetRoom"] == 1 and flags["seeDoors"] == 1 and flags["seeNextPlace"] == 0
    doors = x[-6:]
    # Two unvisited doors fill slots 0 and 1; slot 2 is empty.
    assert list(doors) == [1, 0, 1, 0, 0, 0]
    mask = env.action_masks()
    assert list(mask) == [True, True, False, True, True, False]
    assert list(info["action_mask"]) == list(mask)
    assert env.behavior_of(3) == Atom("goToDoor", ("d1",))
    x, reward, terminated, _, info = env.step(3)
    assert env.action_masks()[2]  # goToNextPlace is now applicable
    x, reward, terminated, _, info = env.step(2)
    assert terminated and reward == 10.0


def test_flat_features_masked_action_is_a_no_op_for_the_env():
    env = FlatFeatures(gymnasium.make("wrra/PaperHouse-v0").unwrapped)
    x0, info = env.reset(seed=0)
    assert not info["action_mask"][2]  # no next place in view at the start
    x1, _, _, _, info = env.step(2)
    assert info["invalid_behavior"] is True
    assert np.array_equal(x0, x1)
    with pytest.raises(ValueError):
        env.step(99)


@pytest.mark.parametrize("env_id", ["wrra/PaperHouse-v0", "wrra/House-v0"])
def test_sb3_check_env_passes_on_both_wrappers(env_id):
    from stable_baselines3.common.env_checker import check_env

    check_env(FlatFeatures(gymnasium.make(env_id).unwrapped), warn=True)
    check_env(AbstractSituations(gymnasium.make(env_id).unwrapped), warn=True)


def test_gymnasium_check_env_passes_on_the_flat_wrapper():
    from gymnasium.utils.env_checker import check_env

    check_env(FlatFeatures(gymnasium.make("wrra/PaperHouse-v0").unwrapped), skip_render_check=True)


def test_abstract_wrapper_with_role_classes():
    env = AbstractSituations(two_door_env(), vocabulary=NAVIGATION, abstraction="roles")
    obs, info = env.reset(seed=0)
    assert obs == S(
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ seeNonVisitedDoor(Y)"
    )
    _, _, _, _, info = env.step(Atom("goToDoor", ("Y",)))
    assert info["grounding"] in (Atom("goToDoor", ("d1",)), Atom("goToDoor", ("d2",)))
