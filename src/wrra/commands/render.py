"""``wrra render``: draw a house layout (with the robot at its start) to a PNG.

wrra render --layout paper --out house.png [--width 800]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from wrra.envs.presets import load_layout
from wrra.envs.render import MAX_IMAGE_SIDE, render_world, save_png
from wrra.envs.world import World
from wrra.errors import CommandError, LayoutError

__all__ = ["add_arguments", "image_width", "run"]


def image_width(text: str) -> int:
    """An ``argparse`` type: a width in pixels, 64 to :data:`MAX_IMAGE_SIDE`."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 64 <= value <= MAX_IMAGE_SIDE:
        raise argparse.ArgumentTypeError(
            f"expected a width from 64 to {MAX_IMAGE_SIDE} pixels, got {value}"
        )
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--layout", required=True, metavar="PRESET|FILE", help="a preset name or a layout JSON file"
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="where to write the PNG")
    parser.add_argument(
        "--width",
        type=image_width,
        default=800,
        help=f"image width in pixels, 64 to {MAX_IMAGE_SIDE} (800)",
    )


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if not out.parent.is_dir():
        raise CommandError(f"--out {args.out}: folder {str(out.parent)!r} does not exist")
    if out.is_dir():
        raise CommandError(f"--out {args.out}: is a folder, expected a PNG file name")
    try:
        layout = load_layout(args.layout)
    except (LayoutError, OSError, ValueError) as exc:
        raise CommandError(str(exc).splitlines()[0]) from exc
    try:
        image = render_world(World(layout), width=args.width)
    except ValueError as exc:  # the house's aspect ratio makes the image too tall
        raise CommandError(f"--width {args.width}: {exc}") from exc
    try:
        save_png(image, out)
    except OSError as exc:
        raise CommandError(f"--out {args.out}: {exc.strerror or exc}") from exc
    print(f"wrote {out} ({image.shape[1]}x{image.shape[0]} pixels, layout {layout.name!r})")
    return 0
