"""Furniture for generated rooms: typical objects of the room's class along its walls.

:func:`furnish` places 1 to 4 objects clear of door fronts and of the room's centre;
:func:`furnish_to_the_limits` places up to six, as deep as a passage of
:data:`~wrra.envs.dimensions.MIN_DOOR_WIDTH` across the room allows and as close to the
doors as :data:`~wrra.envs.dimensions.DOOR_CLEARANCE` allows. Both give every room at
least one object, or retry the draw: a room is recognised only by its objects.
"""

from __future__ import annotations

import math

import numpy as np

from wrra.envs.dimensions import (
    DOOR_CLEARANCE,
    MIN_DOOR_WIDTH,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.floor_plans import RetryDraw
from wrra.envs.layout_types import ConceptSource, Door, HouseObject, Rect, Room
from wrra.envs.planar import point_polygon_distance, polygons_overlap

__all__ = ["DEFAULT_FOOTPRINT", "FOOTPRINTS", "furnish", "furnish_to_the_limits"]

# Keep a disc around each room's centre free: behaviors drive there to look around.
_CENTRE_CLEARANCE = 0.6
_GAP = 0.03  # between an object and its wall, and between objects
_CANDIDATES = 6  # typical objects considered per room, most probable first
# Width along the wall and depth into the room, metres; others get DEFAULT_FOOTPRINT.
FOOTPRINTS: dict[str, tuple[float, float]] = {
    "Armchair": (0.8, 0.8),
    "Bathtub": (1.7, 0.8),
    "Bed": (2.0, 1.0),
    "BedsideTable": (0.5, 0.4),
    "Bench": (1.2, 0.45),
    "Bookshelf": (1.0, 0.35),
    "Candle": (0.2, 0.2),
    "Chair": (0.45, 0.45),
    "ChinaCabinet": (1.2, 0.5),
    "CoatRack": (0.4, 0.4),
    "CoffeeTable": (1.0, 0.5),
    "Cupboard": (1.0, 0.5),
    "Desk": (1.2, 0.6),
    "DiningTable": (1.6, 0.9),
    "Dishwasher": (0.6, 0.6),
    "Dresser": (1.0, 0.5),
    "Fireplace": (1.5, 0.5),
    "Freezer": (0.7, 0.7),
    "Kettle": (0.3, 0.3),
    "Lamp": (0.4, 0.4),
    "Microwave": (0.5, 0.4),
    "Oven": (0.6, 0.6),
    "Painting": (0.8, 0.1),
    "Piano": (1.5, 0.6),
    "Pillow": (0.5, 0.4),
    "PottedPlant": (0.4, 0.4),
    "Refrigerator": (0.7, 0.7),
    "ShoeRack": (0.8, 0.35),
    "Shower": (0.9, 0.9),
    "Sideboard": (1.4, 0.45),
    "Sink": (0.6, 0.45),
    "Sofa": (2.0, 0.9),
    "Stove": (0.6, 0.6),
    "Table": (1.2, 0.8),
    "Telephone": (0.3, 0.3),
    "Television": (1.2, 0.4),
    "Toaster": (0.3, 0.3),
    "Toilet": (0.4, 0.7),
    "Toothbrush": (0.2, 0.2),
    "Towel": (0.5, 0.2),
    "TrashCan": (0.4, 0.4),
    "UmbrellaStand": (0.3, 0.3),
    "Vase": (0.3, 0.3),
    "Wardrobe": (1.2, 0.6),
    "WashingMachine": (0.6, 0.6),
}
DEFAULT_FOOTPRINT = (0.5, 0.5)
# Space kept free across a room, wall face to wall face: a door's worth, and 2 cm.
_STRESS_PASSAGE = MIN_DOOR_WIDTH + 0.02
# Free disc around the start (a room's centre): the robot plus its clearance.
_STRESS_CENTRE = ROBOT_RADIUS + PASSAGE_CLEARANCE + 0.02
_STRESS_OBJECTS = 6


def _footprint_at(rect: Rect, side: int, along: float, size: tuple[float, float]):
    """Pose of an object of ``size`` against wall ``side`` (0 bottom, 1 right, 2 top,
    3 left) at ``along`` in [0, 1] of the free span of that wall."""
    w, d = size
    inset = WALL_THICKNESS / 2 + _GAP
    off = inset + d / 2
    if side in (0, 2):
        lo, hi = rect.x0 + inset + w / 2, rect.x1 - inset - w / 2
        x = lo + along * (hi - lo)
        y = rect.y0 + off if side == 0 else rect.y1 - off
        return (round(x, 3), round(y, 3), 0.0), (w, d), hi >= lo
    lo, hi = rect.y0 + inset + w / 2, rect.y1 - inset - w / 2
    y = lo + along * (hi - lo)
    x = rect.x1 - off if side == 1 else rect.x0 + off
    return (round(x, 3), round(y, 3), math.pi / 2), (w, d), hi >= lo


def furnish(
    rng: np.random.Generator, room: Room, doors: list[Door], kb: ConceptSource
) -> list[HouseObject]:
    """1 to 4 of the class's most typical objects against the walls, clear of door
    fronts and of the room's centre."""
    candidates = list(dict.fromkeys(kb.typical_objects(room.room_class)))[:_CANDIDATES]
    if not candidates:
        raise RetryDraw
    count = min(int(rng.integers(1, 5)), len(candidates))
    p = np.array([1.0 / (k + 1) for k in range(len(candidates))])
    picks = [
        candidates[int(k)]
        for k in rng.choice(len(candidates), size=count, replace=False, p=p / p.sum())
    ]
    # If none of the picks fits, the remaining candidates are tried in order.
    order = picks + [c for c in candidates if c not in picks]
    centre = room.rect.center
    centre_box = (centre, _CENTRE_CLEARANCE)
    door_points = [d.position for d in doors if room.id in d.rooms]
    placed: list[HouseObject] = []
    for cls in order:
        if len(placed) >= count:
            break
        if len(placed) and cls not in picks:
            break
        size = FOOTPRINTS.get(cls, DEFAULT_FOOTPRINT)
        for _ in range(12):
            side = int(rng.integers(4))
            pose, fp, fits = _footprint_at(room.rect, side, float(rng.random()), size)
            if not fits:
                continue
            obj = HouseObject(f"{room.id}_{len(placed) + 1}", cls, room.id, pose, fp)
            poly = obj.corners()
            if point_polygon_distance(*centre_box[0], poly) < centre_box[1]:
                continue
            if any(
                point_polygon_distance(x, y, poly) < DOOR_CLEARANCE + 0.05 for x, y in door_points
            ):
                continue
            grown = HouseObject(
                "", cls, room.id, pose, (fp[0] + 2 * _GAP, fp[1] + 2 * _GAP)
            ).corners()
            if any(polygons_overlap(grown, other.corners()) for other in placed):
                continue
            placed.append(obj)
            break
    if not placed:
        raise RetryDraw
    return placed


def furnish_to_the_limits(
    rng: np.random.Generator, room: Room, doors: list[Door], kb: ConceptSource
) -> list[HouseObject]:
    """Objects along the walls, as deep as the passage across the room allows, as
    close to door centres and to the room's centre as the rules allow.

    A room always gets at least one of its class's typical objects, which identify it
    (each is most likely in that class, so any set of them is too): when no random
    placement fits, every candidate is tried, smallest first, at evenly spaced spots
    along every wall. A room where none fits cannot be recognised: the draw is retried
    (:class:`~wrra.envs.floor_plans.RetryDraw`).
    """
    candidates = list(dict.fromkeys(kb.typical_objects(room.room_class)))[:_CANDIDATES]
    if not candidates:
        raise RetryDraw
    rect = room.rect
    count = min(_STRESS_OBJECTS, 1 + int(rng.integers(0, 2 + int(rect.width * rect.height // 4))))
    fitter = _StressFit(room, doors)
    placed: list[HouseObject] = []
    for _ in range(8 * count):
        if len(placed) >= count:
            break
        cls = candidates[int(rng.integers(len(candidates)))]
        side = int(rng.integers(4))
        obj = fitter.fit(cls, side, float(rng.random()), placed)
        if obj is not None:
            placed.append(obj)
            fitter.use(side, obj)
    if not placed:
        placed = fitter.first_fit(candidates)
    return placed


class _StressFit:
    """Where an object may stand in a stress room: against a wall, leaving a passage
    across the room, clear of its centre and of its door fronts."""

    #: Spots tried along each wall when no random placement fitted.
    SPOTS = 21

    def __init__(self, room: Room, doors: list[Door]) -> None:
        self.room = room
        rect = room.rect
        # Across each wall: the inner extent of the room perpendicular to it.
        self.across = {0: rect.height, 2: rect.height, 1: rect.width, 3: rect.width}
        self.depth_used = {0: 0.0, 1: 0.0, 2: 0.0, 3: 0.0}
        self.door_points = [d.position for d in doors if room.id in d.rooms]

    def fit(
        self, cls: str, side: int, along: float, placed: list[HouseObject]
    ) -> HouseObject | None:
        """An object of class ``cls`` against wall ``side`` at ``along`` (in [0, 1] of
        the wall's free span), its depth cut to what the passage allows; ``None`` when
        it breaks a rule there."""
        rect = self.room.rect
        w, d = FOOTPRINTS.get(cls, DEFAULT_FOOTPRINT)
        limit = self.across[side] - WALL_THICKNESS - 2 * _GAP - _STRESS_PASSAGE
        limit -= self.depth_used[(side + 2) % 4]
        d = min(d, round(limit, 2))
        if d < 0.1:
            return None
        pose, fp, fits = _footprint_at(rect, side, along, (w, d))
        if not fits:
            return None
        obj = HouseObject(f"{self.room.id}_{len(placed) + 1}", cls, self.room.id, pose, fp)
        poly = obj.corners()
        if point_polygon_distance(*rect.center, poly) < _STRESS_CENTRE:
            return None
        if any(
            point_polygon_distance(x, y, poly) < DOOR_CLEARANCE + 0.01 for x, y in self.door_points
        ):
            return None
        grown = HouseObject("", cls, self.room.id, pose, (fp[0] + 2 * _GAP, fp[1] + 2 * _GAP))
        if any(polygons_overlap(grown.corners(), other.corners()) for other in placed):
            return None
        return obj

    def use(self, side: int, obj: HouseObject) -> None:
        """Record the depth that ``obj`` takes from wall ``side``."""
        self.depth_used[side] = max(self.depth_used[side], obj.footprint[1])

    def first_fit(self, candidates: list[str]) -> list[HouseObject]:
        """The smallest candidate at the first spot where it fits, in a fixed order."""
        by_size = sorted(candidates, key=lambda c: math.prod(FOOTPRINTS.get(c, DEFAULT_FOOTPRINT)))
        for cls in by_size:
            for side in range(4):
                for k in range(self.SPOTS):
                    obj = self.fit(cls, side, k / (self.SPOTS - 1), [])
                    if obj is not None:
                        return [obj]
        raise RetryDraw
