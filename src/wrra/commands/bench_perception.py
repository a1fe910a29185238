"""The ``wrra bench perception`` sub-command: arguments and run."""

from __future__ import annotations

import argparse

from wrra.bench.perception import AGENTS, LEVELS, run_perception_benchmark, write_report
from wrra.commands._checks import check_output_dir, positive_int
from wrra.errors import CommandError

__all__ = ["add_perception_parser", "run_perception_command"]


def _level(text: str) -> float:
    names = {"ideal": 0.0, "realistic": 1.0, "hard": 2.0}
    try:
        value = names[text] if text in names else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a noise level in [0, 4] or ideal / realistic / hard, got {text!r}"
        ) from None
    if not 0.0 <= value <= 4.0:
        raise argparse.ArgumentTypeError(f"expected a noise level in [0, 4], got {text!r}")
    return value


def add_perception_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``perception`` under ``wrra bench``."""

    p = sub.add_parser(
        "perception", help="place inference and success over a noise sweep (eval houses)"
    )
    p.add_argument("--houses", type=positive_int, default=20, help="eval houses (default 20)")
    p.add_argument("--seeds", type=positive_int, default=3, help="seeds per house (default 3)")
    p.add_argument(
        "--levels",
        nargs="+",
        type=_level,
        default=list(LEVELS),
        metavar="L",
        help="noise levels: 0 ideal .. 1 realistic .. 2 hard, up to 4 beyond hard "
        "(default 0 0.5 1 1.5 2)",
    )
    p.add_argument(
        "--agents", nargs="+", choices=AGENTS, default=list(AGENTS), help="agents to run"
    )
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the table and PNG")


def run_perception_command(args: argparse.Namespace) -> int:
    """Run the sweep and write ``perception.md``, ``perception.json``, ``perception.png``."""

    out = check_output_dir(args.out)
    episodes = run_perception_benchmark(
        houses=args.houses, seeds=args.seeds, levels=args.levels, agents=args.agents
    )
    if not episodes:
        raise CommandError("wrra bench perception: nothing to run")
    md, _, png = write_report(episodes, out)
    print(md.read_text(encoding="utf-8"))
    print(f"wrote {md}, {png}")
    return 0
