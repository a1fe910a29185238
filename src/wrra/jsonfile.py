"""Strict JSON reading for user files: layouts, policies, value tables, results.

``json.loads`` alone accepts duplicate keys (the last wins), ``NaN``, integers of any length
and, on deep nesting, fails with ``RecursionError``. :func:`parse_json` turns every such case,
and undecodable bytes, into one exception type that the caller chooses, with a message that
names the file and the place.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["MAX_INT_DIGITS", "MAX_NESTING", "parse_json", "read_json"]

#: Longest integer literal accepted: more digits than any count, seed or coordinate needs.
MAX_INT_DIGITS = 18
#: Deepest nesting of arrays and objects accepted; real files need fewer than ten.
MAX_NESTING = 64


class _Reject(Exception):
    pass


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    seen: dict[str, Any] = {}
    for key, value in pairs:
        if key in seen:
            raise _Reject(f"duplicate key {key!r}")
        seen[key] = value
    return seen


def _reject_constant(name: str) -> float:
    raise _Reject(f"{name} is not a number JSON allows")


def _bounded_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise _Reject(f"an integer of {digits} digits (at most {MAX_INT_DIGITS})")
    return int(text)


def _nesting_depth(text: str) -> int:
    """The deepest bracket nesting outside strings, found without recursion."""
    depth = deepest = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_NESTING:
                    return deepest
        elif ch in "]}":
            depth -= 1
    return deepest


def parse_json(data: bytes | str, where: str, error: Callable[[str], Exception]) -> Any:
    """Parse ``data`` strictly; every fault raises ``error(f"{where}: ...")``.

    >>> parse_json('{"a": 1}', "x.json", ValueError)
    {'a': 1}
    >>> parse_json('{"a": 1, "a": 2}', "x.json", ValueError)
    Traceback (most recent call last):
    ...
    ValueError: x.json: duplicate key 'a'
    """
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise error(f"{where}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    else:
        text = data
    if _nesting_depth(text) > MAX_NESTING:
        raise error(f"{where}: nested deeper than {MAX_NESTING} levels")
    try:
        return json.loads(
            text,
            object_pairs_hook=_no_duplicates,
            parse_constant=_reject_constant,
            parse_int=_bounded_int,
        )
    except _Reject as exc:
        raise error(f"{where}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise error(f"{where}: line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    except (ValueError, RecursionError) as exc:
        raise error(f"{where}: not valid JSON ({exc})") from None


def read_json(path: str | os.PathLike[str], error: Callable[[str], Exception]) -> Any:
    """:func:`parse_json` of a file's bytes; the message starts with the file's path.

    A missing or unreadable file raises ``error`` too, never a bare ``OSError``.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return parse_json(data, str(path), error)
