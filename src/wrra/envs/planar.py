"""Plane geometry of layouts: shared walls, door normals, footprint corners, overlaps.

Pure functions of numbers and :class:`~wrra.envs.layout_types.Rect`-like values (anything
with ``x0, y0, x1, y1``); the layout types, their validation, the generator, the world and
the sensors' static geometry all use these, so each rule is written once.

>>> from wrra.envs.layout_types import Rect
>>> shared_wall(Rect(0, 0, 4, 4), Rect(4, 1, 8, 6))
('x', 4, 1, 4)
>>> door_normal(Rect(0, 0, 4, 4), ("x", 4, 1, 4))
(-1.0, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Protocol

__all__ = [
    "EPS",
    "Point",
    "Segment",
    "Wall",
    "door_normal",
    "footprint_corners",
    "interval_union",
    "intervals_minus",
    "point_polygon_distance",
    "polygons_overlap",
    "shared_wall",
]

#: Tolerance in metres for equal coordinates.
EPS = 1e-9

Point = tuple[float, float]
Segment = tuple[Point, Point]
#: A wall two rooms share: ``(axis, coordinate, lo, hi)``. ``axis == "x"`` is the
#: vertical line ``x = coordinate`` spanning ``y`` in ``[lo, hi]``; ``"y"`` the horizontal.
Wall = tuple[str, float, float, float]


class _Box(Protocol):
    @property
    def x0(self) -> float: ...
    @property
    def y0(self) -> float: ...
    @property
    def x1(self) -> float: ...
    @property
    def y1(self) -> float: ...


def shared_wall(a: _Box, b: _Box) -> Wall | None:
    """The wall two rectangles share, or ``None`` when they only touch at a corner or
    not at all."""
    for ca, cb in ((a.x1, b.x0), (a.x0, b.x1)):
        if abs(ca - cb) <= EPS:
            lo, hi = max(a.y0, b.y0), min(a.y1, b.y1)
            if hi - lo > EPS:
                return ("x", ca, lo, hi)
    for ca, cb in ((a.y1, b.y0), (a.y0, b.y1)):
        if abs(ca - cb) <= EPS:
            lo, hi = max(a.x0, b.x0), min(a.x1, b.x1)
            if hi - lo > EPS:
                return ("y", ca, lo, hi)
    return None


def door_normal(room: _Box, wall: Wall) -> tuple[float, float]:
    """The unit normal of ``wall`` pointing into ``room`` (one of its two rectangles)."""
    axis, coord = wall[0], wall[1]
    if axis == "x":
        return (1.0, 0.0) if (room.x0 + room.x1) / 2.0 > coord else (-1.0, 0.0)
    return (0.0, 1.0) if (room.y0 + room.y1) / 2.0 > coord else (0.0, -1.0)


def footprint_corners(
    pose: Sequence[float], footprint: Sequence[float]
) -> tuple[Point, Point, Point, Point]:
    """The corners, counter-clockwise, of a ``footprint = (width, depth)`` rectangle
    centred at ``pose[:2]`` and turned by ``pose[2]`` (``width`` along the heading).

    >>> footprint_corners((1.0, 1.0, 0.0), (2.0, 1.0))
    ((0.0, 0.5), (2.0, 0.5), (2.0, 1.5), (0.0, 1.5))
    """
    x, y, theta = pose[0], pose[1], pose[2]
    hw, hd = footprint[0] / 2.0, footprint[1] / 2.0
    c, s = math.cos(theta), math.sin(theta)
    local = ((-hw, -hd), (hw, -hd), (hw, hd), (-hw, hd))
    return tuple((x + c * u - s * v, y + s * u + c * v) for u, v in local)  # type: ignore[return-value]


def polygons_overlap(p: Sequence[Point], q: Sequence[Point]) -> bool:
    """Separating-axis test for convex polygons; touching edges do not overlap."""
    for poly in (p, q):
        n = len(poly)
        for i in range(n):
            (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
            ax, ay = y0 - y1, x1 - x0
            pa = [ax * x + ay * y for x, y in p]
            qa = [ax * x + ay * y for x, y in q]
            if max(pa) <= min(qa) + EPS or max(qa) <= min(pa) + EPS:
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
        if (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0) < -EPS:
            return False
    return True


def point_polygon_distance(px: float, py: float, poly: Sequence[Point]) -> float:
    """Distance from a point to a convex polygon (0 inside it)."""
    if _point_in_polygon(px, py, poly):
        return 0.0
    n = len(poly)
    return min(_point_segment_distance(px, py, poly[i], poly[(i + 1) % n]) for i in range(n))


def interval_union(intervals: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    """The union of closed intervals as sorted disjoint intervals."""
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1] + EPS:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def intervals_minus(
    intervals: list[tuple[float, float]], holes: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Sorted disjoint ``intervals`` with the sorted ``holes`` cut out."""
    out = []
    for lo, hi in intervals:
        cur = lo
        for hlo, hhi in holes:
            if hhi <= cur or hlo >= hi:
                continue
            if hlo > cur + EPS:
                out.append((cur, hlo))
            cur = max(cur, hhi)
        if hi > cur + EPS:
            out.append((cur, hi))
    return out
