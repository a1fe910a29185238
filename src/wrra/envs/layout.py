"""House layouts: frozen values of rooms, doors, objects, start and target.

Geometry is in metres in a right-handed frame (x to the right, y up); angles are in
radians, counter-clockwise from +x. Rooms are axis-aligned rectangles that may share
walls; a door sits on a wall two rooms share.

Walls are :data:`WALL_THICKNESS` thick and centred on the room rectangles' edges, so two
rooms that share a wall have exactly equal edge coordinates; door gaps are cut out of
the shared wall. An object's footprint is a rectangle ``(width, depth)`` centred at
``pose[:2]``: ``width`` runs along the object's heading ``pose[2]``, ``depth`` across it.

JSON form (``HouseLayout.to_json`` / ``from_json``)::

    {"name": "paper", "target": "Kitchen",
     "start": {"room": "living", "pose": [x, y, theta]},
     "rooms": [{"id": "living", "class": "LivingRoom", "rect": [x0, y0, x1, y1]}, ...],
     "doors": [{"id": "d1", "rooms": ["living", "kitchen"], "position": [x, y],
                "width": 0.9}, ...],
     "objects": [{"id": "sofa1", "class": "Sofa", "room": "living",
                  "pose": [x, y, theta], "footprint": [width, depth]}, ...]}

Every fault found by :meth:`HouseLayout.validate` raises :class:`~wrra.errors.LayoutError`
whose message starts with the JSON path of the fault, e.g. ``doors[2].rooms[1]: no
room 'r9'``.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from wrra.errors import LayoutError, UnknownConceptError, WrraError

__all__ = [
    "DOOR_CLEARANCE",
    "DOOR_FRONT_DISTANCE",
    "DOOR_WALL_MARGIN",
    "MIN_DOOR_WIDTH",
    "MIN_ROOM_SIDE",
    "PASS_DISTANCE",
    "ROBOT_RADIUS",
    "WALL_THICKNESS",
    "ConceptSource",
    "Door",
    "HouseLayout",
    "HouseObject",
    "LayoutLookupError",
    "Rect",
    "Room",
    "Start",
    "default_kb",
    "point_polygon_distance",
    "polygons_overlap",
    "shared_wall",
]

#: Walls are this thick (metres), centred on the room rectangles' edges.
WALL_THICKNESS = 0.10
#: Wall left standing on each side of a door gap, within the shared wall (metres).
DOOR_WALL_MARGIN = 0.15
#: No object footprint may come closer than this to a door's centre (metres): the
#: robot stops 0.7 m in front of a door and must be able to turn there.
DOOR_CLEARANCE = 1.2
#: The robot is a disc of this radius (metres); its start pose must fit.
ROBOT_RADIUS = 0.25
#: A door's front point lies this far from its centre along the normal (metres).
DOOR_FRONT_DISTANCE = 0.7
#: Passing a door ends this far inside the next room along the normal (metres).
PASS_DISTANCE = 0.9
#: The smallest room side (metres): a room must hold the robot and its walls.
MIN_ROOM_SIDE = 1.0
#: The narrowest door gap (metres) that the 0.5 m robot can pass.
MIN_DOOR_WIDTH = 0.6

_EPS = 1e-9

Point = tuple[float, float]
Segment = tuple[Point, Point]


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
        """The footprint's corners, counter-clockwise."""
        x, y, theta = self.pose
        hw, hd = self.footprint[0] / 2.0, self.footprint[1] / 2.0
        c, s = math.cos(theta), math.sin(theta)
        local = ((-hw, -hd), (hw, -hd), (hw, hd), (-hw, hd))
        return tuple((x + c * u - s * v, y + s * u + c * v) for u, v in local)  # type: ignore[return-value]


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

    # -- JSON ------------------------------------------------------------------

    @classmethod
    def from_json(
        cls, source: str | os.PathLike[str] | Mapping[str, Any], kb: ConceptSource | None = None
    ) -> HouseLayout:
        """Parse and validate a layout from a JSON file path or an already-loaded dict.

        Args:
            source: a path to a ``.json`` file, or the decoded JSON object.
            kb: the knowledge base that must know every room and object class;
                ``None`` loads :class:`wrra.kb.OmicsKB`.

        Raises:
            LayoutError: the file is unreadable or not JSON, or a field is missing,
                ill-typed or breaks a rule; the message starts with the JSON path.
        """
        if isinstance(source, Mapping):
            layout = _parse(source)
            layout.validate(kb)
            return layout
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise LayoutError(f"{path}: cannot read layout file: {exc.strerror or exc}") from exc
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise LayoutError(
                f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}): {exc.msg}"
            ) from exc
        try:
            layout = _parse(data)
            layout.validate(kb)
        except LayoutError as exc:
            raise LayoutError(f"{exc} (in {path})") from exc
        return layout

    def to_json(self) -> dict[str, Any]:
        """The JSON form (plain dicts, lists, strings and floats); see the module doc."""
        return {
            "name": self.name,
            "target": self.target,
            "start": {"room": self.start.room, "pose": [float(v) for v in self.start.pose]},
            "rooms": [
                {
                    "id": r.id,
                    "class": r.room_class,
                    "rect": [r.rect.x0, r.rect.y0, r.rect.x1, r.rect.y1],
                }
                for r in self.rooms
            ],
            "doors": [
                {
                    "id": d.id,
                    "rooms": list(d.rooms),
                    "position": [float(v) for v in d.position],
                    "width": float(d.width),
                }
                for d in self.doors
            ],
            "objects": [
                {
                    "id": o.id,
                    "class": o.object_class,
                    "room": o.room,
                    "pose": [float(v) for v in o.pose],
                    "footprint": [float(v) for v in o.footprint],
                }
                for o in self.objects
            ],
        }

    def to_json_text(self) -> str:
        """The JSON form as text, one room, door or object a line."""
        return _dumps(self.to_json())

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the JSON form to ``path`` atomically (a temporary file, then rename)."""
        path = Path(path)
        text = self.to_json_text()
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    # -- validation ------------------------------------------------------------

    def validate(self, kb: ConceptSource | None = None) -> HouseLayout:
        """Check every rule of a house layout; return ``self`` when all hold.

        Rules: unique ids; known room and object classes (subclasses accepted through
        the KB's class-hierarchy backoff); rooms of at least :data:`MIN_ROOM_SIDE`
        that do not overlap; each door joins two different rooms on the wall they
        share, at least :data:`MIN_DOOR_WIDTH` wide, leaving :data:`DOOR_WALL_MARGIN`
        of wall each side, and no two doors join the same pair of rooms; each object
        lies inside its room clear of the walls, overlaps no other object and stays
        :data:`DOOR_CLEARANCE` from every door centre; a room of the target class
        exists; the start room is not of the target class and the start pose fits the
        robot in its room outside every object; every room is reachable from the
        start through doors.

        Raises:
            LayoutError: at the first fault, naming its JSON path.
        """
        _validate(self, default_kb() if kb is None else kb)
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

    def door_normal(self, door_id: str, room_id: str) -> tuple[float, float]:
        """The unit normal of the door's wall pointing into ``room_id``."""
        a, b = self._door_rooms(door_id, room_id)
        wall = shared_wall(self.room(a).rect, self.room(b).rect)
        if wall is None:
            raise LayoutError(f"door {door_id!r}: rooms {a!r} and {b!r} share no wall")
        axis, coord, _, _ = wall
        cx, cy = self.room(a).rect.center
        if axis == "x":
            return (1.0, 0.0) if cx > coord else (-1.0, 0.0)
        return (0.0, 1.0) if cy > coord else (0.0, -1.0)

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
        wall = shared_wall(self.room(d.rooms[0]).rect, self.room(d.rooms[1]).rect)
        if wall is None:
            raise LayoutError(
                f"door {door_id!r}: rooms {d.rooms[0]!r} and {d.rooms[1]!r} share no wall"
            )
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
            for lo, hi in _subtract(_union(lines[key]), sorted(gaps.get(key, []))):
                out.append(((c, lo), (c, hi)) if axis == "x" else ((lo, c), (hi, c)))
        return tuple(sorted(out))

    def _door_rooms(self, door_id: str, room_id: str) -> tuple[str, str]:
        d = self.door(door_id)
        if d.rooms[0] == room_id:
            return d.rooms[0], d.rooms[1]
        if d.rooms[1] == room_id:
            return d.rooms[1], d.rooms[0]
        raise LayoutLookupError(f"door {door_id!r} does not open into room {room_id!r}")


# -- parsing -------------------------------------------------------------------


def _fail(path: str, message: str) -> LayoutError:
    return LayoutError(f"{path}: {message}")


def _type_name(value: object) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), "null" if value is None else f"a {type(value).__name__}"
    )


