"""``wrra train``: learn with two-level SARSA and save its abstract policy."""

from __future__ import annotations

import argparse
import csv
import os
import tempfile
from pathlib import Path

from wrra.cli import CommandError
from wrra.commands._env_args import add_env_arguments, make_env


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_env_arguments(parser, default_family=None)
    parser.add_argument("--episodes", type=int, required=True, help="learning episodes")
    parser.add_argument("--seed", type=int, default=0, help="learner seed (0)")
    parser.add_argument("--ground-only", action="store_true", help="plain ground SARSA")
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the outputs")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def write_episodes_csv(records, path: Path) -> None:
    """One row per episode (atomic write)."""
    rows = [r.as_row() for r in records]
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".episodes-", suffix=".csv")
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["episode"])
            writer.writeheader()
            writer.writerows(rows)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def run(args: argparse.Namespace) -> int:
    from wrra.relational.config import SarsaConfig
    from wrra.relational.sarsa import TwoLevelSarsa

    if args.episodes < 1:
        raise CommandError("--episodes must be at least 1")
    env = make_env(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    agent = TwoLevelSarsa(SarsaConfig(seed=args.seed, use_abstract=not args.ground_only))
    records = agent.learn(env, args.episodes, progress=not args.no_progress)
    agent.save(out / "policy.json", out / "q_abstract.json")
    write_episodes_csv(records, out / "episodes.csv")
    from wrra.bench.plots import plot_learning_curve

    plot_learning_curve(records, out / "curve.png")
    last = records[-min(10, len(records)) :]
    rate = sum(r.success for r in last) / len(last)
    mean_b = sum(r.behaviors for r in last) / len(last)
    print(
        f"{len(records)} episodes; last {len(last)}: success {rate:.2f}, "
        f"{mean_b:.1f} behaviors per episode"
    )
    print(f"wrote {out}/policy.json, q_abstract.json, episodes.csv, curve.png")
    return 0
