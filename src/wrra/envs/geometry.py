"""The house's static geometry as numpy arrays: walls with door gaps, object boxes,
ray casting and line of sight.

Nothing here moves, so it is built once per (layout, wall thickness, sensor range) and
cached (:func:`static_geometry`). Every obstacle is an oriented box (walls are
axis-aligned boxes: the wall segment extended by its radius at both ends and to both
sides, which differs from pymunk's rounded capsule only by the caps' corners), so one
vectorized slab test casts all rays of a sensor frame against all boxes at once instead
of one pymunk query per ray.

Per room, a :class:`RoomView` keeps only what a ray starting in that room can reach:
the boxes and objects that lie within sensor range of it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from wrra.angles import wrap_angle
from wrra.envs.layout_types import HouseLayout, Rect
from wrra.envs.planar import door_normal

__all__ = [
    "Boxes",
    "DoorGeometry",
    "RoomView",
    "StaticGeometry",
    "hit_times",
    "point_box_distance",
    "static_geometry",
    "wrap_angle",
]

_EPS = 1e-9
#: Sample points per object footprint (corners and centre) for line of sight.
_POINTS_PER_OBJECT = 5
#: Object sample points sit this far inside the footprint so a neighbouring box that
#: merely touches the object does not hide the whole side.
_POINT_INSET_M = 0.02


@dataclass(frozen=True, slots=True)
class DoorGeometry:
    """A door's gap: centre on the wall centre line, width, wall axis and normals.

    ``axis`` is ``"x"`` for a wall at constant x (a vertical wall), ``"y"`` for one at
    constant y. ``normals[i]`` is the unit normal pointing into ``rooms[i]``.
    """

    id: str
    rooms: tuple[str, str]
    center: tuple[float, float]
    width: float
    axis: str
    normals: tuple[tuple[float, float], tuple[float, float]]

    def normal_into(self, room: str) -> tuple[float, float]:
        """The unit normal pointing into ``room`` (one of the door's two rooms)."""
        return self.normals[self.rooms.index(room)]

    def other(self, room: str) -> str:
        """The room on the other side from ``room``."""
        return self.rooms[1] if self.rooms[0] == room else self.rooms[0]

    def front(self, room: str, distance: float) -> tuple[float, float]:
        """The point ``distance`` metres from the centre along the normal into ``room``."""
        nx, ny = self.normal_into(room)
        return (self.center[0] + nx * distance, self.center[1] + ny * distance)


class Boxes:
    """Oriented boxes as contiguous arrays, walls first, ready for :func:`hit_times`.

    Args:
        center: Centres ``(B, 2)``.
        half: Half extents ``(B, 2)`` along the box's own axes.
        cos: Cosine of each box's rotation ``(B,)``.
        sin: Sine of each box's rotation ``(B,)``.
        owner: Owning object index ``(B,)``, ``-1`` for walls.
    """

    def __init__(
        self,
        center: np.ndarray,
        half: np.ndarray,
        cos: np.ndarray,
        sin: np.ndarray,
        owner: np.ndarray,
    ) -> None:
        self.center = np.ascontiguousarray(center, dtype=float).reshape(-1, 2)
        self.half = np.ascontiguousarray(half, dtype=float).reshape(-1, 2)
        self.cos = np.ascontiguousarray(cos, dtype=float)
        self.sin = np.ascontiguousarray(sin, dtype=float)
        self.owner = np.ascontiguousarray(owner, dtype=np.int64)
        self.is_object = self.owner >= 0
        self.n_walls = int((~self.is_object).sum())
        if self.is_object[: self.n_walls].any():
            raise ValueError("Boxes: walls must come before objects")
        c, s = self.cos, self.sin
        # Rows map a world point to box-local coordinates: x-rows then y-rows.
        self.to_local = np.concatenate([np.stack([c, s], 1), np.stack([-s, c], 1)]).reshape(-1, 2)
        self.to_local_t = np.ascontiguousarray(self.to_local.T)
        self.offset = self.to_local @ self.center.T if len(c) else np.zeros((0, 0))
        b = len(c)
        idx = np.arange(b)
        self.offset = (
            np.concatenate([self.offset[idx, idx], self.offset[b + idx, idx]]) if b else np.zeros(0)
        )
        self.half_flat = np.concatenate([self.half[:, 0], self.half[:, 1]])
        #: What the compiled casts of :mod:`wrra.envs.raycast` take.
        self.cast = (self.to_local_t, self.offset, self.half_flat)
        self.column = {int(o): j for j, o in enumerate(self.owner) if o >= 0}

    def __len__(self) -> int:
        return len(self.cos)

    def subset(self, idx: np.ndarray) -> Boxes:
        """The boxes at positions ``idx`` (walls must stay first)."""
        return Boxes(
            self.center[idx], self.half[idx], self.cos[idx], self.sin[idx], self.owner[idx]
        )


@dataclass(frozen=True, eq=False)
class RoomView:
    """The obstacles, objects and doors that sensors in one room can reach.

    ``local`` holds the boxes that can cut a ray between two points of this room (its
    own walls and furniture); ``reach`` every box a ray from this room can meet
    (within sensor range, through any door gaps).
    """

    room: str
    rect: Rect
    local: Boxes
    reach: Boxes
    points: np.ndarray  # (P, 2) line-of-sight points of reachable objects
    point_owner: np.ndarray  # (P,) object index of each point
    point_local: np.ndarray  # (P,) True for points of this room's objects
    point_column: np.ndarray  # (P,) the owner's column in ``local`` (local) or ``reach``
    doors: tuple[str, ...]  # the doors of this room, in layout order
    door_points: np.ndarray  # (D * 3, 2) visible marker points on the room side
    door_point_owner: np.ndarray  # (D * 3,) index into ``doors``
    object_boxes: np.ndarray  # (O, 5) this room's objects: cx, cy, hw, hd, theta
    targets: np.ndarray  # (P + D * 3, 2) ``points`` then ``door_points``


class StaticGeometry:
    """Walls, object boxes and doors of one layout as arrays, with ray casting.

    Args:
        layout: The house.
        wall_thickness: Wall thickness in metres.
        max_range: The longest sensor range in metres (bounds each room's view).
    """

    def __init__(self, layout: HouseLayout, wall_thickness: float, max_range: float) -> None:
        self.layout = layout
        self.wall_radius = wall_thickness / 2.0
        self.rooms = {r.id: r for r in layout.rooms}
        self.room_ids = tuple(r.id for r in layout.rooms)
        self.doors = {d.id: _door_geometry(layout, d.id) for d in layout.doors}
        self.room_doors = {
            r.id: tuple(d.id for d in layout.doors if r.id in d.rooms) for r in layout.rooms
        }
        self.objects = tuple(layout.objects)
        self.object_index = {o.id: i for i, o in enumerate(self.objects)}
        self.walls = _wall_segments(layout, self.wall_radius)
        self._build_boxes()
        self.views = {rid: self._room_view(rid, max_range) for rid in self.room_ids}
        #: Caches of the planner (``wrra.envs.actuation``), filled lazily.
        self.plan_cache: dict[object, object] = {}
        xs = [r.rect.x0 for r in layout.rooms] + [r.rect.x1 for r in layout.rooms]
        ys = [r.rect.y0 for r in layout.rooms] + [r.rect.y1 for r in layout.rooms]
        self.bounds = Rect(min(xs), min(ys), max(xs), max(ys))

    # -- construction ------------------------------------------------------------

    def _build_boxes(self) -> None:
        r = self.wall_radius
        centers, halves, angles, owners = [], [], [], []
        for x0, y0, x1, y1 in self.walls:
            centers.append(((x0 + x1) / 2.0, (y0 + y1) / 2.0))
            halves.append((abs(x1 - x0) / 2.0 + r, abs(y1 - y0) / 2.0 + r))
            angles.append(0.0)
            owners.append(-1)
        for i, o in enumerate(self.objects):
            centers.append((o.pose[0], o.pose[1]))
            halves.append((o.footprint[0] / 2.0, o.footprint[1] / 2.0))
            angles.append(o.pose[2])
            owners.append(i)
        a = np.array(angles, dtype=float)
        owner = np.array(owners, dtype=np.int64)
        self.boxes = Boxes(np.array(centers), np.array(halves), np.cos(a), np.sin(a), owner)
        pts, own = [], []
        for i, o in enumerate(self.objects):
            pts.extend(_footprint_points(o.pose, o.footprint))
            own.extend([i] * _POINTS_PER_OBJECT)
        self.object_points = np.array(pts, dtype=float).reshape(-1, 2)
        self.object_point_owner = np.array(own, dtype=np.int64)
        self.object_center = np.array([o.pose[:2] for o in self.objects], dtype=float).reshape(
            -1, 2
        )

    def _box_aabbs(self) -> np.ndarray:
        b = self.boxes
        ex = np.abs(b.cos) * b.half[:, 0] + np.abs(b.sin) * b.half[:, 1]
        ey = np.abs(b.sin) * b.half[:, 0] + np.abs(b.cos) * b.half[:, 1]
        c = b.center
        return np.stack([c[:, 0] - ex, c[:, 1] - ey, c[:, 0] + ex, c[:, 1] + ey], axis=1)

    def _room_view(self, rid: str, max_range: float) -> RoomView:
        # Rooms a ray from inside ``rid`` may reach: every room within sensor range
        # (a sight line can pass any number of aligned door gaps, and from a door gap
        # itself it is already past the first).
        rect = self.rooms[rid].rect
        pad = self.wall_radius + 1e-6
        reach = (rect.x0 - max_range, rect.y0 - max_range, rect.x1 + max_range, rect.y1 + max_range)
        near = {
            q
            for q, room in self.rooms.items()
            if room.rect.x0 <= reach[2]
            and room.rect.x1 >= reach[0]
            and room.rect.y0 <= reach[3]
            and room.rect.y1 >= reach[1]
        }
        aabb = self._box_aabbs()
        keep = np.zeros(len(aabb), dtype=bool)
        for q in near:
            qr = self.rooms[q].rect
            keep |= _overlaps(aabb, (qr.x0 - pad, qr.y0 - pad, qr.x1 + pad, qr.y1 + pad))
        keep &= _overlaps(aabb, reach)
        # One extra False at the end, so that walls (owner -1) index something.
        obj_rooms = np.array([o.room in near for o in self.objects] + [False], dtype=bool)
        is_obj, owner = self.boxes.is_object, self.boxes.owner
        keep &= ~is_obj | obj_rooms[owner]
        mine = np.array([o.room == rid for o in self.objects] + [False], dtype=bool)
        local = _overlaps(aabb, (rect.x0, rect.y0, rect.x1, rect.y1)) & (~is_obj | mine[owner])
        reach_objs = {int(k) for k in owner[keep & is_obj]}
        p_owner = self.object_point_owner
        p_local = mine[p_owner]
        p_far = np.isin(p_owner, sorted(reach_objs)) & ~p_local
        doors = self.room_doors[rid]
        dpts, downer = [], []
        for k, did in enumerate(doors):
            dg = self.doors[did]
            nx, ny = dg.normal_into(rid)
            tx, ty = (0.0, 1.0) if dg.axis == "x" else (1.0, 0.0)
            off = self.wall_radius + 0.01
            for s in (-0.3, 0.0, 0.3):
                dpts.append(
                    (
                        dg.center[0] + nx * off + tx * s * dg.width,
                        dg.center[1] + ny * off + ty * s * dg.width,
                    )
                )
                downer.append(k)
        own = [o for o in self.objects if o.room == rid]
        points = np.ascontiguousarray(self.object_points[p_local | p_far]).reshape(-1, 2)
        door_points = np.array(dpts, dtype=float).reshape(-1, 2)
        local_boxes = self.boxes.subset(np.flatnonzero(local))
        reach_boxes = self.boxes.subset(np.flatnonzero(keep | local))
        p_any = p_local | p_far
        p_own = p_owner[p_any]
        p_loc = p_local[p_any]
        cols = [
            (local_boxes if is_local else reach_boxes).column[int(k)]
            for k, is_local in zip(p_own.tolist(), p_loc.tolist(), strict=True)
        ]
        return RoomView(
            room=rid,
            rect=rect,
            local=local_boxes,
            reach=reach_boxes,
            points=points,
            point_owner=np.ascontiguousarray(p_own),
            point_local=np.ascontiguousarray(p_loc),
            point_column=np.array(cols, dtype=np.int64),
            doors=doors,
            door_points=door_points,
            door_point_owner=np.array(downer, dtype=np.int64),
            object_boxes=np.array(
                [
                    (o.pose[0], o.pose[1], o.footprint[0] / 2, o.footprint[1] / 2, o.pose[2])
                    for o in own
                ],
                dtype=float,
            ).reshape(-1, 5),
            targets=np.ascontiguousarray(np.concatenate([points, door_points])),
        )

    # -- queries -------------------------------------------------------------------

    def room_at(self, x: float, y: float, hint: str | None = None) -> str | None:
        """The id of the room whose rectangle holds ``(x, y)``; ``hint`` is tried first."""
        if hint is not None and self.rooms[hint].rect.contains(x, y):
            return hint
        for rid in self.room_ids:
            if self.rooms[rid].rect.contains(x, y):
                return rid
        return None

    def view(self, room: str | None) -> RoomView:
        """The view of ``room`` (the first room's when ``None``; callers pass a room)."""
        return self.views[room if room is not None else self.room_ids[0]]

    def wall_distance(self, x: float, y: float) -> float:
        """Distance in metres from ``(x, y)`` to the nearest wall centre-line segment."""
        w = self.walls
        ax, ay, bx, by = w[:, 0], w[:, 1], w[:, 2], w[:, 3]
        dx, dy = bx - ax, by - ay
        ll = np.maximum(dx * dx + dy * dy, _EPS)
        t = np.clip(((x - ax) * dx + (y - ay) * dy) / ll, 0.0, 1.0)
        return float(np.min(np.hypot(ax + t * dx - x, ay + t * dy - y)))


def hit_times(boxes: Boxes, origin: np.ndarray, rays: np.ndarray) -> np.ndarray:
    """Where rays ``origin + t * rays[i]``, ``t`` in ``[0, 1]``, first enter each box.

    A vectorized slab test in each box's own frame. Returns an ``(R, B)`` array: the
    entry ``t`` (0 when the ray starts inside), or 1 where ray ``i`` misses box ``j``
    within its length. A ray's first hit is the row minimum; a segment is clear when
    that minimum (over the boxes that count) is 1.
    """
    b = len(boxes)
    if b == 0 or len(rays) == 0:
        return np.ones((len(rays), b))
    neg_origin = boxes.offset - boxes.to_local @ origin  # (2B,)
    # A tiny offset keeps axis-parallel rays off an exact 0 (which would give inf - inf).
    local = (rays + 1e-12) @ boxes.to_local_t  # (R, 2B): x then y components
    # The same arithmetic as ``lo = mid - span``, ``hi = mid + span`` with
    # ``mid = neg_origin / local``, ``span = half / |local|``, in place where it can
    # be: at these sizes numpy's cost is mostly per array made.
    inv = np.divide(1.0, local, out=local)
    mid = neg_origin * inv
    span = np.multiply(boxes.half_flat, np.abs(inv, out=inv), out=inv)
    lo = mid - span
    hi = np.add(mid, span, out=mid)
    enter = np.maximum(lo[:, :b], lo[:, b:])
    np.maximum(enter, 0.0, out=enter)
    leave = np.minimum(hi[:, :b], hi[:, b:])
    np.minimum(leave, 1.0, out=leave)
    return np.where(enter <= leave, enter, 1.0)


def point_box_distance(px: np.ndarray, py: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Distances ``(N, O)`` from points to oriented boxes ``(cx, cy, hw, hd, theta)``."""
    if len(boxes) == 0:
        return np.full((len(px), 0), np.inf)
    c, s = np.cos(boxes[:, 4]), np.sin(boxes[:, 4])
    dx = px[:, None] - boxes[:, 0]
    dy = py[:, None] - boxes[:, 1]
    u = np.abs(c * dx + s * dy) - boxes[:, 2]
    v = np.abs(c * dy - s * dx) - boxes[:, 3]
    outside = np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))
    return outside + np.minimum(np.maximum(u, v), 0.0)


@functools.lru_cache(maxsize=32)
def static_geometry(layout: HouseLayout, wall_thickness: float, max_range: float) -> StaticGeometry:
    """The cached :class:`StaticGeometry` of a layout (layouts are frozen and hashable)."""
    return StaticGeometry(layout, wall_thickness, max_range)


# -- helpers -----------------------------------------------------------------------


def _overlaps(aabb: np.ndarray, r: tuple[float, float, float, float]) -> np.ndarray:
    return (aabb[:, 0] <= r[2]) & (aabb[:, 2] >= r[0]) & (aabb[:, 1] <= r[3]) & (aabb[:, 3] >= r[1])


def _footprint_points(
    pose: tuple[float, float, float], footprint: tuple[float, float]
) -> list[tuple[float, float]]:
    x, y, th = pose
    hw = max(footprint[0] / 2.0 - _POINT_INSET_M, 0.0)
    hd = max(footprint[1] / 2.0 - _POINT_INSET_M, 0.0)
    c, s = math.cos(th), math.sin(th)
    local = ((-1, -1), (1, -1), (1, 1), (-1, 1), (0, 0))
    return [(x + c * u * hw - s * v * hd, y + s * u * hw + c * v * hd) for u, v in local]


def _door_geometry(layout: HouseLayout, door_id: str) -> DoorGeometry:
    door = layout.door(door_id)
    a, b = door.rooms
    wall = layout.door_wall(door_id)
    axis, coord = wall[0], wall[1]
    normals = (door_normal(layout.room(a).rect, wall), door_normal(layout.room(b).rect, wall))
    px, py = door.position
    center = (coord, py) if axis == "x" else (px, coord)
    return DoorGeometry(door.id, (a, b), center, door.width, axis, normals)


def _wall_segments(layout: HouseLayout, radius: float) -> np.ndarray:
    """Wall centre-line segments ``(x0, y0, x1, y1)``, each shared wall once.

    A door cuts ``width + 2 * radius`` out of the centre line, so that the rounded ends
    of the wall segments leave exactly ``width`` metres clear.
    """
    segs = [(p[0], p[1], q[0], q[1]) for p, q in layout.wall_segments(gap_margin=radius)]
    return np.array(segs, dtype=float).reshape(-1, 4)
