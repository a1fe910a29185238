"""HouseEnv's constructor and reset() refuse arguments of the wrong type or value,
with a ConfigError naming the argument, instead of coercing or failing later."""

from __future__ import annotations

import math

import pytest

from wrra.envs.house_env import HouseEnv, Rewards
from wrra.errors import ConfigError


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        (
            {"layout": "paper", "max_behaviors": "60"},
            "max_behaviors must be an integer >= 1, got '60'",
        ),
        ({"layout": "paper", "max_behaviors": 60.0}, "max_behaviors"),
        ({"layout": "paper", "max_behaviors": True}, "max_behaviors"),
        ({"layout": "paper", "max_behaviors": 0}, "max_behaviors"),
        ({"family": "train", "houses": "3"}, "houses must be an integer >= 1, got '3'"),
        ({"family": "train", "houses": 2.5}, "houses"),
        ({"family": "train", "houses": 0}, "houses"),
        ({"layout": "paper", "houses": 3}, "houses= needs family="),
        ({"layout": "paper", "rewards": {"success_reward": 5}}, "rewards must be a Rewards"),
        ({"layout": "paper", "rewards": 10.0}, "rewards must be a Rewards"),
    ],
)
def test_constructor_refuses_wrong_arguments(kwargs, needle):
    with pytest.raises(ConfigError) as info:
        HouseEnv(**kwargs)
    assert needle in str(info.value)


@pytest.mark.parametrize("value", [math.nan, math.inf, -1.0, "1", None, True])
def test_rewards_must_be_finite_non_negative_numbers(value):
    with pytest.raises(ConfigError, match=r"Rewards\.success_reward: expected a finite number"):
        Rewards(success_reward=value)


def test_valid_arguments_still_work():
    import numpy as np

    env = HouseEnv(family="train", houses=np.int64(2), max_behaviors=5, rewards=Rewards(2.0))
    assert env.houses == 2 and env.max_behaviors == 5 and env.rewards.behavior_cost == 2.0


@pytest.fixture(scope="module")
def env() -> HouseEnv:
    return HouseEnv(family="train", houses=2)


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ([("layout", "paper")], "options must be a mapping (dict), got list"),
        ("layout", "options must be a mapping (dict), got str"),
        ({"colour": "red"}, "unknown option(s) ['colour']"),
        ({1: "x"}, "unknown option(s) [1]"),
        ({"house": "1"}, "options['house'] must be an integer >= 0, got '1'"),
        ({"house": -1}, "options['house']"),
        ({"target": 3}, "options['target'] must be a room class"),
    ],
)
def test_reset_refuses_wrong_options(env, options, needle):
    with pytest.raises(ConfigError) as info:
        env.reset(seed=0, options=options)
    assert needle in str(info.value)


def test_reset_accepts_any_mapping(env):
    from types import MappingProxyType

    _, info = env.reset(seed=0, options=MappingProxyType({"house": 1}))
    assert info["layout"]
