"""``wrra policy``: read a saved abstract policy.

wrra policy show FILE [--top N]

``show`` prints π_ab in the paper's notation, ``π_ab(σ, α) = p``, the most visited
abstract situation first; the output reads back with
:func:`wrra.relational.policy_text.parse_policy_text`.
"""

from __future__ import annotations

import argparse

from wrra.commands._checks import positive_int
from wrra.errors import CommandError
from wrra.navigation.vocabulary import NAVIGATION
from wrra.relational.policy import AbstractPolicy
from wrra.relational.policy_text import format_policy

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    show = sub.add_parser("show", help="print π_ab in the paper's notation, most visited first")
    show.add_argument("file", metavar="FILE", help="a policy.json written by wrra train")
    show.add_argument(
        "--top", type=positive_int, default=None, help="only the N most visited situations"
    )


def run(args: argparse.Namespace) -> int:
    try:
        policy = AbstractPolicy.load(args.file, vocabulary=NAVIGATION)
    except FileNotFoundError:
        raise CommandError(f"{args.file}: no such file") from None
    print(format_policy(policy, top=args.top))
    return 0
