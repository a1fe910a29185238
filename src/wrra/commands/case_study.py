"""``wrra case-study``: the paper's case study, step by step."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="reset seed (default 0)")
    parser.add_argument("--render", metavar="DIR", help="write one PNG per step into DIR")


def run(args: argparse.Namespace) -> int:
    from wrra.envs.case_study import format_case_study, run_case_study

    steps, success = run_case_study(seed=args.seed, render_dir=args.render)
    print(format_case_study(steps, success))
    if args.render:
        print(f"{len(steps)} images written to {args.render}")
    return 0 if success else 1
