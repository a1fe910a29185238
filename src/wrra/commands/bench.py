"""``wrra bench``: the transfer benchmark and the speed benchmarks.

The transfer benchmark's options are made from
:class:`~wrra.bench.protocol.TransferProtocol`'s fields (:func:`add_protocol_arguments`),
so the command line and the library share one set of defaults.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

from wrra.bench.learning import (
    ABLATION,
    HAND_WRITTEN_HOUSES,
    run_learning_benchmark,
    run_transfer_study,
)
from wrra.bench.protocol import TransferProtocol
from wrra.bench.runner import BACKENDS
from wrra.bench.solvability import format_report, run_layout_solvability, run_solvability
from wrra.bench.transfer import run_transfer_benchmark
from wrra.commands._checks import check_output_dir, non_negative_int, positive_int
from wrra.commands.bench_perception import add_perception_parser, run_perception_command
from wrra.envs.bench import run_world_benchmark
from wrra.envs.config import NOISE_PRESETS
from wrra.envs.presets import PRESETS, load_layout
from wrra.errors import CommandError, ConfigError, LayoutError, WrraError
from wrra.kb.bench import format_table, run_kb_benchmark
from wrra.markdown import markdown_table
from wrra.relational.bench import sarsa_step_cost

__all__ = ["add_protocol_arguments", "protocol_from_args", "run_and_report"]

# Options for TransferProtocol fields: (flag, argparse keywords, help).
_PROTOCOL_OPTIONS: dict[str, tuple[str, dict[str, Any], str]] = {
    "source_family": (
        "--source-family",
        {"metavar": "FAMILY"},
        "layout family of the source houses",
    ),
    "target_families": (
        "--target-family",
        {"nargs": "+", "metavar": "FAMILY"},
        "layout families of the unseen target houses (one or more)",
    ),
    "target_layouts": (
        "--target-layout",
        {"nargs": "+", "metavar": "FILE"},
        "your own houses as targets: layout JSON files or preset names (replace the families)",
    ),
    "source_houses": ("--source-houses", {"type": positive_int}, "source houses drawn from"),
    "source_episodes": (
        "--source-episodes",
        {"type": positive_int},
        "two-level SARSA episodes on source houses per seed",
    ),
    "target_houses": ("--target-houses", {"type": positive_int}, "target houses per family"),
    "target_episodes": (
        "--target-episodes",
        {"type": positive_int},
        "episodes per target house of the tabular and fixed methods",
    ),
    "sb3_steps": ("--sb3-steps", {"type": positive_int}, "behavior steps per SB3 target run"),
    "sb3_source_multiplier": (
        "--sb3-source-multiplier",
        {"type": float, "metavar": "K"},
        "SB3 pre-training budget: K times two-level SARSA's source steps",
    ),
    "seeds": ("--seeds", {"type": positive_int}, "number of seeds"),
    "max_behaviors": ("--max-behaviors", {"type": positive_int}, "behaviors per episode"),
    "world_preset": (
        "--world-preset",
        {"choices": tuple(NOISE_PRESETS), "metavar": "PRESET"},
        "sensor-noise preset of every house: " + ", ".join(NOISE_PRESETS),
    ),
    "threshold": ("--threshold", {"type": float}, "success rate that counts as learned"),
    "window": ("--window", {"type": positive_int}, "moving-average window in episodes"),
    "methods": ("--methods", {"nargs": "+", "metavar": "M"}, "methods to run"),
    "stall_guard": (
        "--stall-guard",
        {"action": "store_const", "const": True},
        "random, paper-policy and two-level-zero-shot act with the stall guard",
    ),
}
_TUPLES = ("target_families", "target_layouts", "methods")


def _shown(value: Any) -> str:
    return " ".join(value) if isinstance(value, tuple) else str(value)


def add_protocol_arguments(
    parser: argparse.ArgumentParser,
    defaults: TransferProtocol,
    quick: TransferProtocol | None = None,
) -> None:
    """One option per :data:`_PROTOCOL_OPTIONS` field; its help shows the default read
    from ``defaults`` (a :class:`TransferProtocol`) and, if given, ``quick``'s."""
    for name, (flag, kwargs, text) in _PROTOCOL_OPTIONS.items():
        default = getattr(defaults, name)
        shown = _shown(default) or "none"
        if quick is not None and getattr(quick, name) != default:
            shown += f"; with --quick {_shown(getattr(quick, name))}"
        parser.add_argument(flag, dest=name, default=None, help=f"{text} ({shown})", **kwargs)
    parser.add_argument(
        "--sarsa",
        nargs="+",
        metavar="FIELD=VALUE",
        help="two-level SARSA settings other than SarsaConfig's defaults, e.g. "
        "export_average=0.25 (none)",
    )


