"""The frozen values of a house layout: rooms, doors, objects, start and target.

Geometry is in metres in a right-handed frame (x to the right, y up); angles are in
radians, counter-clockwise from +x. Rooms are axis-aligned rectangles that may share
walls; a door sits on a wall two rooms share.

Walls are :data:`~wrra.envs.dimensions.WALL_THICKNESS` thick and centred on the room
rectangles' edges, so two rooms that share a wall have exactly equal edge coordinates;
door gaps are cut out of the shared wall. An object's footprint is a rectangle
``(width, depth)`` centred at ``pose[:2]``: ``width`` runs along the object's heading
``pose[2]``, ``depth`` across it.

Reading and writing JSON is :mod:`wrra.envs.layout_json`, the rules of a valid house
:mod:`wrra.envs.layout_validation`; the methods here that do either delegate there.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from wrra.envs.dimensions import DOOR_FRONT_DISTANCE
from wrra.envs.planar import (
    Point,
    Segment,
    door_normal,
    footprint_corners,
    interval_union,
    intervals_minus,
    shared_wall,
)
from wrra.errors import LayoutError, WrraError

__all__ = [
    "ConceptSource",
    "Door",
    "HouseLayout",
    "HouseObject",
    "LayoutLookupError",
    "Rect",
    "Room",
    "Start",
]


class LayoutLookupError(WrraError, KeyError):
    """A room or door id that the layout does not have."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ConceptSource(Protocol):
    """What validation needs of a knowledge base (``wrra.kb.OmicsKB`` has it)."""

    @property
    def rooms(self) -> tuple[str, ...]: ...

    @property
    def objects(self) -> tuple[str, ...]: ...

    def resolve(self, obj: str) -> object: ...

    def room_posterior(self, objects: Sequence[str], prior: str = "uniform") -> Mapping[str, float]:
        """``P(room | objects)`` for every room class (a room is recognised by it)."""
        ...


@dataclass(frozen=True, slots=True)
class Rect:
    """An axis-aligned rectangle ``[x0, x1] × [y0, y1]`` in metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0

    @property
    def center(self) -> tuple[float, float]:
        return ((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """True when ``(x, y)`` lies inside, at least ``margin`` from every edge."""
        return (
            self.x0 + margin <= x <= self.x1 - margin and self.y0 + margin <= y <= self.y1 - margin
        )


@dataclass(frozen=True, slots=True)
class Room:
    """A room: its id, its room class (a KB room, e.g. ``"Kitchen"``) and extent."""

    id: str
    room_class: str
    rect: Rect


@dataclass(frozen=True, slots=True)
class Door:
    """A door gap of ``width`` metres centred at ``position`` on the wall that the two
    ``rooms`` share."""

    id: str
    rooms: tuple[str, str]
    position: tuple[float, float]
    width: float


@dataclass(frozen=True, slots=True)
class HouseObject:
    """A piece of furniture: a rectangle ``footprint = (width, depth)`` centred at
    ``pose[:2]`` and turned by ``pose[2]``."""

    id: str
    object_class: str
    room: str
    pose: tuple[float, float, float]
    footprint: tuple[float, float]

    def corners(self) -> tuple[Point, Point, Point, Point]:
        """The footprint's corners, counter-clockwise (see ``planar.footprint_corners``)."""
        return footprint_corners(self.pose, self.footprint)


