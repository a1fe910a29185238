"""Where a detection lies: in the robot's place, or in the place beyond a door.

Perception places a detection in its map from the pose estimate of its frame and the
detection's range and bearing, then decides its place only from what the robot
sensed:

* the doors of the current place, as their markers were seen (centre, the wall's
  direction from the marker's face, the gap width the marker encodes): an object
  whose line of sight crosses a door's wall line inside the gap, and that lies at
  least ``BEYOND_MARGIN_M`` beyond that line, is in the place beyond the door. A
  door's wall line bounds the (rectangular) place, so an object beyond it that was
  not seen through that door's gap is not in the place either (it is left
  unplaced). The gap test is generous (``GAP_TOLERANCE_M``): a camera may see a
  large object by one corner through the gap while its centre lies well aside;
* the extent of the current place measured by the laser (on each side the
  outermost wall its scan points show, leaving out beams through a known door
  and faces seen through a gap in a nearer wall;
  see :class:`PlaceExtent`): an object well outside it (by ``EXTENT_MARGIN_M``)
  was seen through a door not yet known and is left unplaced rather than given to
  the wrong place;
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
    "FACE_DEPTH_M",
    "GAP_RUN_M",
    "GAP_TOLERANCE_M",
    "WALL_BIN_M",
    "WALL_SHARE",
    "PlaceExtent",
    "beyond_wall",
    "classify",
    "crosses_door",
    "crosses_mask",
    "detection_point",
]

#: An object's centre must lie this far beyond a door's wall line to be beyond it:
#: objects stand at least their half depth from a wall; this leaves room for noise.
BEYOND_MARGIN_M = 0.1
#: A line of sight may cross the wall line this far outside the gap's encoded width
#: (range and bearing noise, and a large object seen by a footprint corner).
GAP_TOLERANCE_M = 0.8
#: An object this far outside the laser's extent of the place is not in it.
EXTENT_MARGIN_M = 0.5
#: Door gap width assumed when a marker does not encode one (the layouts' widest).
DEFAULT_GAP_M = 1.2
#: An object's own face, the first the laser meets on the line of sight to its
#: centre, lies at most this far (metres) before that centre: half the depth of a
#: deep piece of furniture (a bed along the wall), with room for range noise.
FACE_DEPTH_M = 1.0
#: A scan point lies on the line of sight when it is this close (metres) to it.
_SIGHT_LINE_M = 0.15
#: The face met on the line of sight bounds the place when it lies this close
#: (metres) to the extent or inside it (the extent's side ends on the farthest hit
#: of its wall, so the face lies within it, up to rounding).
_FACE_INSIDE_M = 0.05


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


def beyond_wall(
    origin: tuple[float, float],
    point: tuple[float, float],
    door: DoorLandmark,
    margin: float = BEYOND_MARGIN_M,
) -> bool:
    """True when ``point`` lies at least ``margin`` beyond ``door``'s wall line, on
    the side away from ``origin``."""
    cx, cy = door.position
    nx, ny = _frame(door, origin)
    return nx * (point[0] - cx) + ny * (point[1] - cy) < -margin


def classify(
    origin: tuple[float, float], point: tuple[float, float], doors: Iterable[DoorLandmark]
) -> str | None:
    """Where a detection seen from ``origin`` at ``point`` lies, given the doors of
    the current place: ``"here"``, the id of the door it was seen through, or
    ``None`` (beyond a wall of the place, not through a known door)."""
    outside = False
    for door in doors:
        if crosses_door(origin, point, door):
            return door.id
        outside = outside or beyond_wall(origin, point, door)
    return None if outside else "here"


def crosses_mask(
    origins: np.ndarray, points: np.ndarray, door: DoorLandmark, margin: float = 0.0
) -> np.ndarray:
    """:func:`crosses_door` for many segments at once (``(N, 2)`` arrays)."""
    cx, cy = door.position
    if door.normals:
        n = np.array([math.cos(door.normals[0]), math.sin(door.normals[0])])
    else:
        n = np.array([1.0, 0.0])
    s0 = (origins - (cx, cy)) @ n
    s1 = (points - (cx, cy)) @ n
    flip = s0 < 0
    s0 = np.where(flip, -s0, s0)
    s1 = np.where(flip, -s1, s1)
    ok = (s0 > 0) & (s1 <= -margin)
    t = np.where(ok, s0 / np.where(ok, s0 - s1, 1.0), 0.0)
    hit = origins + t[:, None] * (points - origins) - (cx, cy)
    lateral = np.abs(hit @ np.array([-n[1], n[0]]))
    half = (door.width if door.width is not None else DEFAULT_GAP_M) / 2.0
    return ok & (lateral <= half + GAP_TOLERANCE_M)


def _median(a: np.ndarray) -> float:
    """``numpy.median`` of a 1-D array, the same value by the same arithmetic (the
    middle order statistics from one partition, their mean as numpy takes it) without
    its generic machinery, which costs more than the partition at these sizes."""
    n = len(a)
    k = n // 2
    middle = [k - 1, k] if n % 2 == 0 else [k]
    part = np.partition(a, [*middle, -1])
    if np.isnan(part[-1]):  # numpy's median of anything holding a NaN
        return float("nan")
    return np.add.reduce(part[middle[0] : k + 1]) / len(middle)


def _wall_bins(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bin of each of one side's points (``d``: their distances from the middle)
    and the bins, nearest first, that hold enough of them to be a wall: at least
    ``WALL_SHARE`` of the side's points, and at least 4."""
    bins = np.floor(d / WALL_BIN_M).astype(int)
    need = max(4, math.ceil(WALL_SHARE * len(d)))
    return bins, np.flatnonzero(np.bincount(bins) >= need)


