"""House layouts to and from JSON.

JSON form (:func:`layout_to_json`, :func:`read_layout`)::

    {"name": "paper", "target": "Kitchen",
     "start": {"room": "living", "pose": [x, y, theta]},
     "rooms": [{"id": "living", "class": "LivingRoom", "rect": [x0, y0, x1, y1]}, ...],
     "doors": [{"id": "d1", "rooms": ["living", "kitchen"], "position": [x, y],
                "width": 0.9}, ...],
     "objects": [{"id": "sofa1", "class": "Sofa", "room": "living",
                  "pose": [x, y, theta], "footprint": [width, depth]}, ...]}

Files are read strictly (:func:`wrra.jsonfile.read_json`: no duplicate keys, no NaN, no
huge integers or deep nesting, UTF-8 only). Every structural fault is collected, each
starting with its JSON path, e.g. ``doors[2].width: expected a number, got a string``;
a layout whose structure is sound is then validated (:mod:`wrra.envs.layout_validation`).

>>> from wrra.envs.presets import load_preset
>>> paper = load_preset("paper")
>>> read_layout(layout_to_json(paper)) == paper
True
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from wrra.envs.dimensions import MAX_LAYOUT_DOORS, MAX_LAYOUT_OBJECTS, MAX_LAYOUT_ROOMS
from wrra.envs.layout_types import (
    ConceptSource,
    Door,
    HouseLayout,
    HouseObject,
    Rect,
    Room,
    Start,
)
from wrra.envs.layout_validation import validate_layout
from wrra.errors import LayoutError
from wrra.files import atomic_write_text
from wrra.jsonfile import read_json

__all__ = ["layout_from_json", "layout_to_json", "layout_to_text", "read_layout", "save_layout"]

_LIMITS = {"rooms": MAX_LAYOUT_ROOMS, "doors": MAX_LAYOUT_DOORS, "objects": MAX_LAYOUT_OBJECTS}


class _Bad(Exception):
    """The value at this place is unusable; its fault is already recorded."""


class _Reader:
    """Reads one JSON value into layout types, recording every fault with its path."""

    def __init__(self) -> None:
        self.faults: list[str] = []

    def fail(self, path: str, message: str) -> _Bad:
        self.faults.append(f"{path}: {message}")
        return _Bad()

    def fields(self, value: object, path: str, required: Sequence[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path, f"expected an object, got {_type_name(value)}")
        for key in value:
            if key not in required:
                # Recorded, and reading goes on: the known fields may hold more faults.
                self.fail(_join(path, str(key)), f"unknown field (expected {', '.join(required)})")
        bad = False
        for key in required:
            if key not in value:
                self.fail(_join(path, key), "missing field")
                bad = True
        if bad:
            raise _Bad()
        return value

    def string(self, value: object, path: str) -> str:
        if not isinstance(value, str):
            raise self.fail(path, f"expected a string, got {_type_name(value)}")
        if not value.strip():
            raise self.fail(path, "must not be empty")
        return value

    def number(self, value: object, path: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(path, f"expected a number, got {_type_name(value)}")
        try:
            return float(value)
        except OverflowError:  # an int too large for a float
            raise self.fail(path, "is too large") from None

    def list(self, value: object, path: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(path, f"expected a list, got {_type_name(value)}")
        return value

    def numbers(self, value: object, path: str, n: int) -> tuple[float, ...]:
        items = self.list(value, path)
        if len(items) != n:
            raise self.fail(path, f"expected {n} numbers, got {len(items)}")
        return tuple(self.each(items, path, self.number))

    def each(self, items: list[Any], path: str, read: Any) -> list[Any]:
        """``read(item, item_path)`` of every item; all items' faults are recorded."""
        out, bad = [], False
        for i, item in enumerate(items):
            try:
                out.append(read(item, f"{path}[{i}]"))
            except _Bad:
                bad = True
        if bad:
            raise _Bad()
        return out

    def section(self, value: object, path: str, read: Any) -> tuple[Any, ...]:
        items = self.list(value, path)
        if len(items) > _LIMITS[path]:
            raise self.fail(
                path, f"{len(items)} {path}; a layout has at most {_LIMITS[path]} {path}"
            )
        return tuple(self.each(items, path, read))

    def room(self, value: object, p: str) -> Room:
        f = self.fields(value, p, ("id", "class", "rect"))
        return Room(
            *self.all(
                lambda: self.string(f["id"], f"{p}.id"),
                lambda: self.string(f["class"], f"{p}.class"),
                lambda: Rect(*self.numbers(f["rect"], f"{p}.rect", 4)),
            )
        )

    def door(self, value: object, p: str) -> Door:
        f = self.fields(value, p, ("id", "rooms", "position", "width"))

        def pair() -> tuple[str, str]:
            items = self.list(f["rooms"], f"{p}.rooms")
            if len(items) != 2:
                raise self.fail(f"{p}.rooms", f"expected 2 room ids, got {len(items)}")
            return tuple(self.each(items, f"{p}.rooms", self.string))  # type: ignore[return-value]

        return Door(
            *self.all(
                lambda: self.string(f["id"], f"{p}.id"),
                pair,
                lambda: self.numbers(f["position"], f"{p}.position", 2),
                lambda: self.number(f["width"], f"{p}.width"),
            )
        )

    def obj(self, value: object, p: str) -> HouseObject:
        f = self.fields(value, p, ("id", "class", "room", "pose", "footprint"))
        return HouseObject(
            *self.all(
                lambda: self.string(f["id"], f"{p}.id"),
                lambda: self.string(f["class"], f"{p}.class"),
                lambda: self.string(f["room"], f"{p}.room"),
                lambda: self.numbers(f["pose"], f"{p}.pose", 3),
                lambda: self.numbers(f["footprint"], f"{p}.footprint", 2),
            )
        )

    def start(self, value: object, p: str) -> Start:
        f = self.fields(value, p, ("room", "pose"))
        return Start(
            *self.all(
                lambda: self.string(f["room"], f"{p}.room"),
                lambda: self.numbers(f["pose"], f"{p}.pose", 3),
            )
        )

    def layout(self, data: object) -> HouseLayout:
        top = self.fields(data, "$", ("name", "target", "start", "rooms", "doors", "objects"))
        name, target, start, rooms, doors, objects = self.all(
            lambda: self.string(top["name"], "name"),
            lambda: self.string(top["target"], "target"),
            lambda: self.start(top["start"], "start"),
            lambda: self.section(top["rooms"], "rooms", self.room),
            lambda: self.section(top["doors"], "doors", self.door),
            lambda: self.section(top["objects"], "objects", self.obj),
        )
        if self.faults:  # unknown fields only
            raise _Bad()
        return HouseLayout(name, rooms, doors, objects, start, target)

    @staticmethod
    def all(*reads: Any) -> list[Any]:
        """Run every read, so each one's faults are recorded, then fail if any did."""
        out, bad = [], False
        for read in reads:
            try:
                out.append(read())
            except _Bad:
                bad = True
        if bad:
            raise _Bad()
        return out


