"""House layouts: frozen values of rooms, doors, objects, start and target.

Geometry is in metres in a right-handed frame (x to the right, y up); angles are in
radians, counter-clockwise from +x. Rooms are axis-aligned rectangles that may share
walls; a door sits on a wall two rooms share.

JSON form (``HouseLayout.to_json`` / ``from_json``)::

    {"name": "paper", "target": "Kitchen",
     "start": {"room": "living", "pose": [x, y, theta]},
     "rooms": [{"id": "living", "class": "LivingRoom", "rect": [x0, y0, x1, y1]}, ...],
     "doors": [{"id": "d1", "rooms": ["living", "kitchen"], "position": [x, y],
                "width": 0.9}, ...],
     "objects": [{"id": "sofa1", "class": "Sofa", "room": "living",
                  "pose": [x, y, theta], "footprint": [width, depth]}, ...]}
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Door", "HouseLayout", "HouseObject", "Rect", "Room", "Start"]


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
            self.x0 + margin <= x <= self.x1 - margin
            and self.y0 + margin <= y <= self.y1 - margin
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


@dataclass(frozen=True, slots=True)
class Start:
    """Where the robot starts: a room id and a pose ``(x, y, theta)``."""

    room: str
    pose: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class HouseLayout:
    """A whole house: rooms, doors, objects, the robot's start and the target class."""

    name: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    objects: tuple[HouseObject, ...]
    start: Start
    target: str