def _outer_wall(d: np.ndarray) -> np.ndarray | None:
    """Which of one side's points (``d``: their distances from the middle) lie in
    its outermost wall bin; ``None`` without a wall bin."""
    if len(d) == 0:
        return None
    bins, walls = _wall_bins(d)
    return None if len(walls) == 0 else bins == walls[-1]


def _seen_through(
    inner: np.ndarray,
    outer: np.ndarray,
    d: np.ndarray,
    lat: np.ndarray,
    od: np.ndarray,
    olat: np.ndarray,
) -> bool:
    """True when most beams to the ``outer`` wall bin pass through a gap of the
    nearer ``inner`` one: they cross its line between its points, with at least
    :data:`GAP_SIDE_POINTS` of them on either side (a stray hit or two beside a
    piece of furniture makes no gap). ``d`` / ``lat``: the side's points across and
    along the side, ``od`` / ``olat``: their scan origins'.
    """
    line = float(_median(d[inner]))
    lats = np.sort(lat[inner])
    o_d, o_lat, p_d, p_lat = od[outer], olat[outer], d[outer], lat[outer]
    ahead = (o_d < line) & (p_d > line)
    t = np.where(ahead, (line - o_d) / np.where(ahead, p_d - o_d, 1.0), 0.0)
    cross = o_lat + t * (p_lat - o_lat)
    left = np.searchsorted(lats, cross)
    through = ahead & (left >= GAP_SIDE_POINTS) & (len(lats) - left >= GAP_SIDE_POINTS)
    return bool(through.sum() * 2 > len(p_d))


def _end_wall(
    d: np.ndarray, lat: np.ndarray, od: np.ndarray, olat: np.ndarray
) -> np.ndarray | None:
    """Which of a side's points lie in its end wall: the outermost wall bin (as
    :func:`_outer_wall`) not seen through a gap of a nearer one. A door not known yet
    in the end wall lets beams reach the room beyond; where they end on a flat face
    (a wall or a large object there) they make a bin of their own, farther out."""
    if len(d) == 0:
        return None
    bins, walls = _wall_bins(d)
    if len(walls) == 0:
        return None
    chosen = int(walls[0])
    for b in walls[1:]:
        if _seen_through(bins == chosen, bins == b, d, lat, od, olat):
            break
        chosen = int(b)
    return bins == chosen


