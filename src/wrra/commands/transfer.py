"""``wrra transfer``: learn on source houses, transfer π_ab, learn on unseen houses,
and compare with learning from scratch and with π_ab alone (no target learning) on
the same targets and seeds.

The options and their defaults are the transfer benchmark's
(:class:`~wrra.bench.protocol.TransferProtocol`), with these three methods only.
"""

from __future__ import annotations

import argparse

from wrra.bench.protocol import TransferProtocol
from wrra.commands._checks import check_output_dir
from wrra.commands.bench import (
    add_protocol_arguments,
    add_run_arguments,
    protocol_from_args,
    run_and_report,
)

#: The methods this command compares.
METHODS = ("two-level-scratch", "two-level-transfer", "two-level-zero-shot")


def _base() -> TransferProtocol:
    return TransferProtocol(methods=METHODS)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_protocol_arguments(parser, _base())
    add_run_arguments(parser)


def run(args: argparse.Namespace) -> int:
    check_output_dir(args.out, "--out")
    return run_and_report(protocol_from_args(args, _base()), args)