@dataclass(frozen=True, slots=True)
class Start:
    """Where the robot starts: a room id and a pose ``(x, y, theta)``."""

    room: str
    pose: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class HouseLayout:
    """A whole house: rooms, doors, objects, the robot's start and the target class.

    Build one with :meth:`from_json` (which validates) or directly and call
    :meth:`validate`. The lookups (:meth:`room`, :meth:`door`, :meth:`room_at`, ...)
    assume a valid layout.
    """

    name: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    objects: tuple[HouseObject, ...]
    start: Start
    target: str

    # -- JSON and validation (in their own modules) ------------------------------
    # Those modules build and read these types, so they are imported when called.

    @classmethod
    def from_json(
        cls, source: str | os.PathLike[str] | Any, kb: ConceptSource | None = None
    ) -> HouseLayout:
        """Parse and validate a layout from a JSON file path or an already-loaded dict.

        Args:
            source: a path to a ``.json`` file, or the decoded JSON object.
            kb: the knowledge base that must know every room and object class;
                ``None`` loads :class:`wrra.kb.OmicsKB`.

        Raises:
            LayoutError: the file is unreadable or not strict JSON, or fields are
                missing, ill-typed or break rules; ``faults`` lists each with its JSON
                path (after the file's path when read from a file).
        """
        from wrra.envs.layout_json import read_layout

        return read_layout(source, kb)

    def to_json(self) -> dict[str, Any]:
        """The JSON form (plain dicts, lists, strings and floats), as ``layout_json`` has it."""
        from wrra.envs.layout_json import layout_to_json

        return layout_to_json(self)

    def to_json_text(self) -> str:
        """The JSON form as text, one room, door or object a line."""
        from wrra.envs.layout_json import layout_to_text

        return layout_to_text(self)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the JSON form to ``path`` atomically (a temporary file, then rename)."""
        from wrra.envs.layout_json import save_layout

        return save_layout(self, path)

    def validate(self, kb: ConceptSource | None = None) -> HouseLayout:
        """Check every rule of :mod:`~wrra.envs.layout_validation`; return ``self``.

        Raises:
            LayoutError: listing every fault found, each naming its JSON path.
        """
        from wrra.envs.layout_validation import validate_layout

        validate_layout(self, kb)
        return self

    # -- lookups ---------------------------------------------------------------

    def room(self, room_id: str) -> Room:
        """The room with this id."""
        for r in self.rooms:
            if r.id == room_id:
                return r
        raise LayoutLookupError(f"layout {self.name!r} has no room {room_id!r}")

    def door(self, door_id: str) -> Door:
        """The door with this id."""
        for d in self.doors:
            if d.id == door_id:
                return d
        raise LayoutLookupError(f"layout {self.name!r} has no door {door_id!r}")

    def object(self, object_id: str) -> HouseObject:
        """The object with this id."""
        for o in self.objects:
            if o.id == object_id:
                return o
        raise LayoutLookupError(f"layout {self.name!r} has no object {object_id!r}")

    def rooms_of_class(self, room_class: str) -> tuple[Room, ...]:
        """The rooms of this class, in layout order."""
        return tuple(r for r in self.rooms if r.room_class == room_class)

    def doors_of(self, room_id: str) -> tuple[Door, ...]:
        """The doors of this room, in layout order."""
        self.room(room_id)
        return tuple(d for d in self.doors if room_id in d.rooms)

    def objects_in(self, room_id: str) -> tuple[HouseObject, ...]:
        """The objects of this room, in layout order."""
        self.room(room_id)
        return tuple(o for o in self.objects if o.room == room_id)

    def other_room(self, door_id: str, room_id: str) -> str:
        """The id of the room on the other side of ``door_id`` from ``room_id``."""
        return self._door_rooms(door_id, room_id)[1]

    def room_at(self, x: float, y: float) -> Room | None:
        """The room whose rectangle holds ``(x, y)`` (the first one on a shared edge)."""
        for r in self.rooms:
            if r.rect.contains(x, y):
                return r
        return None

    def door_wall(self, door_id: str) -> tuple[str, float, float, float]:
        """The wall ``(axis, coordinate, lo, hi)`` the door's two rooms share."""
        d = self.door(door_id)
        a, b = d.rooms
        wall = shared_wall(self.room(a).rect, self.room(b).rect)
        if wall is None:
            raise LayoutError(f"door {door_id!r}: rooms {a!r} and {b!r} share no wall")
        return wall

    def door_normal(self, door_id: str, room_id: str) -> tuple[float, float]:
        """The unit normal of the door's wall pointing into ``room_id``."""
        a, _ = self._door_rooms(door_id, room_id)
        return door_normal(self.room(a).rect, self.door_wall(door_id))

    def door_front(
        self, door_id: str, room_id: str, distance: float = DOOR_FRONT_DISTANCE
    ) -> tuple[float, float]:
        """The point ``distance`` metres from the door's centre into ``room_id``."""
        nx, ny = self.door_normal(door_id, room_id)
        px, py = self.door(door_id).position
        return (px + nx * distance, py + ny * distance)

    def door_segment(self, door_id: str) -> Segment:
        """The two end points of the door's gap on its wall."""
        d = self.door(door_id)
        wall = self.door_wall(door_id)
        (x, y), h = d.position, d.width / 2.0
        if wall[0] == "x":
            return ((x, y - h), (x, y + h))
        return ((x - h, y), (x + h, y))

    def wall_segments(self, gap_margin: float = 0.0) -> tuple[Segment, ...]:
        """The wall centre lines with the door gaps cut out, each wall once, sorted.

        A wall two rooms share appears once. Segments are ``((x0, y0), (x1, y1))`` with
        the smaller coordinate first. ``gap_margin`` widens each gap at both ends (the
        world cuts a wall's radius more, so that rounded wall ends leave the door's
        full width clear).
        """
        lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
        for r in self.rooms:
            q = r.rect
            lines.setdefault(("x", q.x0), []).append((q.y0, q.y1))
            lines.setdefault(("x", q.x1), []).append((q.y0, q.y1))
            lines.setdefault(("y", q.y0), []).append((q.x0, q.x1))
            lines.setdefault(("y", q.y1), []).append((q.x0, q.x1))
        gaps: dict[tuple[str, float], list[tuple[float, float]]] = {}
        for d in self.doors:
            (p, q) = self.door_segment(d.id)
            m = gap_margin
            if p[0] == q[0]:
                gaps.setdefault(("x", p[0]), []).append((p[1] - m, q[1] + m))
            else:
                gaps.setdefault(("y", p[1]), []).append((p[0] - m, q[0] + m))
        out: list[Segment] = []
        for key in sorted(lines):
            axis, c = key
            for lo, hi in intervals_minus(interval_union(lines[key]), sorted(gaps.get(key, []))):
                out.append(((c, lo), (c, hi)) if axis == "x" else ((lo, c), (hi, c)))
        return tuple(sorted(out))

    def _door_rooms(self, door_id: str, room_id: str) -> tuple[str, str]:
        d = self.door(door_id)
        if d.rooms[0] == room_id:
            return d.rooms[0], d.rooms[1]
        if d.rooms[1] == room_id:
            return d.rooms[1], d.rooms[0]
        raise LayoutLookupError(f"door {door_id!r} does not open into room {room_id!r}")
