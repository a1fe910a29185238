"""``wrra transfer``: learn on source houses, transfer π_ab, learn on unseen houses,
and compare with learning from scratch on the same targets and seeds."""

from __future__ import annotations

import argparse

from wrra.cli import CommandError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--source-family", choices=("train", "eval"), default="train")
    parser.add_argument("--target-family", choices=("train", "eval"), default="eval")
    parser.add_argument("--source-houses", type=int, default=40)
    parser.add_argument("--source-episodes", type=int, default=300)
    parser.add_argument("--target-houses", type=int, default=20)
    parser.add_argument("--target-episodes", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--backend", choices=("loky", "ray", "serial"), default="loky")
    parser.add_argument("--out", required=True, metavar="DIR")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    from wrra.bench.protocol import TransferProtocol
    from wrra.commands.bench import run_and_report
    from wrra.errors import ConfigError

    if args.source_family == args.target_family:
        raise CommandError("source and target families must differ (targets must be unseen)")
    try:
        protocol = TransferProtocol(
            source_family=args.source_family,
            target_family=args.target_family,
            source_houses=args.source_houses,
            source_episodes=args.source_episodes,
            target_houses=args.target_houses,
            target_episodes=args.target_episodes,
            seeds=args.seeds,
            methods=("two-level-scratch", "two-level-transfer"),
        )
    except ConfigError as exc:
        raise CommandError(str(exc)) from exc
    return run_and_report(protocol, args)
