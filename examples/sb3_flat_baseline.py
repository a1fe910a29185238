"""MaskablePPO and DQN from stable-baselines3 on flat features of the house task.

Each agent learns on train-family houses for exactly ``--steps`` behavior steps (PPO's
rollout is fitted to the budget), then acts greedily on unseen eval-family houses.

python examples/sb3_flat_baseline.py [--steps 3000] [--eval-episodes 10]
"""

from __future__ import annotations

import argparse

import gymnasium

import wrra  # noqa: F401  (registers the wrra/... ids)
from wrra.baselines.sb3_agents import train_sb3
from wrra.navigation import FlatFeatures


def evaluate(model, episodes: int, masked: bool) -> float:
    """Success rate on unseen houses of the evaluation family."""
    env = FlatFeatures(gymnasium.make("wrra/HouseEval-v0"))
    successes = 0
    for i in range(episodes):
        obs, info = env.reset(seed=i)
        done = False
        while not done:
            kwargs = {"action_masks": env.action_masks()} if masked else {}
            action, _ = model.predict(obs, deterministic=True, **kwargs)
            obs, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
        successes += bool(info["success"])
    return successes / episodes


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="behavior steps to learn")
    parser.add_argument("--eval-episodes", type=int, default=10)
    args = parser.parse_args(argv)

    train = FlatFeatures(gymnasium.make("wrra/House-v0", houses=20))
    ppo, _ = train_sb3("maskable_ppo", train, args.steps, seed=0)
    dqn, _ = train_sb3("dqn", train, args.steps, seed=0)

    result = {
        "maskable_ppo_success": evaluate(ppo, args.eval_episodes, masked=True),
        "dqn_success": evaluate(dqn, args.eval_episodes, masked=False),
    }
    for key, value in result.items():
        print(f"{key}: {value:.2f}")
    return result


if __name__ == "__main__":
    main()
