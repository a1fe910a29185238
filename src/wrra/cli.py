"""The ``wrra`` command.

Each subcommand lives in ``wrra.commands.<name>`` and is imported only when used, so
``wrra kb query`` never pays for torch or pymunk. A command module exposes
``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

# Commands import it from here; it lives in wrra.errors so that ``python -m wrra.cli``
# (where this module is __main__) catches the same class.
from wrra.errors import CommandError, WrraError

__all__ = ["COMMANDS", "CommandError", "build_parser", "main"]

# name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "kb": ("wrra.commands.kb", "query the commonsense knowledge base"),
    "layout": ("wrra.commands.layout", "validate or generate house layouts"),
    "render": ("wrra.commands.render", "draw a house layout to a PNG"),
    "case-study": ("wrra.commands.case_study", "run the paper's case study"),
    "train": ("wrra.commands.train", "train two-level SARSA"),
    "evaluate": ("wrra.commands.evaluate", "evaluate an abstract policy"),
    "policy": ("wrra.commands.policy", "print a saved abstract policy in the paper's notation"),
    "transfer": ("wrra.commands.transfer", "transfer an abstract policy to unseen houses"),
    "bench": ("wrra.commands.bench", "run benchmarks"),
}


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; only the command named first in ``argv`` gets its arguments."""
    parser = argparse.ArgumentParser(prog="wrra", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, (module_name, help_text) in COMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        # Only the chosen command's module is imported (the others cost imports).
        if list(argv[:1]) == [name]:
            module = importlib.import_module(module_name)
            module.add_arguments(sp)
            sp.set_defaults(_module=module_name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(args_list).parse_args(args_list)
    module = importlib.import_module(args._module)
    try:
        return int(module.run(args) or 0)
    except (CommandError, WrraError) as exc:
        # Bad input named by the library: one line, never a traceback.
        print(f"wrra {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
