"""House layouts: one import for the types, their JSON form, validation and dimensions.

The parts live by job:

- :mod:`wrra.envs.layout_types`: the frozen values (:class:`HouseLayout`, rooms, doors,
  objects, the start) and their lookups;
- :mod:`wrra.envs.layout_json`: reading and writing the JSON form;
- :mod:`wrra.envs.layout_validation`: the rules, every fault reported with its JSON path;
- :mod:`wrra.envs.dimensions`: the robot's and the house's fixed sizes;
- :mod:`wrra.envs.planar`: the plane geometry they share.
"""

from __future__ import annotations

from wrra.envs.dimensions import (
    DOOR_CLEARANCE,
    DOOR_FRONT_DISTANCE,
    DOOR_WALL_MARGIN,
    MAX_COORDINATE,
    MAX_LAYOUT_DOORS,
    MAX_LAYOUT_OBJECTS,
    MAX_LAYOUT_ROOMS,
    MAX_ROTATION,
    MIN_DOOR_WIDTH,
    MIN_ROOM_SIDE,
    PASS_DISTANCE,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.layout_json import read_layout, save_layout
from wrra.envs.layout_types import (
    ConceptSource,
    Door,
    HouseLayout,
    HouseObject,
    LayoutLookupError,
    Rect,
    Room,
    Start,
)
from wrra.envs.layout_validation import default_kb, validate_layout
from wrra.envs.planar import (
    footprint_corners,
    point_polygon_distance,
    polygons_overlap,
    shared_wall,
)

__all__ = [
    "DOOR_CLEARANCE",
    "DOOR_FRONT_DISTANCE",
    "DOOR_WALL_MARGIN",
    "MAX_COORDINATE",
    "MAX_LAYOUT_DOORS",
    "MAX_LAYOUT_OBJECTS",
    "MAX_LAYOUT_ROOMS",
    "MAX_ROTATION",
    "MIN_DOOR_WIDTH",
    "MIN_ROOM_SIDE",
    "PASSAGE_CLEARANCE",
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
    "footprint_corners",
    "point_polygon_distance",
    "polygons_overlap",
    "read_layout",
    "save_layout",
    "shared_wall",
    "validate_layout",
]