def _walls_box(pts: np.ndarray, origins: np.ndarray) -> tuple[float, float, float, float]:
    """The box between the outermost walls the scan points show on each side.

    Each side is measured from the middle of the places the robot scanned from. A
    wall is a bin of ``WALL_BIN_M`` across the side that holds at least
    ``WALL_SHARE`` of the side's points (at least 4): many beams end on one wall,
    while the few that pass a door gap not known yet scatter beyond it. The walls
    across one axis are found among the points that do not lie on the walls along
    it: in a long, narrow room or corridor the long side walls take nearly every
    beam and would drown its short end walls; an end wall bin seen through a gap of
    a nearer one (a door not known yet) is not the end wall (:func:`_end_wall`).
    A side whose end wall shows no such
    bin (out of the laser's reach, or hit by too few beams) ends where its side
    walls were last seen, or without side walls where its points stop being
    contiguous (``GAP_RUN_M``; at its farthest point when it has only a handful).
    The box always holds the scan origins.
    """
    mid = np.array([_median(origins[:, 0]), _median(origins[:, 1])])
    rel, orel = pts - mid, origins - mid
    # Each side's distances from the middle (points and their scan origins) and
    # which points lie on its side, for both passes.
    sides = {}
    for axis in (0, 1):
        for sign in (-1.0, 1.0):
            d = sign * rel[:, axis]
            sides[axis, sign] = (d, d >= 0, sign * orel[:, axis])
    # Pass 1: the points on each axis' outermost walls, side by side.
    on_wall = np.zeros((2, len(pts)), dtype=bool)
    for (axis, _sign), (d, on_side, _od) in sides.items():
        side = np.flatnonzero(on_side)
        wall = _outer_wall(d[side])
        if wall is not None:
            on_wall[axis, side[wall]] = True
    # Pass 2: each side's wall among the points not on the walls along its axis.
    bounds = {}
    for (axis, sign), (d, side, od) in sides.items():
        along = on_wall[1 - axis]
        pick = side & ~along
        ends = d[pick]
        wall = _end_wall(ends, pts[pick, 1 - axis], od[pick], origins[pick, 1 - axis])
        if wall is not None:
            edge = float(ends[wall].max())
        elif (side & along).any():
            edge = float(d[side & along].max())
        elif side.sum() >= _PROFILE_POINTS:
            rest = d[side]
            bins = np.floor(rest / WALL_BIN_M).astype(int)
            edge = float(rest[bins <= _contiguous_end(np.bincount(bins))].max())
        elif side.any():
            edge = float(d[side].max())  # too few points for a profile
        else:
            edge = 0.0
        edge = max(edge, float(od.max()))
        bounds[axis, sign] = float(mid[axis] + sign * edge)
    return (bounds[0, -1.0], bounds[1, -1.0], bounds[0, 1.0], bounds[1, 1.0])


#: Bin width and share of a side's scan points that make a wall (see PlaceExtent).
WALL_BIN_M = 0.2
WALL_SHARE = 0.15
#: Without a wall bin, a side's points end at the first empty stretch this long:
#: the floor of the next room seen through a gap in the end wall (a room is deeper).
GAP_RUN_M = 0.6
#: A wall bin has a gap (a door) where a beam crosses its line with at least this
#: many of its points on either side.
GAP_SIDE_POINTS = 3
#: Fewer points than this on a side show no profile: the side ends at its farthest.
_PROFILE_POINTS = 8


def _contiguous_end(counts: np.ndarray) -> int:
    """The last bin of the run of occupied bins from the first occupied one,
    allowing empty stretches shorter than :data:`GAP_RUN_M`.

    >>> _contiguous_end(np.array([0, 0, 5, 0, 2, 0, 0, 0, 3]))
    4
    """
    longest = max(1, round(GAP_RUN_M / WALL_BIN_M))
    occupied = np.flatnonzero(counts)
    if len(occupied) == 0:
        return 0
    last, empty = int(occupied[0]), 0
    for k in range(last, len(counts)):
        if counts[k]:
            last, empty = k, 0
        else:
            empty += 1
            if empty >= longest:
                break
    return last


