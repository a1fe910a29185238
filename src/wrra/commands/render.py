"""``wrra render``: draw a house layout (with the robot at its start) to a PNG.

wrra render --layout paper --out house.png [--width 800]
"""

from __future__ import annotations

import argparse

from wrra.cli import CommandError
from wrra.errors import LayoutError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--layout", required=True, metavar="PRESET|FILE", help="a preset name or a layout JSON file"
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="where to write the PNG")
    parser.add_argument("--width", type=int, default=800, help="image width in pixels (>= 64)")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from wrra.envs.presets import load_layout
    from wrra.envs.render import render_world, save_png
    from wrra.envs.world import World

    if args.width < 64:
        raise CommandError(f"--width must be at least 64 pixels, got {args.width}")
    out = Path(args.out)
    if not out.parent.is_dir():
        raise CommandError(f"--out {args.out}: folder {str(out.parent)!r} does not exist")
    try:
        layout = load_layout(args.layout)
    except (LayoutError, OSError, ValueError) as exc:
        raise CommandError(str(exc).splitlines()[0]) from exc
    image = render_world(World(layout), width=args.width)
    try:
        save_png(image, out)
    except OSError as exc:
        raise CommandError(f"--out {args.out}: {exc.strerror or exc}") from exc
    print(f"wrote {out} ({image.shape[1]}x{image.shape[0]} pixels, layout {layout.name!r})")
    return 0