def _fields(value: object, path: str, required: Sequence[str]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _fail(path, f"expected an object, got {_type_name(value)}")
    for key in value:
        if key not in required:
            raise _fail(_join(path, str(key)), f"unknown field (expected {', '.join(required)})")
    for key in required:
        if key not in value:
            raise _fail(_join(path, key), "missing field")
    return value


def _join(path: str, key: str) -> str:
    return key if path == "$" else f"{path}.{key}"


def _string(value: object, path: str) -> str:
    if not isinstance(value, str):
        raise _fail(path, f"expected a string, got {_type_name(value)}")
    if not value.strip():
        raise _fail(path, "must not be empty")
    return value


def _number(value: object, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(path, f"expected a number, got {_type_name(value)}")
    if not math.isfinite(value):
        raise _fail(path, f"must be finite, got {value}")
    return float(value)


def _list(value: object, path: str) -> list[Any]:
    if not isinstance(value, list):
        raise _fail(path, f"expected a list, got {_type_name(value)}")
    return value


def _numbers(value: object, path: str, n: int) -> tuple[float, ...]:
    items = _list(value, path)
    if len(items) != n:
        raise _fail(path, f"expected {n} numbers, got {len(items)}")
    return tuple(_number(v, f"{path}[{i}]") for i, v in enumerate(items))


def _parse(data: object) -> HouseLayout:
    top = _fields(data, "$", ("name", "target", "start", "rooms", "doors", "objects"))
    start = _fields(top["start"], "start", ("room", "pose"))
    rooms = []
    for i, item in enumerate(_list(top["rooms"], "rooms")):
        p = f"rooms[{i}]"
        f = _fields(item, p, ("id", "class", "rect"))
        rooms.append(
            Room(
                id=_string(f["id"], f"{p}.id"),
                room_class=_string(f["class"], f"{p}.class"),
                rect=Rect(*_numbers(f["rect"], f"{p}.rect", 4)),
            )
        )
    doors = []
    for i, item in enumerate(_list(top["doors"], "doors")):
        p = f"doors[{i}]"
        f = _fields(item, p, ("id", "rooms", "position", "width"))
        pair = _list(f["rooms"], f"{p}.rooms")
        if len(pair) != 2:
            raise _fail(f"{p}.rooms", f"expected 2 room ids, got {len(pair)}")
        doors.append(
            Door(
                id=_string(f["id"], f"{p}.id"),
                rooms=(_string(pair[0], f"{p}.rooms[0]"), _string(pair[1], f"{p}.rooms[1]")),
                position=_numbers(f["position"], f"{p}.position", 2),  # type: ignore[arg-type]
                width=_number(f["width"], f"{p}.width"),
            )
        )
    objects = []
    for i, item in enumerate(_list(top["objects"], "objects")):
        p = f"objects[{i}]"
        f = _fields(item, p, ("id", "class", "room", "pose", "footprint"))
        objects.append(
            HouseObject(
                id=_string(f["id"], f"{p}.id"),
                object_class=_string(f["class"], f"{p}.class"),
                room=_string(f["room"], f"{p}.room"),
                pose=_numbers(f["pose"], f"{p}.pose", 3),  # type: ignore[arg-type]
                footprint=_numbers(f["footprint"], f"{p}.footprint", 2),  # type: ignore[arg-type]
            )
        )
    return HouseLayout(
        name=_string(top["name"], "name"),
        rooms=tuple(rooms),
        doors=tuple(doors),
        objects=tuple(objects),
        start=Start(
            room=_string(start["room"], "start.room"),
            pose=_numbers(start["pose"], "start.pose", 3),  # type: ignore[arg-type]
        ),
        target=_string(top["target"], "target"),
    )


def _dumps(data: Mapping[str, Any]) -> str:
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


# -- geometry ------------------------------------------------------------------


def shared_wall(a: Rect, b: Rect) -> tuple[str, float, float, float] | None:
    """The wall two rectangles share: ``(axis, coordinate, lo, hi)`` or ``None``.

    ``axis == "x"`` is the vertical line ``x = coordinate`` spanning ``y`` in
    ``[lo, hi]``; ``"y"`` the horizontal one.
    """
    for ca, cb in ((a.x1, b.x0), (a.x0, b.x1)):
        if abs(ca - cb) <= _EPS:
            lo, hi = max(a.y0, b.y0), min(a.y1, b.y1)
            if hi - lo > _EPS:
                return ("x", ca, lo, hi)
    for ca, cb in ((a.y1, b.y0), (a.y0, b.y1)):
        if abs(ca - cb) <= _EPS:
            lo, hi = max(a.x0, b.x0), min(a.x1, b.x1)
            if hi - lo > _EPS:
                return ("y", ca, lo, hi)
    return None


def _union(intervals: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1] + _EPS:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _subtract(
    intervals: list[tuple[float, float]], holes: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    out = []
    for lo, hi in intervals:
        cur = lo
        for hlo, hhi in holes:
            if hhi <= cur or hlo >= hi:
                continue
            if hlo > cur + _EPS:
                out.append((cur, hlo))
            cur = max(cur, hhi)
        if hi > cur + _EPS:
            out.append((cur, hi))
    return out


def polygons_overlap(p: Sequence[Point], q: Sequence[Point]) -> bool:
    """Separating-axis test for convex polygons; touching edges do not overlap."""
    for poly in (p, q):
        n = len(poly)
        for i in range(n):
            (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
            ax, ay = y0 - y1, x1 - x0
            pa = [ax * x + ay * y for x, y in p]
            qa = [ax * x + ay * y for x, y in q]
            if max(pa) <= min(qa) + _EPS or max(qa) <= min(pa) + _EPS:
                return False
    return True


def _point_segment_distance(px: float, py: float, a: Point, b: Point) -> float:
    (ax, ay), (bx, by) = a, b
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / length2))
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


def _point_in_polygon(px: float, py: float, poly: Sequence[Point]) -> bool:
    """Convex polygon, counter-clockwise corners; the boundary counts as inside."""
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        if (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0) < -_EPS:
            return False
    return True


def point_polygon_distance(px: float, py: float, poly: Sequence[Point]) -> float:
    """Distance from a point to a convex polygon (0 inside it)."""
    if _point_in_polygon(px, py, poly):
        return 0.0
    n = len(poly)
    return min(_point_segment_distance(px, py, poly[i], poly[(i + 1) % n]) for i in range(n))


# -- validation ------------------------------------------------------------------


def default_kb() -> ConceptSource:
    """The shipped knowledge base, :meth:`wrra.kb.OmicsKB.load` (cached there)."""
    from wrra.kb import OmicsKB  # the KB is loaded (and cached) only when needed

    return OmicsKB.load()


def _close(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def _check_room_class(kb: ConceptSource, cls: str, path: str) -> None:
    if cls in kb.rooms:
        return
    try:
        # The KB answers with the class it backs off to (a str or a record with .used).
        resolved = kb.resolve(cls)
        resolved = getattr(resolved, "used", resolved)
    except UnknownConceptError:
        resolved = None
    if resolved not in kb.rooms:
        raise _fail(path, f"unknown room class {cls!r}{_close(cls, kb.rooms)}")


def _check_object_class(kb: ConceptSource, cls: str, path: str) -> None:
    if cls in kb.objects:
        return
    try:
        kb.resolve(cls)
    except UnknownConceptError as exc:
        raise _fail(path, f"unknown object class {cls!r}: {exc}") from exc


def _unique(ids: Sequence[str], kind: str, section: str) -> None:
    seen: dict[str, int] = {}
    for i, ident in enumerate(ids):
        if ident in seen:
            raise _fail(
                f"{section}[{i}].id",
                f"duplicate {kind} id {ident!r} (also {section}[{seen[ident]}])",
            )
        seen[ident] = i


def _fmt(*values: float) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _validate(layout: HouseLayout, kb: ConceptSource) -> None:
    if not layout.rooms:
        raise _fail("rooms", "a house needs at least one room")
    _unique([r.id for r in layout.rooms], "room", "rooms")
    _unique([d.id for d in layout.doors], "door", "doors")
    _unique([o.id for o in layout.objects], "object", "objects")
    index = {r.id: i for i, r in enumerate(layout.rooms)}

    for i, r in enumerate(layout.rooms):
        _check_room_class(kb, r.room_class, f"rooms[{i}].class")
        q = r.rect
        if q.width < MIN_ROOM_SIDE - _EPS or q.height < MIN_ROOM_SIDE - _EPS:
            raise _fail(
                f"rooms[{i}].rect",
                f"room {r.id!r} is {q.width:g} m x {q.height:g} m; each side must be at "
                f"least {MIN_ROOM_SIDE:g} m (and x1 > x0, y1 > y0)",
            )
    for j, b in enumerate(layout.rooms):
        for i in range(j):
            a, qa, qb = layout.rooms[i], layout.rooms[i].rect, b.rect
            if (
                min(qa.x1, qb.x1) - max(qa.x0, qb.x0) > _EPS
                and min(qa.y1, qb.y1) - max(qa.y0, qb.y0) > _EPS
            ):
                raise _fail(
                    f"rooms[{j}].rect", f"room {b.id!r} overlaps room {a.id!r} (rooms[{i}])"
                )

    pairs: dict[frozenset[str], str] = {}
    for i, d in enumerate(layout.doors):
        p = f"doors[{i}]"
        for k, rid in enumerate(d.rooms):
            if rid not in index:
                raise _fail(f"{p}.rooms[{k}]", f"no room {rid!r}")
        if d.rooms[0] == d.rooms[1]:
            raise _fail(f"{p}.rooms", f"a door joins two different rooms, got {d.rooms[0]!r} twice")
        pair = frozenset(d.rooms)
        if pair in pairs:
            raise _fail(
                f"{p}.rooms",
                f"rooms {d.rooms[0]!r} and {d.rooms[1]!r} are already joined by door "
                f"{pairs[pair]!r}",
            )
        pairs[pair] = d.id
        if d.width < MIN_DOOR_WIDTH - _EPS:
            raise _fail(
                f"{p}.width",
                f"door {d.id!r} is {d.width:g} m wide; the robot needs at least "
                f"{MIN_DOOR_WIDTH:g} m",
            )
        wall = shared_wall(
            layout.rooms[index[d.rooms[0]]].rect, layout.rooms[index[d.rooms[1]]].rect
        )
        if wall is None:
            raise _fail(f"{p}.rooms", f"rooms {d.rooms[0]!r} and {d.rooms[1]!r} share no wall")
        axis, c, lo, hi = wall
        along, across = (
            (d.position[1], d.position[0]) if axis == "x" else (d.position[0], d.position[1])
        )
        where = f"{'x' if axis == 'x' else 'y'} = {c:g} from {lo:g} to {hi:g}"
        if abs(across - c) > 1e-6 or not lo - _EPS <= along <= hi + _EPS:
            raise _fail(
                f"{p}.position",
                f"{_fmt(*d.position)} is not on the wall that {d.rooms[0]!r} and "
                f"{d.rooms[1]!r} share ({where})",
            )
        half = d.width / 2.0 + DOOR_WALL_MARGIN
        if along - half < lo - 1e-6 or along + half > hi + 1e-6:
            raise _fail(
                f"{p}.width",
                f"door {d.id!r} ({d.width:g} m at {_fmt(*d.position)}) does not fit the "
                f"shared wall ({where}) with {DOOR_WALL_MARGIN:g} m of wall each side",
            )

    polys = [o.corners() for o in layout.objects]
    inner_margin = WALL_THICKNESS / 2.0
    for i, o in enumerate(layout.objects):
        p = f"objects[{i}]"
        _check_object_class(kb, o.object_class, f"{p}.class")
        if o.room not in index:
            raise _fail(f"{p}.room", f"no room {o.room!r}")
        if o.footprint[0] <= 0.0 or o.footprint[1] <= 0.0:
            raise _fail(f"{p}.footprint", f"must be positive, got {_fmt(*o.footprint)}")
        q = layout.rooms[index[o.room]].rect
        if not q.contains(o.pose[0], o.pose[1]):
            raise _fail(
                f"{p}.pose",
                f"object {o.id!r} at {_fmt(*o.pose[:2])} is outside its room {o.room!r}",
            )
        if not all(q.contains(x, y, inner_margin - 1e-6) for x, y in polys[i]):
            raise _fail(
                f"{p}.pose",
                f"object {o.id!r} overlaps a wall of room {o.room!r} "
                f"(walls are {WALL_THICKNESS:g} m thick)",
            )
        for k in range(i):
            if layout.objects[k].room == o.room and polygons_overlap(polys[i], polys[k]):
                raise _fail(
                    p, f"object {o.id!r} overlaps object {layout.objects[k].id!r} (objects[{k}])"
                )
        for d in layout.doors:
            if (
                o.room in d.rooms
                and point_polygon_distance(*d.position, polys[i]) < DOOR_CLEARANCE - 1e-6
            ):
                raise _fail(
                    f"{p}.pose",
                    f"object {o.id!r} is within {DOOR_CLEARANCE:g} m of the centre of door "
                    f"{d.id!r} (keep door fronts clear)",
                )

    _check_room_class(kb, layout.target, "target")
    if not layout.rooms_of_class(layout.target):
        raise _fail("target", f"no room of class {layout.target!r}")
    s = layout.start
    if s.room not in index:
        raise _fail("start.room", f"no room {s.room!r}")
    start_room = layout.rooms[index[s.room]]
    if start_room.room_class == layout.target:
        raise _fail(
            "start.room", f"the start room {s.room!r} is of the target class {layout.target!r}"
        )
    x, y = s.pose[0], s.pose[1]
    if not start_room.rect.contains(x, y):
        raise _fail("start.pose", f"{_fmt(x, y)} is outside the start room {s.room!r}")
    if not start_room.rect.contains(x, y, inner_margin + ROBOT_RADIUS - 1e-6):
        raise _fail(
            "start.pose",
            f"{_fmt(x, y)} is too close to a wall of room {s.room!r} for the robot "
            f"(radius {ROBOT_RADIUS:g} m)",
        )
    for i, o in enumerate(layout.objects):
        if o.room == s.room and point_polygon_distance(x, y, polys[i]) < ROBOT_RADIUS - 1e-6:
            raise _fail(
                "start.pose", f"the robot at {_fmt(x, y)} overlaps object {o.id!r} (objects[{i}])"
            )

    reached = {s.room}
    frontier = [s.room]
    while frontier:
        here = frontier.pop()
        for d in layout.doors:
            if here in d.rooms:
                there = d.rooms[1] if d.rooms[0] == here else d.rooms[0]
                if there not in reached:
                    reached.add(there)
                    frontier.append(there)
    for i, r in enumerate(layout.rooms):
        if r.id not in reached:
            raise _fail(
                f"rooms[{i}]",
                f"room {r.id!r} is not reachable from the start room {s.room!r} through doors",
            )