def layout_from_json(data: object) -> HouseLayout:
    """The layout a decoded JSON value describes, without validating its rules.

    Raises:
        LayoutError: listing every structural fault (missing, unknown or ill-typed
            fields) with its JSON path.
    """
    reader = _Reader()
    try:
        return reader.layout(data)
    except _Bad:
        raise LayoutError.of(reader.faults) from None


def read_layout(
    source: str | os.PathLike[str] | Mapping[str, Any], kb: ConceptSource | None = None
) -> HouseLayout:
    """Parse and validate a layout from a JSON file path or an already-loaded dict.

    Raises:
        LayoutError: every fault found, each starting with its JSON path (after the
            file's path when ``source`` is a file).
    """
    if isinstance(source, Mapping):
        return validate_layout(layout_from_json(source), kb)
    path = Path(source)
    data = read_json(path, LayoutError)
    try:
        return validate_layout(layout_from_json(data), kb)
    except LayoutError as exc:
        raise LayoutError.of([f"{path}: {fault}" for fault in exc.faults]) from None


def layout_to_json(layout: HouseLayout) -> dict[str, Any]:
    """The JSON form (plain dicts, lists, strings and floats); see the module doc."""
    return {
        "name": layout.name,
        "target": layout.target,
        "start": {"room": layout.start.room, "pose": [float(v) for v in layout.start.pose]},
        "rooms": [
            {
                "id": r.id,
                "class": r.room_class,
                "rect": [r.rect.x0, r.rect.y0, r.rect.x1, r.rect.y1],
            }
            for r in layout.rooms
        ],
        "doors": [
            {
                "id": d.id,
                "rooms": list(d.rooms),
                "position": [float(v) for v in d.position],
                "width": float(d.width),
            }
            for d in layout.doors
        ],
        "objects": [
            {
                "id": o.id,
                "class": o.object_class,
                "room": o.room,
                "pose": [float(v) for v in o.pose],
                "footprint": [float(v) for v in o.footprint],
            }
            for o in layout.objects
        ],
    }


def layout_to_text(layout: HouseLayout) -> str:
    """The JSON form as text, one room, door or object a line."""
    data = layout_to_json(layout)
    lines = ["{"]
    items = list(data.items())
    for i, (key, value) in enumerate(items):
        comma = "," if i < len(items) - 1 else ""
        if isinstance(value, list) and value:
            lines.append(f"  {json.dumps(key)}: [")
            for j, element in enumerate(value):
                lines.append("    " + json.dumps(element) + ("," if j < len(value) - 1 else ""))
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def save_layout(layout: HouseLayout, path: str | os.PathLike[str]) -> Path:
    """Write the JSON text to ``path`` atomically (a temporary file, then a rename).

    Raises:
        OSError: the folder is missing or unwritable, or ``path`` exists and is not a
            regular file (a rename would replace a device such as ``/dev/null``).
    """
    if Path(path).exists() and not Path(path).is_file():
        raise FileExistsError(f"{path}: exists and is not a regular file")
    return atomic_write_text(path, layout_to_text(layout))


def _type_name(value: object) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), "null" if value is None else f"a {type(value).__name__}"
    )


_FIELD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _join(path: str, key: str) -> str:
    """``path.key``, or ``path["key"]`` for a key that is not a plain name."""
    if not _FIELD.fullmatch(key):
        return f"{path}[{json.dumps(key)}]"
    return key if path == "$" else f"{path}.{key}"