def _sarsa_override(text: str) -> tuple[str, Any]:
    """``"field=value"`` as a pair; the value read as JSON (numbers, true, false)
    where it parses, ``inf`` as infinity, else as the string."""
    name, sep, raw = text.partition("=")
    if not sep or not name:
        raise CommandError(f"--sarsa {text!r}: expected FIELD=VALUE, e.g. export_average=0.25")
    if raw == "inf":
        return name, math.inf
    try:
        return name, json.loads(raw)
    except json.JSONDecodeError:
        return name, raw


def protocol_from_args(args: argparse.Namespace, base: TransferProtocol) -> TransferProtocol:
    """``base`` with the protocol options given on the command line.

    Raises:
        CommandError: the settings are invalid or a ``--target-layout`` is unreadable.
    """
    changes = {}
    for name in _PROTOCOL_OPTIONS:
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = tuple(value) if name in _TUPLES else value
    if getattr(args, "sarsa", None):
        changes["sarsa"] = tuple(_sarsa_override(text) for text in args.sarsa)
    try:
        protocol = dataclasses.replace(base, **changes)
        for spec in protocol.target_layouts:
            load_layout(spec)  # a bad file fails here, before any run
    except (WrraError, OSError) as exc:
        raise CommandError(str(exc)) from exc
    return protocol


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """Where and how the runs go: --out, --resume, --reuse-from, --jobs, --backend."""
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the result files")
    parser.add_argument(
        "--resume",
        action="store_true",
        help="reuse the runs already finished in --out (same settings), run the rest",
    )
    parser.add_argument(
        "--reuse-from",
        metavar="DIR",
        help="copy the runs of another benchmark folder that have the same inputs "
        "instead of running them (e.g. a K = 1 run for a K = 10 one)",
    )
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel runs (2)")
    parser.add_argument("--backend", choices=BACKENDS, default="processes")
    parser.add_argument("--address", help="Ray cluster address (else $RAY_ADDRESS or local)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench_command", metavar="BENCHMARK")
    sub.required = True
    t = sub.add_parser("transfer", help="transfer learning: every method on unseen houses")
    t.add_argument("--quick", action="store_true", help="the small benchmark (minutes)")
    add_protocol_arguments(t, TransferProtocol(), TransferProtocol.quick())
    add_run_arguments(t)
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
        "--eval-houses",
        type=non_negative_int,
        default=10,
        help="--ablation: houses per held-out family (eval, stress, large, grid)",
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
    kb.add_argument("--repeats", type=positive_int, default=200)
    kb.add_argument("--json", action="store_true")
    world = sub.add_parser("world", help="world: tick and behavior cost against pymunk")
    world.add_argument("--json", action="store_true")
    world.add_argument(
        "--vector-steps", type=int, default=200, help="env steps for the AsyncVectorEnv rows"
    )
    sol = sub.add_parser(
        "solvability", help="generated or your own houses: solved, rejected, failed"
    )
    where = sol.add_mutually_exclusive_group(required=True)
    where.add_argument("--family", help="a generator family (train, eval, ...)")
    where.add_argument(
        "--layout",
        nargs="+",
        metavar="FILE",
        help="your own houses: layout JSON files or preset names",
    )
    sol.add_argument("--houses", type=positive_int, help="with --family: houses (default 100)")
    sol.add_argument("--start", type=non_negative_int, help="with --family: first house's seed (0)")
    sol.add_argument("--max-behaviors", type=positive_int, default=60)
    sol.add_argument(
        "--episodes", type=positive_int, default=1, help="episodes per agent and house (1)"
    )
    sol.add_argument(
        "--world-preset",
        choices=tuple(NOISE_PRESETS),
        default=None,
        metavar="PRESET",
        help="sensor-noise preset: " + ", ".join(NOISE_PRESETS) + " (default: noise-free)",
    )
    add_perception_parser(sub)
    sarsa = sub.add_parser("sarsa", help="SARSA step cost against a plain reference")
    sarsa.add_argument("--steps", type=positive_int, default=20000)


