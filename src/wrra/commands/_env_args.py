"""Arguments shared by the commands that make a house env."""

from __future__ import annotations

import argparse

from wrra.commands._checks import positive_int
from wrra.envs.config import NOISE_PRESETS
from wrra.envs.generator import FAMILIES
from wrra.envs.house_env import HouseEnv
from wrra.errors import CommandError, WrraError

__all__ = ["add_env_arguments", "make_env"]


def add_env_arguments(parser: argparse.ArgumentParser, default_family: str | None) -> None:
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--layout", metavar="PRESET|FILE", help="a preset name or a layout JSON")
    where.add_argument(
        "--family",
        choices=FAMILIES,
        default=None,
        help=f"generated houses of a family (default: {default_family or 'the paper house'})",
    )
    parser.add_argument("--houses", type=positive_int, help="with --family: use its first K houses")
    parser.add_argument("--target", metavar="CLASS", help="target room class (e.g. Kitchen)")
    parser.add_argument("--max-behaviors", type=positive_int, default=60, help="truncation (60)")
    parser.add_argument(
        "--world-preset",
        choices=tuple(NOISE_PRESETS),
        default=None,
        metavar="PRESET",
        help="sensor-noise preset: " + ", ".join(NOISE_PRESETS) + " (HouseEnv's default, "
        "noise-free; the transfer benchmark runs realistic)",
    )
    parser.set_defaults(_default_family=default_family)


def make_env(args: argparse.Namespace) -> HouseEnv:
    """The env the arguments describe (a plain HouseEnv).

    Raises:
        CommandError: the layout, family or target is not usable; one line.
    """
    family = args.family
    layout = args.layout
    if layout is None and family is None:
        family = args._default_family
        if family is None:
            layout = "paper"
    if args.houses is not None and family is None:
        raise CommandError("--houses needs --family (or a command whose default is a family)")
    try:
        return HouseEnv(
            layout=layout,
            family=family,
            houses=args.houses,
            target=args.target,
            max_behaviors=args.max_behaviors,
            world_config=args.world_preset,
        )
    except (WrraError, ValueError, OSError) as exc:
        raise CommandError(str(exc).splitlines()[0] if str(exc) else repr(exc)) from exc
