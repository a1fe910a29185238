"""``wrra layout``: validate a layout file, or generate a house and save it.

wrra layout validate FILE
wrra layout generate --seed N [--rooms K] [--family train|eval] --out FILE
"""

from __future__ import annotations

import argparse

from wrra.cli import CommandError
from wrra.envs.layout import HouseLayout
from wrra.errors import LayoutError

__all__ = ["add_arguments", "run", "summary"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    val = sub.add_parser("validate", help="check a layout JSON file (or a preset name)")
    val.add_argument("file", metavar="FILE", help="a layout JSON file or a preset name")
    gen = sub.add_parser("generate", help="generate a seeded house and write it as JSON")
    gen.add_argument("--seed", type=int, required=True, help="a non-negative integer")
    gen.add_argument("--rooms", type=int, default=None, help="number of rooms, 4 to 12")
    gen.add_argument("--family", choices=("train", "eval"), default="train")
    gen.add_argument("--out", required=True, metavar="FILE", help="where to write the JSON")


def summary(layout: HouseLayout) -> str:
    """One line describing a layout."""
    return (
        f"{layout.name}: {len(layout.rooms)} rooms, {len(layout.doors)} doors, "
        f"{len(layout.objects)} objects; start in {layout.start.room!r}, "
        f"target {layout.target}"
    )


def run(args: argparse.Namespace) -> int:
    from wrra.envs.presets import load_layout

    try:
        if args.action == "validate":
            print(f"valid: {summary(load_layout(args.file))}")
            return 0
        from wrra.envs.generator import generate_layout

        layout = generate_layout(args.seed, family=args.family, rooms=args.rooms)
        try:
            layout.save(args.out)
        except OSError as exc:
            raise CommandError(f"{args.out}: cannot write: {exc.strerror or exc}") from exc
        print(f"wrote {args.out}: {summary(layout)}")
        return 0
    except LayoutError as exc:
        raise CommandError(str(exc)) from exc
