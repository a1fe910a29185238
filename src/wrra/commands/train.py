"""``wrra train``: learn with two-level SARSA and save its abstract policy.

Ctrl-C stops learning: what was learned so far (policy.json, q_abstract.json and the
finished episodes in episodes.csv) is saved, one line says so, and the exit code is
130 (before the first episode has ended nothing is saved, so an earlier run's files
in ``--out`` stay as they were). Every file is written atomically, so an interrupted
save leaves the previous file, never half of a new one.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

from wrra.bench.plots import plot_learning_curve
from wrra.commands._checks import check_output_dir, non_negative_int, positive_int
from wrra.commands._env_args import add_env_arguments, make_env
from wrra.files import atomic_write_text
from wrra.relational.config import SarsaConfig
from wrra.relational.records import EpisodeRecord
from wrra.relational.sarsa import TwoLevelSarsa

__all__ = ["EXIT_INTERRUPTED", "add_arguments", "run", "write_episodes_csv"]

#: Exit code after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_env_arguments(parser, default_family=None)
    parser.add_argument("--episodes", type=positive_int, required=True, help="learning episodes")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="learner seed (0)")
    parser.add_argument("--ground-only", action="store_true", help="plain ground SARSA")
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the outputs")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def write_episodes_csv(records: Sequence[EpisodeRecord], path: Path) -> None:
    """One row per episode (atomic write)."""
    rows = [r.as_row() for r in records]
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=list(rows[0]) if rows else ["episode"])
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, text.getvalue())


@contextlib.contextmanager
def _no_interrupt() -> Iterator[None]:
    """Ignore Ctrl-C while saving (a save that is interrupted would lose the run)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _save(agent: TwoLevelSarsa, records: Sequence[EpisodeRecord], out: Path) -> None:
    with _no_interrupt():
        agent.save(out / "policy.json", out / "q_abstract.json")
        write_episodes_csv(records, out / "episodes.csv")


def run(args: argparse.Namespace) -> int:
    out = check_output_dir(args.out)
    env = make_env(args)
    agent = TwoLevelSarsa(SarsaConfig(seed=args.seed, use_abstract=not args.ground_only))
    records: list[EpisodeRecord] = []
    try:
        agent.learn(env, args.episodes, callback=records.append, progress=not args.no_progress)
    except KeyboardInterrupt:
        if not records:  # keep an earlier run's files rather than replace them with nothing
            print(
                "wrra train: interrupted before the first episode ended; nothing saved",
                file=sys.stderr,
            )
            return EXIT_INTERRUPTED
        _save(agent, records, out)
        print(
            f"wrra train: interrupted after {len(records)} of {args.episodes} episodes; saved "
            f"what was learned to {out}/policy.json, q_abstract.json and episodes.csv",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    _save(agent, records, out)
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
