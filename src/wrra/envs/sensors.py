"""The robot's sensors: two semantic object cameras, a door camera, a laser scanner
and an odometer, computed against the static geometry.

Every ray of a frame (laser beams, lines of sight to object footprint points and to
door markers) goes through the compiled slab tests of :mod:`wrra.envs.raycast`.
Object cameras report every object in line of sight, whichever room it is in: walls
and furniture occlude, door gaps do not. Nothing here reads which room an object or
the robot is in; the room views of :class:`~wrra.envs.geometry.RoomView` only narrow
the boxes a ray can meet, and ``SensorSuite(..., full=True)`` casts every ray against
every box of the house instead (the reference the fast path is tested against).

What is cheap and why it reads the same: a sight line depends on the position only,
so the sight lines to every target are cast once per position and kept while the
robot turns in place (a turning frame casts only the laser). From inside a room, a
sight line to another room's object leaves the room's rectangle once, and where a
wall covers that crossing the wall hides the object; so only the objects within the
angle of one of the room's wall openings (door gaps, found once from the static
walls) are cast. A camera frame at the pose of the previous one, without noise, is
that frame again.

The odometer integrates the true motion with a random-walk error (its reading
drifts, like wheel odometry: position error grows with the square root of the
distance driven, heading error with the distance driven and the angle turned).
Every detection is stamped with the odometer's reading of its frame (``origin``).

Every random draw (missed and false detections, noise, odometry error) comes from
the world's generator, and none is made when the corresponding noise is off, so the
noise-free default consumes no randomness.
"""

from __future__ import annotations

import functools
import math
import weakref
from dataclasses import dataclass, replace

import numpy as np

from wrra.angles import TWO_PI, wrap_angle
from wrra.envs.config import WorldConfig
from wrra.envs.geometry import Boxes, RoomView, StaticGeometry
from wrra.envs.layout_types import HouseObject, Rect
from wrra.envs.raycast import camera_groups, laser_hits, sight_clear
from wrra.perception.detections import DoorDetection, ObjectDetection, Pose, SensorFrame

__all__ = ["Frame", "SensorSuite", "camera_names"]

#: A camera frame is reused while the pose moved less than this (metres, radians)
#: since the last one; only without noise, where a new frame would read the same.
SKIP_TOLERANCE_M = 1e-6
SKIP_TOLERANCE_RAD = 1e-6
#: A sight line counts as crossing a wall only this far (metres) inside the wall's
#: extent along the room's edge; nearer a door jamb it is cast.
_OPENING_MARGIN_M = 1e-6
_PI = math.pi


def camera_names(offsets: tuple[float, ...]) -> tuple[str, ...]:
    """Names of the object cameras: ``object_left`` / ``object_right`` / ``object_front``."""
    names = []
    for i, off in enumerate(offsets):
        base = "object_left" if off > 0 else "object_right" if off < 0 else "object_front"
        names.append(base if base not in names else f"{base}{i}")
    return tuple(names)


@dataclass(frozen=True, slots=True, eq=False)
class Frame:
    """What the sensors due at one instant read; ``None`` for a sensor not read."""

    objects: tuple[ObjectDetection, ...] | None
    doors: tuple[DoorDetection, ...] | None
    laser: np.ndarray | None


