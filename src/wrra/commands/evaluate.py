"""``wrra evaluate``: run a saved abstract policy and report success, behaviors and SPL."""

from __future__ import annotations

import argparse

from wrra.cli import CommandError
from wrra.commands._env_args import add_env_arguments, make_env


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", required=True, metavar="FILE", help="a saved policy.json")
    add_env_arguments(parser, default_family="eval")
    parser.add_argument("--episodes", type=int, default=20, help="episodes (20)")
    parser.add_argument("--seed", type=int, default=0, help="seed of resets and sampling (0)")


def run(args: argparse.Namespace) -> int:
    from wrra.baselines.agents import PolicyAgent, evaluate_agent
    from wrra.bench.metrics import mean_ci
    from wrra.errors import WrraError
    from wrra.navigation.vocabulary import NAVIGATION
    from wrra.relational.policy import AbstractPolicy

    if args.episodes < 1:
        raise CommandError("--episodes must be at least 1")
    try:
        policy = AbstractPolicy.load(args.policy, vocabulary=NAVIGATION)
    except (WrraError, OSError) as exc:
        raise CommandError(str(exc)) from exc
    env = make_env(args)
    rows = evaluate_agent(env, PolicyAgent(policy, seed=args.seed), args.episodes, seed=args.seed)
    houses = len({r["layout"] for r in rows})
    print(f"{len(rows)} episodes on {houses} house(s); mean ± 95% interval over episodes")
    print("| measure | value |")
    print("|---|---|")
    for key in ("success", "behaviors", "path_length", "spl"):
        est = mean_ci([float(r[key]) for r in rows])
        print(f"| {key.replace('_', ' ')} | {est.format(3)} |")
    return 0