def _transfer(args: argparse.Namespace) -> int:
    check_output_dir(args.out, "--out")
    base = TransferProtocol.quick() if args.quick else TransferProtocol()
    return run_and_report(protocol_from_args(args, base), args)


def run_and_report(protocol: TransferProtocol, args: argparse.Namespace) -> int:
    """Run a transfer protocol as the arguments say; print the summary and failures.

    Exit code 1 when a run failed (the others are written all the same)."""
    try:
        report = run_transfer_benchmark(
            protocol,
            args.out,
            jobs=args.jobs,
            backend=args.backend,
            progress=not args.no_progress,
            address=getattr(args, "address", None),
            resume=args.resume,
            reuse_from=getattr(args, "reuse_from", None),
        )
    except ConfigError as exc:
        raise CommandError(str(exc)) from exc
    print((report.out_dir / "summary.md").read_text(encoding="utf-8"))
    for failed in report.failed:
        print(f"failed: {failed.describe()}")
    print(
        f"results in {report.out_dir}/ (results.csv, results.json, summary.md, curves.png, "
        "curves_total.png, runs/)"
    )
    return 1 if report.failed else 0


def _learning(args: argparse.Namespace) -> int:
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
        houses_per_family=args.eval_houses,
        houses=tuple(HAND_WRITTEN_HOUSES if args.houses is None else args.houses),
        target_episodes=args.target_episodes or 30,
        zero_shot_episodes=args.zero_shot_episodes,
        jobs=args.jobs,
        progress=False,
        out_dir=args.out,
    )
    print(report)
    return 1 if report.figures["failed_runs"] else 0


def _solvability(args: argparse.Namespace) -> int:
    if args.layout is not None:
        for flag, value in (("--houses", args.houses), ("--start", args.start)):
            if value is not None:
                raise CommandError(f"{flag} goes with --family, not with --layout")
        # A missing file is a typo to fix before any run, not a house to reject.
        missing = [f for f in args.layout if f not in PRESETS and not Path(f).is_file()]
        if missing:
            raise CommandError(
                f"--layout: neither a preset ({', '.join(PRESETS)}) nor a file: "
                + ", ".join(missing)
            )
        report = run_layout_solvability(
            args.layout,
            max_behaviors=args.max_behaviors,
            world_preset=args.world_preset,
            episodes=args.episodes,
        )
    else:
        try:
            report = run_solvability(
                args.family,
                100 if args.houses is None else args.houses,
                start=args.start or 0,
                max_behaviors=args.max_behaviors,
                world_preset=args.world_preset,
                episodes=args.episodes,
            )
        except LayoutError as exc:
            raise CommandError(str(exc)) from exc
    print(format_report(report))
    return 0


def run(args: argparse.Namespace) -> int:
    name = args.bench_command
    if name == "transfer":
        return _transfer(args)
    if name == "learning":
        return _learning(args)
    if name == "kb":
        rows = run_kb_benchmark(args.repeats)
        print(json.dumps(rows, indent=2) if args.json else format_table(rows))
        return 0
    if name == "world":
        rows = run_world_benchmark(vector_steps=args.vector_steps)
        print(json.dumps(rows, indent=2) if args.json else _table(rows))
        return 0
    if name == "solvability":
        return _solvability(args)
    if name == "perception":
        return run_perception_command(args)
    cost = sarsa_step_cost(args.steps)
    print(_table([{"measure": k, "value": v} for k, v in cost.items()]))
    return 0


def _table(rows: list[dict]) -> str:
    """Rows of dicts as a markdown table (numbers to 3 significant digits)."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    cells = [
        [f"{v:.3g}" if isinstance(v, float) else str(v) for v in (r.get(k, "") for k in keys)]
        for r in rows
    ]
    return markdown_table(keys, cells)
