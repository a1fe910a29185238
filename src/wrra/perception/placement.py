"""Where a detection lies: in the robot's place, or in the place beyond a door.

Perception places a detection in its map from the pose estimate of its frame and the
detection's range and bearing, then decides its place only from what the robot
sensed:

* the doors of the current place, as their markers were seen (centre, the wall's
  direction from the marker's face, the gap width the marker encodes): an object
  whose line of sight crosses a door's wall line inside the gap, and that lies at
  least ``BEYOND_MARGIN_M`` beyond that line, is in the place beyond the door;
* the extent of the current place measured by the laser (the box around the
  scan points that hit something, leaving out beams through a known door): an
  object well outside it (by ``EXTENT_MARGIN_M``) was seen through a door not yet
  known and is left unplaced rather than given to the wrong place;
* anything else lies in the current place.

>>> from wrra.perception.pose_estimate import DoorLandmark
>>> door = DoorLandmark("d1", (4.0, 2.0), (math.pi,), 0.9, 0.0)  # wall x = 4, face -x
>>> crosses_door((2.0, 2.0), (6.0, 2.2), door)
True
>>> crosses_door((2.0, 2.0), (3.5, 2.2), door)
False
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from wrra.perception.detections import Pose
from wrra.perception.pose_estimate import DoorLandmark

__all__ = [
    "BEYOND_MARGIN_M",
    "EXTENT_MARGIN_M",
    "GAP_TOLERANCE_M",
    "PlaceExtent",
    "crosses_door",
    "detection_point",
]

#: An object's centre must lie this far beyond a door's wall line to be beyond it:
#: objects stand at least their half depth from a wall; this leaves room for noise.
BEYOND_MARGIN_M = 0.1
#: A line of sight may cross the wall line this far outside the gap's encoded width
#: (range and bearing noise, and the object seen by a footprint corner).
GAP_TOLERANCE_M = 0.15
#: An object this far outside the laser's extent of the place is not in it.
EXTENT_MARGIN_M = 0.5
#: Door gap width assumed when a marker does not encode one (the layouts' widest).
DEFAULT_GAP_M = 1.2


def detection_point(pose: Pose, bearing: float, distance: float) -> tuple[float, float]:
    """The map point at ``distance`` metres and ``bearing`` from ``pose``."""
    a = pose.theta + bearing
    return (pose.x + distance * math.cos(a), pose.y + distance * math.sin(a))


def _frame(door: DoorLandmark, seen_from: tuple[float, float]) -> tuple[float, float]:
    """The unit normal of the door's wall, pointing to ``seen_from``'s side."""
    if door.normals:
        nx, ny = math.cos(door.normals[0]), math.sin(door.normals[0])
    else:  # no face seen: take the wall as square to the line of sight
        nx, ny = seen_from[0] - door.position[0], seen_from[1] - door.position[1]
        norm = math.hypot(nx, ny) or 1.0
        nx, ny = nx / norm, ny / norm
    if nx * (seen_from[0] - door.position[0]) + ny * (seen_from[1] - door.position[1]) < 0:
        nx, ny = -nx, -ny
    return nx, ny


def crosses_door(
    origin: tuple[float, float],
    point: tuple[float, float],
    door: DoorLandmark,
    *,
    margin: float = BEYOND_MARGIN_M,
    tolerance: float = GAP_TOLERANCE_M,
) -> bool:
    """True when the sight line ``origin -> point`` passes through ``door``'s gap and
    ``point`` lies at least ``margin`` beyond the door's wall line."""
    cx, cy = door.position
    nx, ny = _frame(door, origin)
    s0 = nx * (origin[0] - cx) + ny * (origin[1] - cy)
    s1 = nx * (point[0] - cx) + ny * (point[1] - cy)
    if s0 <= 0 or s1 > -margin:
        return False
    t = s0 / (s0 - s1)
    hx = origin[0] + t * (point[0] - origin[0]) - cx
    hy = origin[1] + t * (point[1] - origin[1]) - cy
    half = (door.width if door.width is not None else DEFAULT_GAP_M) / 2.0
    return abs(-ny * hx + nx * hy) <= half + tolerance


def beam_crosses_any(
    origin: tuple[float, float], point: tuple[float, float], doors: Iterable[DoorLandmark]
) -> bool:
    """True when the segment crosses the gap of one of ``doors`` (no margin)."""
    return any(crosses_door(origin, point, d, margin=0.0) for d in doors)


class PlaceExtent:
    """The box around the laser points that hit something in one place.

    >>> ext = PlaceExtent()
    >>> ext.add_points(np.array([[0.0, 0.0], [4.0, 3.0]]))
    >>> ext.contains((4.3, 1.0)), ext.contains((5.0, 1.0))
    (True, False)
    """

    def __init__(self) -> None:
        self.box: tuple[float, float, float, float] | None = None

    def add_points(self, points: np.ndarray) -> None:
        """Grow the box to hold ``points`` (an ``(N, 2)`` array)."""
        if len(points) == 0:
            return
        lo = points.min(axis=0)
        hi = points.max(axis=0)
        if self.box is not None:
            lo = np.minimum(lo, self.box[:2])
            hi = np.maximum(hi, self.box[2:])
        self.box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def add_scan(
        self,
        pose: Pose,
        ranges: np.ndarray,
        angles: np.ndarray,
        max_range: float,
        doors: Iterable[DoorLandmark],
    ) -> None:
        """Add a scan's hit points, leaving out beams through one of ``doors``."""
        hit = ranges < max_range - 1e-6
        if not hit.any():
            return
        a = pose.theta + angles[hit]
        r = ranges[hit]
        pts = np.stack([pose.x + r * np.cos(a), pose.y + r * np.sin(a)], axis=1)
        doors = tuple(doors)
        if doors:
            o = (pose.x, pose.y)
            keep = [
                not beam_crosses_any(o, (float(px), float(py)), doors) for px, py in pts.tolist()
            ]
            pts = pts[np.array(keep, dtype=bool)]
        self.add_points(pts)

    def contains(self, point: tuple[float, float], margin: float = EXTENT_MARGIN_M) -> bool:
        """True when ``point`` is inside the box grown by ``margin`` (or no scan yet)."""
        if self.box is None:
            return True
        x0, y0, x1, y1 = self.box
        x, y = point
        return x0 - margin <= x <= x1 + margin and y0 - margin <= y <= y1 + margin
