"""SB3 agents on flat features: they learn through their own learn() and record episodes."""

from __future__ import annotations

import pytest

from wrra.baselines.sb3_agents import SB3_ALGOS, make_sb3, train_sb3
from wrra.envs.house_env import HouseEnv
from wrra.navigation.flat_features import FlatFeatures


@pytest.mark.parametrize("algo", SB3_ALGOS)
def test_each_algorithm_trains_and_records_finished_episodes(algo):
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    model, episodes = train_sb3(algo, env, total_steps=64, seed=0)
    assert episodes, "at least one episode finishes in 64 steps of 6-step episodes"
    steps = [e.behavior_steps for e in episodes]
    assert steps == sorted(steps) and steps[-1] <= 64 + 128
    for e in episodes:
        assert 1 <= e.behaviors <= 6
        assert e.ticks >= 0 and e.path_length >= 0.0
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.contains(int(action))


def test_maskable_ppo_uses_the_wrappers_action_masks():
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    model = make_sb3("maskable_ppo", env, seed=0)
    obs, info = env.reset(seed=0)
    mask = env.action_masks()
    for _ in range(20):
        action, _ = model.predict(obs, action_masks=mask)
        assert mask[int(action)], "a masked action was chosen"


def test_unknown_algorithm_and_budget_errors():
    env = FlatFeatures(HouseEnv(layout="paper"))
    with pytest.raises(ValueError, match="unknown SB3 algorithm"):
        make_sb3("a2c", env, seed=0)
    with pytest.raises(ValueError, match="total_steps"):
        train_sb3("dqn", env, 0, seed=0)
