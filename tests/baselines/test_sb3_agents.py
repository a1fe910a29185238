"""SB3 agents on flat features: their own learn(), exact budgets, pre-training and fine-tuning."""

from __future__ import annotations

import pytest
import torch

from wrra.baselines.sb3_agents import (
    SB3_ALGOS,
    fine_tune_sb3,
    load_sb3,
    make_sb3,
    rollout_steps,
    run_sb3_episodes,
    train_sb3,
)
from wrra.envs.house_env import HouseEnv
from wrra.navigation.flat_features import FlatFeatures
from wrra.relational.records import EpisodeRecord


def _steps_taken(model) -> int:
    return int(model.num_timesteps)


@pytest.mark.parametrize("algo", SB3_ALGOS)
def test_each_algorithm_trains_exactly_its_budget_and_records_finished_episodes(algo):
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    model, episodes = train_sb3(algo, env, total_steps=70, seed=0)
    assert _steps_taken(model) == 70  # "70 steps" means 70, also for PPO's rollouts
    assert episodes, "at least one episode finishes in 70 steps of 6-step episodes"
    assert all(isinstance(e, EpisodeRecord) for e in episodes)
    assert [e.episode for e in episodes] == list(range(len(episodes)))
    assert sum(e.behaviors for e in episodes) <= 70
    for e in episodes:
        assert 1 <= e.behaviors <= 6
        assert e.ticks >= 0 and e.path_length >= 0.0
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.contains(int(action))


def test_the_unfinished_last_episode_makes_the_records_add_up_to_the_budget():
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    _, episodes = train_sb3("ppo", env, total_steps=50, seed=1, with_unfinished=True)
    assert sum(e.behaviors for e in episodes) == 50
    last = episodes[-1]
    if last.truncated:
        assert not last.success


@pytest.mark.parametrize(
    ("budget", "n_steps"), [(400, 100), (2000, 125), (64, 64), (7919, 128), (1, 1)]
)
def test_ppo_rollouts_divide_the_budget_when_they_can(budget, n_steps):
    assert rollout_steps(budget) == n_steps


@pytest.mark.parametrize("algo", SB3_ALGOS)
def test_the_budgets_last_rollout_is_learned_from(algo):
    # A budget whose only update comes with its last step: DQN learns after step 15,
    # PPO after its one 16-step rollout. Without that update the network would be
    # the fresh one of the same seed.
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    updates = {"learning_starts": 15} if algo == "dqn" else {"n_steps": 16, "batch_size": 16}
    model, _ = train_sb3(algo, env, total_steps=16, seed=0, **updates)
    assert _steps_taken(model) == 16
    fresh = make_sb3(algo, env, seed=0, total_steps=16, **updates).policy.state_dict()
    trained = model.policy.state_dict()
    assert not all(torch.equal(trained[k], fresh[k]) for k in trained)


@pytest.mark.parametrize("algo", SB3_ALGOS)
def test_a_model_pre_trained_on_source_houses_fine_tunes_on_a_target(algo, tmp_path):
    source = FlatFeatures(HouseEnv(family="train", houses=2, max_behaviors=6))
    # A tiny budget that still updates the network: DQN learns from step 8, PPO after
    # each 16-step rollout.
    updates = {"learning_starts": 8} if algo == "dqn" else {"n_steps": 16, "batch_size": 16}
    model, _ = train_sb3(algo, source, total_steps=48, seed=0, **updates)
    path = tmp_path / f"{algo}.zip"
    model.save(path)
    target = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    tuned, episodes = fine_tune_sb3(algo, path, target, total_steps=36, seed=0)
    assert _steps_taken(tuned) == 36  # the target budget counts from 0 again
    assert episodes and sum(e.behaviors for e in episodes) <= 36
    # Fine-tuning starts from the pre-trained weights, not from a fresh network.
    start = load_sb3(algo, path, target, seed=0, total_steps=36).policy.state_dict()
    trained = model.policy.state_dict()
    fresh_weights = make_sb3(algo, target, seed=0).policy.state_dict()
    assert start.keys() == trained.keys()
    assert all(torch.equal(start[k], trained[k]) for k in start)
    assert not all(torch.equal(start[k], fresh_weights[k]) for k in start)
    # The pre-trained weights are the start: before fine-tuning they act alike.
    obs, _ = target.reset(seed=3)
    fresh = make_sb3(algo, target, seed=5)
    loaded = type(fresh).load(path, env=target)
    assert loaded.predict(obs, deterministic=True)[0] == model.predict(obs, deterministic=True)[0]


def test_maskable_ppo_uses_the_wrappers_action_masks():
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    model = make_sb3("maskable_ppo", env, seed=0)
    obs, info = env.reset(seed=0)
    mask = env.action_masks()
    for _ in range(20):
        action, _ = model.predict(obs, action_masks=mask)
        assert mask[int(action)], "a masked action was chosen"


@pytest.mark.parametrize("algo", SB3_ALGOS)
def test_a_pre_trained_model_runs_episodes_without_learning(algo, tmp_path):
    source = FlatFeatures(HouseEnv(family="train", houses=2, max_behaviors=6))
    model, _ = train_sb3(algo, source, total_steps=32, seed=0)
    path = tmp_path / f"{algo}.zip"
    model.save(path)
    target = FlatFeatures(HouseEnv(layout="paper", max_behaviors=6))
    loaded = load_sb3(algo, path, target, seed=4)
    before = {k: v.clone() for k, v in loaded.policy.state_dict().items()}
    records = run_sb3_episodes(loaded, target, 3, reset_seeds=[11, 12, 13])
    assert [r.seed for r in records] == [11, 12, 13]
    assert [r.episode for r in records] == [0, 1, 2]
    assert all(1 <= r.behaviors <= 6 for r in records)
    assert all(r.truncated == (not r.success) for r in records)  # 6 behaviors or the target
    after = loaded.policy.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)  # nothing learned
    # The same seeds give the same episodes.
    again = run_sb3_episodes(load_sb3(algo, path, target, seed=4), target, 3, [11, 12, 13])
    assert [(r.behaviors, r.success, r.path_length) for r in again] == [
        (r.behaviors, r.success, r.path_length) for r in records
    ]
    with pytest.raises(ValueError, match="2 reset seeds for 3 episodes"):
        run_sb3_episodes(loaded, target, 3, reset_seeds=[1, 2])


def test_maskable_ppo_runs_among_the_valid_behaviors_only(monkeypatch):
    env = FlatFeatures(HouseEnv(layout="paper", max_behaviors=8))
    model = make_sb3("maskable_ppo", env, seed=0)
    chosen = []
    step = env.step

    def checked(action):
        chosen.append(bool(env.action_masks()[action]))
        return step(action)

    monkeypatch.setattr(env, "step", checked)
    run_sb3_episodes(model, env, 2, reset_seeds=[0, 1])
    assert chosen and all(chosen)


def test_unknown_algorithm_and_budget_errors():
    env = FlatFeatures(HouseEnv(layout="paper"))
    with pytest.raises(ValueError, match="unknown SB3 algorithm"):
        make_sb3("a2c", env, seed=0)
    with pytest.raises(ValueError, match="total_steps"):
        train_sb3("dqn", env, 0, seed=0)
