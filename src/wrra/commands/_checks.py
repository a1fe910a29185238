"""Checks that ``wrra`` commands run on their arguments before any work starts."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from wrra.errors import CommandError

__all__ = ["check_output_dir", "non_negative_int", "positive_int"]


def check_output_dir(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """Create ``path`` as a folder if needed and prove it writable, before any work.

    Raises:
        CommandError: ``path`` is a file, lies under a file, or cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CommandError(f"{option} {path}: is a file, expected a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".wrra-write-check-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise CommandError(f"{option} {path}: cannot write there ({exc.strerror or exc})") from None
    return path


def _int_at_least(text: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {low}, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """An ``argparse`` type: a whole number >= 0 (seeds, offsets)."""
    return _int_at_least(text, 0)


def positive_int(text: str) -> int:
    """An ``argparse`` type: a whole number >= 1 (counts, episodes, sizes)."""
    return _int_at_least(text, 1)
