"""One suite over every registered id, plus the env's own rules."""

from __future__ import annotations

import pickle

import gymnasium
import pytest
from gymnasium.utils.env_checker import check_env

import wrra  # noqa: F401  (registers the ids)
from wrra.envs.registration import ENV_IDS
from wrra.relational.logic import Atom, Situation


def _rollout(env, seed: int, n: int = 6):
    obs, info = env.reset(seed=seed)
    trace = [(str(obs), tuple(map(str, info["valid_behaviors"])))]
    for _ in range(n):
        valid = info["valid_behaviors"]
        if not valid:
            break
        # A fixed rule (first valid behavior) so only the env decides what happens.
        obs, reward, terminated, truncated, info = env.step(valid[0])
        trace.append((str(obs), reward, terminated, truncated, info["total_ticks"]))
        if terminated or truncated:
            break
    return trace


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_passes(env_id):
    env = gymnasium.make(env_id)
    check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_rollout(env_id):
    a = _rollout(gymnasium.make(env_id), seed=3)
    b = _rollout(gymnasium.make(env_id), seed=3)
    assert a == b


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pickle_round_trip_continues_identically(env_id):
    env = gymnasium.make(env_id).unwrapped
    obs, info = env.reset(seed=5)
    env.step(info["valid_behaviors"][0])
    copy = pickle.loads(pickle.dumps(env))
    assert copy.situation == env.situation
    for _ in range(3):
        valid = env.valid_behaviors()
        assert copy.valid_behaviors() == valid
        if not valid:
            break
        out_a = env.step(valid[-1])
        out_b = copy.step(valid[-1])
        assert out_a[0] == out_b[0]
        assert out_a[1:4] == out_b[1:4]
        assert out_a[4]["total_ticks"] == out_b[4]["total_ticks"]
        if out_a[2] or out_a[3]:
            break


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_truncation_after_max_behaviors(env_id):
    env = gymnasium.make(env_id, max_behaviors=3).unwrapped
    obs, info = env.reset(seed=1)
    steps = 0
    truncated = terminated = False
    while not (terminated or truncated):
        # An inapplicable door never ends the episode, so only truncation can.
        obs, reward, terminated, truncated, info = env.step("goToDoor(nodoor)")
        steps += 1
        assert info["invalid_behavior"] is True
    assert truncated and not terminated
    assert steps == 3


def test_invalid_behavior_is_a_penalised_no_op():
    env = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    obs, info = env.reset(seed=0)
    ticks = info["total_ticks"]
    obs2, reward, terminated, truncated, info2 = env.step(Atom("goToDoor", ("d99",)))
    assert obs2 == obs
    assert info2["invalid_behavior"] is True
    assert info2["total_ticks"] == ticks
    assert reward == -(env.rewards.behavior_cost + env.rewards.invalid_penalty)


@pytest.mark.parametrize("bad", ["fly()", "goToDoor()", "findDoor(d1)", "goToDoor(d1", 42])
def test_malformed_behavior_raises(bad):
    env = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises((ValueError, TypeError)):
        env.step(bad)


def test_text_and_atom_actions_are_the_same():
    env_a = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    env_b = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    env_a.reset(seed=2)
    env_b.reset(seed=2)
    a = env_a.step("findDoor()")
    b = env_b.step(Atom("findDoor"))
    assert a[0] == b[0] and a[1] == b[1]


def test_info_carries_the_documented_keys():
    env = gymnasium.make("wrra/PaperHouse-v0").unwrapped
    _, info = env.reset(seed=0)
    for key in (
        "valid_behaviors",
        "believed_room",
        "posterior",
        "true_room",
        "success",
        "outcome",
        "ticks",
        "path_length",
    ):
        assert key in info
    assert list(info["valid_behaviors"]) == sorted(info["valid_behaviors"], key=str)
    assert info["true_room"] == "LivingRoom"
    assert isinstance(env.situation, Situation)


def test_reset_options_override_layout_and_target():
    env = gymnasium.make("wrra/House-v0").unwrapped
    _, info = env.reset(seed=0, options={"layout": "paper", "target": "BathRoom"})
    assert info["layout"] == "paper"
    assert info["target"] == "BathRoom"
    with pytest.raises(ValueError, match="unknown option"):
        env.reset(seed=0, options={"colour": "red"})


def test_unknown_constructor_argument_is_an_error():
    with pytest.raises(TypeError):
        gymnasium.make("wrra/PaperHouse-v0", max_behaviours=3)


def test_registration_is_idempotent():
    from wrra.envs.registration import register_envs

    before = {k for k in gymnasium.registry if k.startswith("wrra/")}
    register_envs()
    register_envs()
    after = {k for k in gymnasium.registry if k.startswith("wrra/")}
    assert before == after == set(ENV_IDS)


def test_train_and_eval_houses_differ():
    train = gymnasium.make("wrra/House-v0").unwrapped
    evals = gymnasium.make("wrra/HouseEval-v0").unwrapped
    names_train = {train.reset(seed=s)[1]["layout"] for s in range(5)}
    names_eval = {evals.reset(seed=s)[1]["layout"] for s in range(5)}
    assert names_train.isdisjoint(names_eval)
