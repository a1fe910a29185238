"""``wrra evaluate``: run a saved abstract policy and report success, behaviors and SPL."""

from __future__ import annotations

import argparse

from wrra.baselines.agents import PolicyAgent, evaluate_agent
from wrra.bench.metrics import mean_ci
from wrra.commands._checks import non_negative_int, positive_int
from wrra.commands._env_args import add_env_arguments, make_env
from wrra.errors import CommandError, WrraError
from wrra.markdown import markdown_table
from wrra.navigation.vocabulary import NAVIGATION
from wrra.relational.policy import AbstractPolicy

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", required=True, metavar="FILE", help="a saved policy.json")
    add_env_arguments(parser, default_family="eval")
    parser.add_argument("--episodes", type=positive_int, default=20, help="episodes (20)")
    parser.add_argument(
        "--seed", type=non_negative_int, default=0, help="seed of resets and sampling (0)"
    )


def run(args: argparse.Namespace) -> int:
    try:
        policy = AbstractPolicy.load(args.policy, vocabulary=NAVIGATION)
    except (WrraError, OSError) as exc:
        raise CommandError(str(exc)) from exc
    env = make_env(args)
    rows = evaluate_agent(env, PolicyAgent(policy, seed=args.seed), args.episodes, seed=args.seed)
    houses = len({r["layout"] for r in rows})
    print(f"{len(rows)} episodes on {houses} house(s); mean ± 95% interval over episodes")
    table = [
        [key.replace("_", " "), mean_ci([float(r[key]) for r in rows]).format(3)]
        for key in ("success", "behaviors", "path_length", "spl")
    ]
    print(markdown_table(["measure", "value"], table))
    return 0