class SensorSuite:
    """Computes sensor frames for a pose in a room view.

    Args:
        config: The world's configuration (fields of view, ranges, noise).
        geometry: The layout's static geometry.
        false_classes: Object classes a false detection draws from, sorted.
        full: Cast every ray against every box of the house and read every frame
            (the reference for the fast path: same results, much slower).

    Attributes:
        log: When a list, every frame read is appended to it as a
            :class:`~wrra.perception.detections.SensorFrame` (``None``: not recorded).
    """

    def __init__(
        self,
        config: WorldConfig,
        geometry: StaticGeometry,
        false_classes: tuple[str, ...],
        *,
        full: bool = False,
    ) -> None:
        self.config = config
        self.full = full
        self.log: list[SensorFrame] | None = None
        self.geometry = geometry
        self.false_classes = false_classes
        c = config
        n = c.laser_beams
        self.laser_angles = (
            np.zeros(1) if n == 1 else np.linspace(-c.laser_fov_rad / 2, c.laser_fov_rad / 2, n)
        )
        self.cam_offsets = np.array(c.object_camera_offsets_rad, dtype=float)
        # Camera axes in the robot frame (2, C) and laser beams in the robot frame (n, 2).
        self.cam_axes = np.array([np.cos(self.cam_offsets), np.sin(self.cam_offsets)])
        # Object cameras then the door camera: axes (2, C + 1), cos(half fov), range.
        self.axes = np.concatenate([self.cam_axes, [[1.0], [0.0]]], axis=1)
        self.axis_cos = np.array(
            [math.cos(c.object_camera_fov_rad / 2)] * len(self.cam_offsets)
            + [math.cos(c.door_camera_fov_rad / 2)]
        )
        self.axis_range = np.array(
            [c.object_camera_range_m] * len(self.cam_offsets) + [c.door_camera_range_m]
        )
        self.beam_local = (
            np.stack([np.cos(self.laser_angles), np.sin(self.laser_angles)], axis=1)
            * c.laser_range_m
        )
        # Forward-looking beams and their directions, for the LLC's corridor check.
        self.forward = np.flatnonzero(np.abs(self.laser_angles) < math.pi / 2)
        self.forward_cos = np.cos(self.laser_angles[self.forward])
        self.forward_sin = np.sin(self.laser_angles[self.forward])
        self.corridor_half = c.robot_radius_m + c.clearance_m
        self.object_centers = [(float(o.pose[0]), float(o.pose[1])) for o in geometry.objects]
        self.cam_names = camera_names(c.object_camera_offsets_rad)
        self.obj_half_fov = c.object_camera_fov_rad / 2.0
        self.obj_cos = math.cos(self.obj_half_fov)
        self.door_cos = math.cos(c.door_camera_fov_rad / 2.0)
        self.noisy_detection = c.detection_probability < 1.0
        self._here: tuple[float, float, str] | None = None
        self._clear: np.ndarray | None = None
        self._indices: dict[str, _ViewIndex] = {}
        self.noisy_values = c.range_noise_m > 0 or c.bearing_noise_rad > 0
        self.noisy_odometry = (
            c.odometer_noise_m > 0 or c.odometer_noise_rad > 0 or c.odometer_turn_noise_rad > 0
        )
        # A frame reads the same at the same pose only when nothing is random.
        self.deterministic = not (
            self.noisy_detection
            or self.noisy_values
            or c.false_detection_rate > 0
            or c.laser_noise_m > 0
        )
        # Odometry: the true pose it last integrated to and its reading there.
        self._odom_true: tuple[float, float, float] | None = None
        self._odom_reading = Pose(0.0, 0.0, 0.0)
        self._odom_noise = (c.odometer_noise_m, c.odometer_noise_rad, c.odometer_turn_noise_rad)
        # The last camera frame: (x, y, th, room, objects, doors) for reuse.
        self._last_frame: tuple | None = None
        self._full_views: dict[str, RoomView] = {}
        self.laser_range = c.laser_range_m

    # -- frames ----------------------------------------------------------------

    def read(
        self,
        view: RoomView,
        x: float,
        y: float,
        th: float,
        rng: np.random.Generator,
        *,
        laser: bool,
        objects: bool,
        doors: bool,
        false_ids: list[int],
    ) -> Frame:
        """Read the requested sensors at pose ``(x, y, th)``.

        ``view`` narrows the boxes and objects a ray from here can meet (ignored with
        ``full=True``). ``false_ids`` is a one-element counter of false detections so
        far (their ids are ``false<n>``); it is incremented in place.
        """
        stamp = self._advance_odometry(x, y, th, rng)
        reuse = self._reusable(view.room, x, y, th) if (objects or doors) else None
        if reuse is not None:
            # Standing still without noise: the cameras would read the same frame.
            laser_out = self._read(view, x, y, th, rng, laser, False, False, false_ids).laser
            frame = Frame(
                _restamp(reuse[0], stamp) if objects else None,
                _restamp(reuse[1], stamp) if doors else None,
                laser_out,
            )
        else:
            if self.full:
                view = self._full_view(view)
            frame = self._read(view, x, y, th, rng, laser, objects, doors, false_ids, stamp)
            if objects and doors and self.deterministic and not self.full:
                self._last_frame = (x, y, th, view.room, frame.objects, frame.doors)
        if self.log is not None:
            self.log.append(
                SensorFrame(
                    stamp,
                    frame.objects,
                    frame.doors,
                    None if frame.laser is None else frame.laser.copy(),
                    self.laser_angles if frame.laser is not None else None,
                    self.laser_range,
                )
            )
        return frame

    def _reusable(self, room: str, x: float, y: float, th: float) -> tuple | None:
        last = self._last_frame
        if last is None or self.full or not self.deterministic or last[3] != room:
            return None
        if abs(last[0] - x) > SKIP_TOLERANCE_M or abs(last[1] - y) > SKIP_TOLERANCE_M:
            return None
        if abs(wrap_angle(last[2] - th)) > SKIP_TOLERANCE_RAD:
            return None
        return last[4], last[5]

    def _full_view(self, view: RoomView) -> RoomView:
        """``view`` with every box of the house and every object of the house local."""
        full = self._full_views.get(view.room)
        if full is not None:
            return full
        geo = self.geometry
        boxes: Boxes = geo.boxes
        points = geo.object_points
        owner = geo.object_point_owner
        full = RoomView(
            room=view.room,
            rect=view.rect,
            local=boxes,
            reach=boxes,
            points=points,
            point_owner=owner,
            point_local=np.ones(len(points), dtype=bool),
            point_column=np.array([boxes.column[int(k)] for k in owner], dtype=np.int64),
            doors=view.doors,
            door_points=view.door_points,
            door_point_owner=view.door_point_owner,
            object_boxes=view.object_boxes,
            targets=np.ascontiguousarray(np.concatenate([points, view.door_points])),
        )
        self._full_views[view.room] = full
        return full

    def _read(
        self,
        view: RoomView,
        x: float,
        y: float,
        th: float,
        rng: np.random.Generator,
        laser: bool,
        objects: bool,
        doors: bool,
        false_ids: list[int],
        stamp: Pose | None = None,
    ) -> Frame:
        c = self.config
        vi = self._index(view)
        if self.full or (x, y, view.room) != self._here:
            # Sight lines depend on the position only: they are kept while the robot
            # turns in place (``_clear``, cast when a camera first needs them).
            self._here = (x, y, view.room)
            self._clear = None
        cams = (objects or doors) and len(view.targets) > 0
        # Laser beams and sight lines go through the compiled slab tests of
        # :mod:`wrra.envs.raycast`: first against the room's own walls and furniture,
        # then, for the beams that left the room and the sight lines to other rooms'
        # objects, against every box the room can reach.
        ct, st = math.cos(th), math.sin(th)
        local, reach = view.local, view.reach
        laser_out = None
        if laser:
            beams = self.beam_local @ np.array(((ct, st), (-st, ct)))
            laser_out = laser_hits(
                local.cast,
                reach.cast,
                x,
                y,
                beams,
                vi.padded_center,
                vi.padded_half,
            )
            if c.laser_noise_m > 0:
                # Only a return carries range noise: a beam that hit nothing reads
                # the full range, as a scanner reports no return (noise there would
                # put phantom obstacles just short of the range).
                hit = laser_out < 1.0
                laser_out *= c.laser_range_m
                noise = rng.normal(0.0, c.laser_noise_m, len(beams))
                noisy = np.clip(laser_out + noise, 0.0, c.laser_range_m)
                laser_out = np.where(hit, noisy, laser_out)
            else:
                laser_out *= c.laser_range_m
        groups = None
        if cams:
            if self._clear is None:
                self._clear = sight_clear(
                    local.cast,
                    local.n_walls,
                    reach.cast,
                    x,
                    y,
                    view.targets,
                    vi.local,
                    vi.local_col,
                    vi.n_points,
                    vi.far,
                    vi.far_col,
                    vi.far_always,
                    vi.openings,
                    vi.rect,
                )
            # Per object (its footprint points are consecutive) and per door (its
            # markers): which cameras see any of its points. Columns: the object
            # cameras, then the door camera.
            groups = camera_groups(
                view.targets,
                x,
                y,
                ct,
                st,
                self.axes,
                self.axis_cos,
                self.axis_range,
                self._clear,
                vi.group_starts,
            )
        n_obj = len(vi.obj_starts)
        obj_out: tuple[ObjectDetection, ...] | None = None
        if objects:
            seen: dict[int, int] = {}
            if groups is not None and n_obj:
                per_obj = groups[:n_obj, :-1]
                rows = _any_rows(per_obj).nonzero()[0]
                if len(rows):
                    # An object is reported by the first camera that sees it.
                    seen = dict(
                        zip(
                            vi.obj_owner[rows].tolist(),
                            per_obj[rows].argmax(axis=1).tolist(),
                            strict=True,
                        )
                    )
            obj_out = self._object_detections(seen, x, y, th, rng, false_ids, stamp)
        door_out: tuple[DoorDetection, ...] | None = None
        if doors:
            visible: list[int] = []
            if groups is not None and vi.n_door_points:
                visible = vi.door_owner[groups[n_obj:, -1].nonzero()[0]].tolist()
            door_out = self._door_detections(view, visible, x, y, th, rng, stamp)
        return Frame(obj_out, door_out, laser_out)

    def _index(self, view: RoomView) -> _ViewIndex:
        """The static index arrays of ``view`` (built once per room)."""
        vi = self._indices.get(view.room)
        if vi is None or vi.view is not view:
            # Shared by every suite of this geometry (a new world per episode).
            shared = _VIEW_INDICES.setdefault(self.geometry, {})
            key = (view.room, self.full)
            vi = shared.get(key)
            if vi is None or vi.view is not view:
                vi = shared[key] = _ViewIndex.build(view, self.geometry, local_only=self.full)
            self._indices[view.room] = vi
        return vi

    # -- odometry --------------------------------------------------------------

    def odometer(self, x: float, y: float, th: float, rng: np.random.Generator) -> Pose:
        """The odometer's reading after the robot moved to true pose ``(x, y, th)``.

        Without odometry noise it is the true pose. With it, each motion since the
        last reading is measured in the robot frame with a random-walk error: the
        forward and sideways parts get Gaussian errors of standard deviation
        ``odometer_noise_m * sqrt(d)`` for ``d`` metres driven, the turn one of
        ``sqrt((odometer_noise_rad**2) * d + (odometer_turn_noise_rad**2) * |dθ|)``.
        Splitting a motion into more readings does not change the error's spread.
        """
        return self._advance_odometry(x, y, th, rng)

    def _advance_odometry(self, x: float, y: float, th: float, rng: np.random.Generator) -> Pose:
        last = self._odom_true
        self._odom_true = (x, y, th)
        if last is None or not self.noisy_odometry:
            self._odom_reading = Pose(x, y, (th + _PI) % TWO_PI - _PI)
            return self._odom_reading
        px, py, pth = last
        dx, dy = x - px, y - py
        dth = (th - pth + _PI) % TWO_PI - _PI
        dist = math.hypot(dx, dy)
        if dist < 1e-12 and abs(dth) < 1e-12:
            return self._odom_reading
        cp, sp = math.cos(pth), math.sin(pth)
        fwd, side = cp * dx + sp * dy, -sp * dx + cp * dy
        # ``rng.normal(0.0, sd)`` is ``0.0 + sd * rng.standard_normal()`` in numpy,
        # bit for bit and draw for draw; the standard draw skips its argument checks.
        normal = rng.standard_normal
        noise_m, noise_rad, turn_rad = self._odom_noise
        if noise_m > 0 and dist > 0:
            sd = noise_m * math.sqrt(dist)
            fwd += 0.0 + sd * normal()
            side += 0.0 + sd * normal()
        var_th = noise_rad**2 * dist + turn_rad**2 * abs(dth)
        if var_th > 0:
            dth += 0.0 + math.sqrt(var_th) * normal()
        r = self._odom_reading
        rt = r.theta
        cr, sr = math.cos(rt), math.sin(rt)
        self._odom_reading = Pose(
            r.x + cr * fwd - sr * side,
            r.y + sr * fwd + cr * side,
            (rt + dth + _PI) % TWO_PI - _PI,
        )
        return self._odom_reading

    def state(self) -> tuple:
        """The odometer's integration state (restore it with :meth:`restore`)."""
        return (self._odom_true, self._odom_reading)

    def restore(self, state: tuple) -> None:
        """Continue integrating odometry from a :meth:`state` taken earlier."""
        self._odom_true, self._odom_reading = state

    # -- detections ------------------------------------------------------------

    def _noisy(self, rng: np.random.Generator, bearing: float, rng_m: float) -> tuple[float, float]:
        c = self.config
        if c.bearing_noise_rad > 0:
            bearing += 0.0 + c.bearing_noise_rad * rng.standard_normal()
        if c.range_noise_m > 0:
            rng_m = max(0.0, rng_m + (0.0 + c.range_noise_m * rng.standard_normal()))
        return wrap_angle(bearing), rng_m

    def _object_detections(
        self,
        seen: dict[int, int],
        x: float,
        y: float,
        th: float,
        rng: np.random.Generator,
        false_ids: list[int],
        stamp: Pose | None,
    ) -> tuple[ObjectDetection, ...]:
        c = self.config
        geo = self.geometry
        out = []
        for k in sorted(seen):
            o = geo.objects[k]
            if self.noisy_detection and rng.random() >= c.detection_probability:
                continue
            ox, oy = self.object_centers[k]
            b = wrap_angle(math.atan2(oy - y, ox - x) - th)
            r = math.hypot(ox - x, oy - y)
            if self.noisy_values:
                b, r = self._noisy(rng, b, r)
            out.append(ObjectDetection(o.id, o.object_class, b, r, self.cam_names[seen[k]], stamp))
        if c.false_detection_rate > 0 and self.false_classes:
            for _ in range(int(rng.poisson(c.false_detection_rate))):
                cam = int(rng.integers(len(self.cam_offsets)))
                cls = self.false_classes[int(rng.integers(len(self.false_classes)))]
                b = float(
                    self.cam_offsets[cam] + rng.uniform(-self.obj_half_fov, self.obj_half_fov)
                )
                r = float(rng.uniform(0.5, c.object_camera_range_m))
                false_ids[0] += 1
                b = wrap_angle(b)
                out.append(
                    ObjectDetection(f"false{false_ids[0]}", cls, b, r, self.cam_names[cam], stamp)
                )
        return tuple(out)

    def _door_detections(
        self,
        view: RoomView,
        visible: list[int],
        x: float,
        y: float,
        th: float,
        rng: np.random.Generator,
        stamp: Pose | None,
    ) -> tuple[DoorDetection, ...]:
        c = self.config
        out = []
        for k in visible:
            if self.noisy_detection and rng.random() >= c.detection_probability:
                continue
            did = view.doors[k]
            door = self.geometry.doors[did]
            dx, dy = door.center
            b = wrap_angle(math.atan2(dy - y, dx - x) - th)
            r = math.hypot(dx - x, dy - y)
            # The marker faces into the robot's side of the wall (it is in sight).
            nx, ny = door.normals[0]
            if nx * (x - dx) + ny * (y - dy) < 0:
                nx, ny = -nx, -ny
            facing = math.atan2(ny, nx) - th
            if self.noisy_values:
                b, r = self._noisy(rng, b, r)
                if c.bearing_noise_rad > 0:
                    facing += 0.0 + c.bearing_noise_rad * rng.standard_normal()
            facing = wrap_angle(facing)
            out.append(DoorDetection(did, b, r, facing, door.width, stamp))
        return tuple(out)


