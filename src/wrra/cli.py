"""The ``wrra`` command.

Each subcommand lives in ``wrra.commands.<name>`` and is imported only when used, so
``wrra kb query`` never pays for torch or pymunk. A command module exposes
``add_arguments(parser)`` and ``run(args) -> int``.

Exit codes shared by every command: 0 success; 2 bad input (argparse's usage errors
and the library's own errors, printed as one line); 130 interrupted (Ctrl-C); 1 an
unexpected error, with Python's traceback. ``case-study`` adds 3 (see its help).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from wrra.errors import CommandError, WrraError

# CommandError stays importable from here for older callers; commands import it from
# wrra.errors (nothing should import the entry point).
__all__ = [
    "COMMANDS",
    "EXIT_BAD_INPUT",
    "EXIT_BROKEN_PIPE",
    "EXIT_INTERRUPTED",
    "CommandError",
    "build_parser",
    "main",
]

#: Exit code of bad input: one line on stderr, as argparse does for usage errors.
EXIT_BAD_INPUT = 2
#: Exit code after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130
#: Exit code when the reader of stdout went away (128 + SIGPIPE, as shells report it).
EXIT_BROKEN_PIPE = 141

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
    try:
        module = importlib.import_module(args._module)
        code = int(module.run(args) or 0)
        sys.stdout.flush()  # a closed pipe fails here, not at interpreter exit
        return code
    except WrraError as exc:  # CommandError included
        # Bad input named by the library: one line, never a traceback.
        print(f"wrra {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"wrra {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (``wrra policy show … | head``): stop quietly, as
        # Unix tools do; stdout is pointed at devnull so the exit flush does not fail.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
