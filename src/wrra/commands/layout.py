"""``wrra layout``: validate a layout file, generate a house, or survey a family.

wrra layout validate FILE
wrra layout generate --seed N [--rooms K] [--family FAMILY] --out FILE
wrra layout survey --family FAMILY [--houses N] [--start S]

``validate`` prints one line per fault on standard error and exits 2 when the layout is
invalid. ``survey`` draws houses of a family and counts how many validate, listing each
rejected house with its faults.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wrra.commands._checks import non_negative_int, positive_int
from wrra.envs.generator import FAMILIES, draw_layout, generate_layout
from wrra.envs.layout_types import HouseLayout
from wrra.envs.presets import load_layout
from wrra.errors import CommandError, LayoutError

__all__ = ["add_arguments", "run", "summary"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    val = sub.add_parser("validate", help="check a layout JSON file (or a preset name)")
    val.add_argument("file", metavar="FILE", help="a layout JSON file or a preset name")
    gen = sub.add_parser("generate", help="generate a seeded house and write it as JSON")
    gen.add_argument("--seed", type=non_negative_int, required=True, help="a non-negative integer")
    gen.add_argument("--rooms", type=positive_int, default=None, help="number of rooms")
    gen.add_argument("--family", choices=FAMILIES, default="train")
    gen.add_argument("--out", required=True, metavar="FILE", help="where to write the JSON")
    sur = sub.add_parser("survey", help="count how many of a family's draws validate")
    sur.add_argument("--family", choices=FAMILIES, required=True)
    sur.add_argument("--houses", type=positive_int, default=100, help="how many seeds")
    sur.add_argument("--start", type=non_negative_int, default=0, help="the first seed")


def summary(layout: HouseLayout) -> str:
    """One line describing a layout."""
    return (
        f"{layout.name}: {len(layout.rooms)} rooms, {len(layout.doors)} doors, "
        f"{len(layout.objects)} objects; start in {layout.start.room!r}, "
        f"target {layout.target}"
    )


def run(args: argparse.Namespace) -> int:
    if args.action == "validate":
        return _validate(args.file)
    if args.action == "survey":
        return _survey(args.family, args.houses, args.start)
    out = Path(args.out)
    # The file is replaced by a rename, which would also replace a device or a folder.
    if out.exists() and not out.is_file():
        raise CommandError(f"{out}: not a regular file")
    if not out.parent.is_dir():
        raise CommandError(f"{out}: no folder {str(out.parent)!r}")
    try:
        layout = generate_layout(args.seed, family=args.family, rooms=args.rooms)
    except LayoutError as exc:
        raise CommandError(str(exc)) from exc
    try:
        layout.save(args.out)
    except OSError as exc:
        raise CommandError(f"{args.out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {args.out}: {summary(layout)}")
    return 0


def _validate(spec: str) -> int:
    try:
        layout = load_layout(spec)
    except LayoutError as exc:
        for fault in exc.faults:
            print(f"wrra layout: error: {fault}", file=sys.stderr)
        return 2
    print(f"valid: {summary(layout)}")
    return 0


def _survey(family: str, houses: int, start: int) -> int:
    valid = 0
    for seed in range(start, start + houses):
        layout = draw_layout(seed, family=family)
        try:
            layout.validate()
        except LayoutError as exc:
            print(f"rejected {layout.name}: " + "; ".join(exc.faults))
            continue
        valid += 1
    print(f"{family}: {valid} of {houses} draws valid ({100.0 * valid / houses:.1f}%)")
    return 0
