"""``wrra bench``: the transfer benchmark and the speed benchmarks."""

from __future__ import annotations

import argparse
import json

from wrra.cli import CommandError
from wrra.commands._checks import check_output_dir, non_negative_int, positive_int


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench_command", metavar="BENCHMARK")
    sub.required = True
    t = sub.add_parser("transfer", help="transfer learning: every method on unseen houses")
    t.add_argument("--quick", action="store_true", help="the small benchmark (minutes)")
    t.add_argument("--methods", nargs="+", metavar="M", help="methods to run (default: all)")
    t.add_argument("--seeds", type=int, help="number of seeds")
    t.add_argument("--source-episodes", type=int, help="source episodes per seed")
    t.add_argument("--target-houses", type=int, help="unseen target houses")
    t.add_argument("--target-episodes", type=int, help="episodes per target house")
    t.add_argument("--sb3-steps", type=int, help="behavior steps per SB3 run")
    t.add_argument("--jobs", type=int, default=2, help="parallel runs (default 2)")
    t.add_argument("--backend", choices=("loky", "ray", "serial"), default="loky")
    t.add_argument("--address", help="Ray cluster address (else $RAY_ADDRESS or local)")
    t.add_argument("--out", required=True, metavar="DIR", help="folder for the result files")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    lr = sub.add_parser("learning", help="two-level SARSA's learning and transfer goals")
    lr.add_argument("--seeds", type=positive_int, help="seeds (default 5; 1 with --ablation)")
    lr.add_argument("--paper-episodes", type=positive_int, default=100)
    lr.add_argument("--target-houses", type=positive_int, default=20)
    lr.add_argument(
        "--target-episodes",
        type=positive_int,
        help="per target house (default 40; 30 with --ablation)",
    )
    lr.add_argument("--source-episodes", type=positive_int, default=300)
    lr.add_argument("--source-houses", type=positive_int, default=40)
    lr.add_argument("--jobs", type=positive_int, default=2)
    lr.add_argument("--out", metavar="DIR", help="also write the rows and the report here")
    lr.add_argument(
        "--ablation",
        action="store_true",
        help="the transfer study: each learner ingredient switched back in turn, "
        "π_ab alone, PaperPolicy and transfer learning on held-out houses",
    )
    lr.add_argument(
        "--variants", nargs="+", metavar="V", help="--ablation: variants to run (default all)"
    )
    lr.add_argument(
        "--eval-houses", type=non_negative_int, default=10, help="--ablation: eval houses"
    )
    lr.add_argument(
        "--houses",
        nargs="*",
        metavar="JSON",
        help="--ablation: hand-written layouts (default the ranch and the 3 × 3 grid)",
    )
    lr.add_argument(
        "--zero-shot-episodes",
        type=positive_int,
        default=10,
        help="--ablation: episodes of π_ab alone and of PaperPolicy per house",
    )
    kb = sub.add_parser("kb", help="knowledge base: numpy against pgmpy place inference")
    kb.add_argument("--repeats", type=int, default=200)
    kb.add_argument("--json", action="store_true")
    world = sub.add_parser("world", help="world: tick and behavior cost against pymunk")
    world.add_argument("--json", action="store_true")
    sarsa = sub.add_parser("sarsa", help="SARSA step cost against a plain reference")
    sarsa.add_argument("--steps", type=int, default=20000)


def _transfer(args: argparse.Namespace) -> int:
    from wrra.bench.protocol import METHODS, TransferProtocol
    from wrra.errors import ConfigError

    overrides = {
        "seeds": args.seeds,
        "source_episodes": args.source_episodes,
        "target_houses": args.target_houses,
        "target_episodes": args.target_episodes,
        "sb3_steps": args.sb3_steps,
    }
    overrides = {k: v for k, v in overrides.items() if v is not None}
    if args.methods:
        unknown = [m for m in args.methods if m not in METHODS]
        if unknown:
            raise CommandError(f"unknown method(s) {unknown}; choose from {', '.join(METHODS)}")
        overrides["methods"] = tuple(args.methods)
    try:
        protocol = (
            TransferProtocol.quick(**overrides) if args.quick else TransferProtocol(**overrides)
        )
    except ConfigError as exc:
        raise CommandError(str(exc)) from exc
    return run_and_report(protocol, args)


def run_and_report(protocol, args: argparse.Namespace) -> int:
    """Run a transfer protocol as the arguments say; print the summary and failures.

    Exit code 1 when a run failed (the others are written all the same)."""
    from wrra.bench.transfer import run_transfer_benchmark

    report = run_transfer_benchmark(
        protocol,
        args.out,
        jobs=args.jobs,
        backend=args.backend,
        progress=not args.no_progress,
        address=getattr(args, "address", None),
    )
    print((report.out_dir / "summary.md").read_text(encoding="utf-8"))
    for failed in report.failed:
        print(f"failed: {failed.describe()}")
    print(f"results in {report.out_dir}/ (results.csv, results.json, summary.md, curves.png)")
    return 1 if report.failed else 0


def _learning(args: argparse.Namespace) -> int:
    from wrra.bench.learning import (
        ABLATION,
        HAND_WRITTEN_HOUSES,
        run_learning_benchmark,
        run_transfer_study,
    )

    if args.out is not None:
        check_output_dir(args.out, "--out")
    if not args.ablation:
        report = run_learning_benchmark(
            seeds=args.seeds or 5,
            paper_episodes=args.paper_episodes,
            target_houses=args.target_houses,
            target_episodes=args.target_episodes or 40,
            source_episodes=args.source_episodes,
            source_houses=args.source_houses,
            jobs=args.jobs,
            out_dir=args.out,
        )
        print(report)
        return 0
    variants = tuple(args.variants or ABLATION)
    unknown = [v for v in variants if v not in ABLATION]
    if unknown:
        raise CommandError(f"unknown variant(s) {unknown}; choose from {', '.join(ABLATION)}")
    report = run_transfer_study(
        variants=variants,
        seeds=args.seeds or 1,
        source_episodes=args.source_episodes,
        source_houses=args.source_houses,
        eval_houses=args.eval_houses,
        houses=tuple(HAND_WRITTEN_HOUSES if args.houses is None else args.houses),
        target_episodes=args.target_episodes or 30,
        zero_shot_episodes=args.zero_shot_episodes,
        jobs=args.jobs,
        progress=False,
        out_dir=args.out,
    )
    print(report)
    return 1 if report.figures["failed_runs"] else 0


def run(args: argparse.Namespace) -> int:
    name = args.bench_command
    if name == "transfer":
        return _transfer(args)
    if name == "learning":
        return _learning(args)
    if name == "kb":
        from wrra.kb.bench import format_table, run_kb_benchmark

        rows = run_kb_benchmark(args.repeats)
        print(json.dumps(rows, indent=2) if args.json else format_table(rows))
        return 0
    if name == "world":
        from wrra.envs.bench import run_world_benchmark

        rows = run_world_benchmark()
        print(json.dumps(rows, indent=2) if args.json else _table(rows))
        return 0
    from wrra.relational.bench import sarsa_step_cost

    cost = sarsa_step_cost(args.steps)
    print(_table([{"measure": k, "value": v} for k, v in cost.items()]))
    return 0


def _table(rows: list[dict]) -> str:
    """Rows of dicts as a markdown table (numbers to 3 significant digits)."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        values = (r.get(k, "") for k in keys)
        cells = [f"{v:.3g}" if isinstance(v, float) else str(v) for v in values]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