@dataclass(frozen=True, eq=False)
class _ViewIndex:
    """Index arrays of one room view that a frame needs, fixed by the static geometry.

    ``local``/``far``: positions in ``view.points`` of this room's and of other rooms'
    object points, with the column of each owner's box in ``view.local``
    (``local_col``) / ``view.reach`` (``far_col``). ``obj_starts``/``door_starts``
    start each object's (door's) run of consecutive points; ``group_starts`` are
    both, as rows of ``view.targets``. ``openings``: the parts of the room's boundary
    that no wall covers, as segments ``(ax, ay, bx, by)`` widened by a margin;
    ``far_always``: far points whose object's box reaches into the room (always
    cast); ``rect``: the room's rectangle ``(x0, y0, x1, y1)``.
    """

    view: RoomView
    n_points: int
    n_door_points: int
    local: np.ndarray
    local_col: np.ndarray
    far: np.ndarray
    far_col: np.ndarray
    far_always: np.ndarray
    obj_starts: np.ndarray
    obj_owner: np.ndarray
    door_starts: np.ndarray
    door_owner: np.ndarray
    group_starts: np.ndarray
    openings: np.ndarray
    rect: np.ndarray
    padded_center: np.ndarray
    padded_half: np.ndarray

    @classmethod
    def build(cls, view: RoomView, geo: StaticGeometry, *, local_only: bool) -> _ViewIndex:
        n_points, n_doors = len(view.points), len(view.door_points)
        is_local = np.ones(n_points, dtype=bool) if local_only else view.point_local
        local = np.flatnonzero(is_local)
        far = np.flatnonzero(~is_local)
        r = view.rect
        owners = view.point_owner[far].tolist()
        meets = {k: _box_meets_rect(geo.objects[k], r) for k in set(owners)}  # per object
        far_always = np.array([meets[k] for k in owners], dtype=bool)
        owner = view.point_owner
        obj_starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]]) if n_points else owner
        downer = view.door_point_owner
        door_starts = np.flatnonzero(np.r_[True, downer[1:] != downer[:-1]]) if n_doors else downer
        if len(set(owner[obj_starts].tolist())) != len(obj_starts):
            raise ValueError(f"room {view.room!r}: an object's points are not consecutive")
        pad = geo.wall_radius + 1e-6
        openings = () if local_only else _openings(r, geo)
        return cls(
            view=view,
            n_points=n_points,
            n_door_points=n_doors,
            local=local,
            local_col=view.point_column[local],
            far=far,
            far_col=view.point_column[far],
            far_always=far_always,
            obj_starts=obj_starts,
            obj_owner=owner[obj_starts],
            door_starts=door_starts,
            door_owner=downer[door_starts],
            group_starts=np.concatenate([obj_starts, n_points + door_starts]).astype(np.int64),
            openings=np.array(openings, dtype=float).reshape(-1, 4),
            rect=np.array((r.x0, r.y0, r.x1, r.y1)),
            padded_center=np.array(((r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2)),
            padded_half=np.array(((r.x1 - r.x0) / 2 + pad, (r.y1 - r.y0) / 2 + pad)),
        )


#: The view indices of each static geometry, per (room, full sensing).
_VIEW_INDICES: weakref.WeakKeyDictionary[StaticGeometry, dict[tuple[str, bool], _ViewIndex]] = (
    weakref.WeakKeyDictionary()
)


def _box_meets_rect(obj: HouseObject, r: Rect) -> bool:
    """Whether an object's footprint box (its bounding box) reaches into the closed
    rectangle ``r``: a conservative test, since it only decides what is cast."""
    xs, ys = zip(*obj.corners(), strict=True)
    return min(xs) <= r.x1 and max(xs) >= r.x0 and min(ys) <= r.y1 and max(ys) >= r.y0


def _openings(
    r: Rect, geo: StaticGeometry
) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
    """The parts of ``r``'s boundary that no wall box covers along the edge's line,
    each widened by :data:`_OPENING_MARGIN_M` at both ends."""
    rad, walls = geo.wall_radius, geo.walls
    out = []
    # (edge at constant x?, the edge's coordinate, its extent along the edge)
    for vertical, at, a, b in (
        (True, r.x0, r.y0, r.y1),
        (True, r.x1, r.y0, r.y1),
        (False, r.y0, r.x0, r.x1),
        (False, r.y1, r.x0, r.x1),
    ):
        fixed = (walls[:, 0], walls[:, 2]) if vertical else (walls[:, 1], walls[:, 3])
        run = (walls[:, 1], walls[:, 3]) if vertical else (walls[:, 0], walls[:, 2])
        on = (np.abs(fixed[0] - at) < 1e-9) & (np.abs(fixed[1] - at) < 1e-9)
        covered = sorted(
            (min(p, q) - rad, max(p, q) + rad)
            for p, q in zip(run[0][on].tolist(), run[1][on].tolist(), strict=True)
        )
        gaps, start = [], a
        for c0, c1 in covered:
            if c0 > start:
                gaps.append((start, min(c0, b)))
            start = max(start, c1)
        if start < b:
            gaps.append((start, b))
        m = _OPENING_MARGIN_M
        for lo, hi in gaps:
            if hi <= lo:
                continue
            if vertical:
                out.append(((at, lo - m), (at, hi + m)))
            else:
                out.append(((lo - m, at), (hi + m, at)))
    return tuple(out)


#: A row-wise ``any`` without ``ndarray.any``'s Python wrapper.
_any_rows = functools.partial(np.logical_or.reduce, axis=1)


def _restamp(detections: tuple | None, stamp: Pose) -> tuple | None:
    """The detections of a reused frame with the new frame's odometer stamp."""
    if detections is None:
        return None
    return tuple(replace(d, origin=stamp) for d in detections)
