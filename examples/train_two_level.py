"""Train two-level SARSA in the paper's house, then reuse its abstract policy in a
house it has never seen.

    python examples/train_two_level.py [--episodes 60] [--target-episodes 10] [--out runs/example]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium

import wrra  # noqa: F401  (registers the wrra/... ids)
from wrra.navigation import NAVIGATION
from wrra.relational import SarsaConfig, TwoLevelSarsa


def success_rate(records) -> float:
    return sum(r.success for r in records) / len(records)


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--target-episodes", type=int, default=10)
    parser.add_argument("--out", default="runs/example")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. Learn abstract and ground policies at once in the source task.
    source = gymnasium.make("wrra/House-v0", houses=20)
    agent = TwoLevelSarsa(SarsaConfig(seed=0))
    records = agent.learn(source, episodes=args.episodes, progress=False)
    print(f"source: success {success_rate(records[-10:]):.2f} over the last 10 episodes")

    # 2. Keep only the stochastic abstract policy (and Q_ab): it names no room or door.
    #    Both files carry one run id, so a policy is never paired with another run's Q_ab.
    agent.save(out / "policy.json", out / "q_abstract.json")

    # 3. A new house from the evaluation family: the ground table starts empty. The
    #    vocabulary makes loading refuse rows that name anything the task does not know.
    target = gymnasium.make("wrra/HouseEval-v0")
    transferred = TwoLevelSarsa.from_transfer(
        SarsaConfig(seed=1), out / "policy.json", out / "q_abstract.json", vocabulary=NAVIGATION
    )
    scratch = TwoLevelSarsa(SarsaConfig(seed=1))
    seeds = [1000 + i for i in range(args.target_episodes)]
    with_transfer = transferred.learn(
        target, args.target_episodes, progress=False, reset_seeds=seeds
    )
    from_scratch = scratch.learn(target, args.target_episodes, progress=False, reset_seeds=seeds)
    result = {
        "transfer_success": success_rate(with_transfer),
        "scratch_success": success_rate(from_scratch),
        "transfer_behaviors": sum(r.behaviors for r in with_transfer) / len(with_transfer),
        "scratch_behaviors": sum(r.behaviors for r in from_scratch) / len(from_scratch),
    }
    for key, value in result.items():
        print(f"{key}: {value:.2f}")
    return result


if __name__ == "__main__":
    main()
