"""Versioned JSON files: atomic writes and checked reads."""

from __future__ import annotations

import errno
import json
import math
import os
from pathlib import Path
from typing import Any

from wrra.errors import PolicyFormatError
from wrra.files import atomic_write_text
from wrra.jsonfile import read_json

__all__ = ["check_number", "read_versioned", "write_json_atomic"]


def write_json_atomic(path: str | os.PathLike[str], payload: Any) -> Path:
    """Write ``payload`` as JSON to ``path`` through a temporary file and a rename,
    so a reader never sees half a file (the umask is respected)."""
    text = json.dumps(payload, ensure_ascii=False, indent=1, allow_nan=False) + "\n"
    return atomic_write_text(path, text)


def read_versioned(
    path: str | os.PathLike[str], fmt: str, version: int, body: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a ``{"format": fmt, "version": n, body: {...}, "metadata": {...}}`` file.

    Returns:
        The body object and the metadata object (empty when absent).

    Raises:
        FileNotFoundError: no such file.
        PolicyFormatError: an unreadable file, not strict JSON (see
            :func:`wrra.jsonfile.parse_json`), another format, a newer or invalid
            version, a missing or non-object body, or unknown top-level keys. The
            message starts with the file name.
    """
    path = Path(path)

    def fail(problem: str) -> PolicyFormatError:
        return PolicyFormatError(f"{path}: {problem}")

    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, "no such file", str(path))
    data = read_json(path, PolicyFormatError)
    if not isinstance(data, dict):
        raise fail(f"expected a JSON object, found {type(data).__name__}")
    if data.get("format") != fmt:
        raise fail(f'"format" is {data.get("format")!r}, expected {fmt!r}')
    found = data.get("version")
    if not isinstance(found, int) or isinstance(found, bool) or found < 1:
        raise fail(f'"version" must be a positive integer, found {found!r}')
    if found > version:
        raise fail(
            f"format version {found} is newer than this wrra reads ({version}); upgrade wrra"
        )
    unknown = sorted(set(data) - {"format", "version", body, "metadata"})
    if unknown:
        raise fail(f"unknown top-level key(s): {', '.join(map(repr, unknown))}")
    if body not in data:
        raise fail(f'missing "{body}"')
    if not isinstance(data[body], dict):
        raise fail(f'"{body}" must be an object, found {type(data[body]).__name__}')
    metadata = data.get("metadata", {})
    if not isinstance(metadata, dict):
        raise fail(f'"metadata" must be an object, found {type(metadata).__name__}')
    return data[body], metadata


def check_number(value: Any, where: str, path: Path) -> float:
    """A finite JSON number as float, or a ``PolicyFormatError`` naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise PolicyFormatError(f"{path}: {where}: expected a finite number, found {value!r}")
    return float(value)
