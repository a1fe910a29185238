"""``wrra case-study``: the paper's case study, step by step.

Exit codes: 0 the robot reached the target room; 3 the episode ran to its end
without reaching it (the robot believed it was there but was not, or it ran out of
steps); 2 bad arguments (one line on stderr); 130 interrupted; 1 an unexpected error
(a bug: Python's traceback).
"""

from __future__ import annotations

import argparse

from wrra.commands._checks import check_output_dir, non_negative_int
from wrra.envs.case_study import format_case_study, run_case_study

__all__ = ["EXIT_NOT_REACHED", "EXIT_REACHED", "add_arguments", "run"]

#: The robot reached the target room.
EXIT_REACHED = 0
#: The episode ended without reaching the target room (distinct from 1, a crash).
EXIT_NOT_REACHED = 3

_EPILOG = (
    "exit codes: 0 target room reached; 3 episode ended without reaching it; "
    "2 bad arguments; 130 interrupted; 1 unexpected error"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = _EPILOG
    parser.add_argument(
        "--seed", type=non_negative_int, default=0, help="reset seed, >= 0 (default 0)"
    )
    parser.add_argument("--render", metavar="DIR", help="write one PNG per step into DIR")


def run(args: argparse.Namespace) -> int:
    render_dir = None if args.render is None else check_output_dir(args.render, "--render")
    steps, success = run_case_study(seed=args.seed, render_dir=render_dir)
    print(format_case_study(steps, success))
    if render_dir is not None:
        print(f"{len(steps)} images written to {render_dir}")
    return EXIT_REACHED if success else EXIT_NOT_REACHED
