"""Versioned JSON files: atomic writes and checked reads."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from wrra.errors import PolicyFormatError

__all__ = ["read_versioned", "write_json_atomic"]


def write_json_atomic(path: str | os.PathLike[str], payload: Any) -> Path:
    """Write ``payload`` as JSON to ``path`` through a temporary file and a rename,
    so a reader never sees half a file."""
    path = Path(path)
    text = json.dumps(payload, ensure_ascii=False, indent=1, allow_nan=False) + "\n"
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    seen: dict[str, Any] = {}
    for key, value in pairs:
        if key in seen:
            raise _Duplicate(key)
        seen[key] = value
    return seen


class _Duplicate(Exception):
    pass


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def read_versioned(
    path: str | os.PathLike[str], fmt: str, version: int, body: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a ``{"format": fmt, "version": n, body: {...}, "metadata": {...}}`` file.

    Returns:
        The body object and the metadata object (empty when absent).

    Raises:
        FileNotFoundError: no such file.
        PolicyFormatError: not JSON, another format, a newer or invalid version, a
            missing or non-object body, duplicate keys or unknown top-level keys. The
            message starts with the file name.
    """
    path = Path(path)

    def fail(problem: str) -> PolicyFormatError:
        return PolicyFormatError(f"{path}: {problem}")

    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise fail(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        data = json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_reject_constant)
    except _Duplicate as exc:
        raise fail(f"duplicate key {exc.args[0]!r}") from None
    except ValueError as exc:
        raise fail(f"not valid JSON ({exc})") from None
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