class PlaceExtent:
    """The laser's measure of one place: on each side, the outermost wall its scan
    points show, leaving out beams through the place's known doors (the few beams
    through a door gap not known yet reach past the walls, scattered).

    >>> ext = PlaceExtent()
    >>> ext.add_points(np.array([[0.0, 0.0], [4.0, 3.0]] * 4))
    >>> ext.contains((4.3, 1.0)), ext.contains((5.0, 1.0))
    (True, False)
    """

    def __init__(self) -> None:
        self._origins: list[np.ndarray] = []
        self._points: list[np.ndarray] = []
        self._box: tuple[float, float, float, float] | None = None
        self._doors: tuple[DoorLandmark, ...] = ()
        self._dirty = False

    def add_points(self, points: np.ndarray, origin: tuple[float, float] | None = None) -> None:
        """Add hit points (an ``(N, 2)`` array) seen from ``origin``."""
        if len(points) == 0:
            return
        o = points if origin is None else np.broadcast_to(np.asarray(origin, float), points.shape)
        self._origins.append(np.array(o, dtype=float))
        self._points.append(np.array(points, dtype=float))
        self._dirty = True

    def add_scan(
        self, pose: Pose, ranges: np.ndarray, angles: np.ndarray, max_range: float
    ) -> None:
        """Add a scan's hit points (beams that read less than ``max_range``)."""
        hit = ranges < max_range - 1e-6
        if not hit.any():
            return
        a = pose.theta + angles[hit]
        r = ranges[hit]
        pts = np.stack([pose.x + r * np.cos(a), pose.y + r * np.sin(a)], axis=1)
        self.add_points(pts, (pose.x, pose.y))

    def absorb(self, other: PlaceExtent) -> None:
        """Add every scan point of ``other`` (the same place, mapped twice)."""
        if other is self or not other._points:
            return
        self._origins.extend(other._origins)
        self._points.extend(other._points)
        self._dirty = True

    def set_doors(self, doors: Iterable[DoorLandmark]) -> None:
        """The place's known doors: beams through their gaps do not count."""
        doors = tuple(doors)
        if doors != self._doors:
            self._doors = doors
            self._dirty = True

    def _stacked(self) -> tuple[np.ndarray, np.ndarray]:
        """Every scan point and its origin as one array each; the lists are collapsed
        to those arrays, so the next call concatenates only what was added since."""
        if len(self._points) > 1:
            self._points = [np.concatenate(self._points)]
            self._origins = [np.concatenate(self._origins)]
        return self._points[0], self._origins[0]

    @property
    def box(self) -> tuple[float, float, float, float] | None:
        """``(x0, y0, x1, y1)``, or ``None`` before any scan."""
        if self._dirty:
            self._dirty = False
            self._box = None
            if self._points:
                pts, origins = self._stacked()
                keep = np.ones(len(pts), dtype=bool)
                for door in self._doors:
                    keep &= ~crosses_mask(origins, pts, door)
                if keep.any():
                    self._box = _walls_box(pts[keep], origins[keep])
        return self._box

    def faces(
        self, origin: tuple[float, float], point: tuple[float, float], depth: float = FACE_DEPTH_M
    ) -> bool:
        """True when the first scan point on the line of sight ``origin -> point``
        lies at most ``depth`` before ``point`` and within the place's extent: the
        laser met the object's own face, and that face bounds the place. Walls hide
        from the cameras what lies behind them, so an object seen whose face ends
        the place's extent on a side (a bed hiding the wall it stands against)
        belongs to the place though its centre lies beyond that side; a face the
        laser met beyond the extent (through a door not known yet) does not."""
        box = self.box
        if box is None:
            return False
        pts, _ = self._stacked()
        dx, dy = point[0] - origin[0], point[1] - origin[1]
        rng = math.hypot(dx, dy)
        if rng < 1e-9:
            return False
        ux, uy = dx / rng, dy / rng
        rx, ry = pts[:, 0] - origin[0], pts[:, 1] - origin[1]
        along = rx * ux + ry * uy
        near = (np.abs(ry * ux - rx * uy) < _SIGHT_LINE_M) & (along > 0.0)
        if not near.any():
            return False
        k = int(np.argmin(np.where(near, along, np.inf)))
        first = float(along[k])
        if not rng - depth <= first <= rng + _SIGHT_LINE_M:
            return False
        x0, y0, x1, y1 = box
        x, y = pts[k]
        m = _FACE_INSIDE_M
        return bool(x0 - m <= x <= x1 + m and y0 - m <= y <= y1 + m)

    def contains(self, point: tuple[float, float], margin: float = EXTENT_MARGIN_M) -> bool:
        """True when ``point`` is inside the box grown by ``margin`` (or no scan yet)."""
        box = self.box
        if box is None:
            return True
        x0, y0, x1, y1 = box
        x, y = point
        return x0 - margin <= x <= x1 + margin and y0 - margin <= y <= y1 + margin
