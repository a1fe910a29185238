"""The robot's sensors: two semantic object cameras, a door camera, a laser scanner
and an odometer, computed against the static geometry with numpy.

All rays of one frame (laser beams, lines of sight to object footprint points and to
door markers) go through one vectorized slab test (:func:`wrra.envs.geometry.hit_times`).
Object cameras report every object in line of sight, whichever room it is in: walls
and furniture occlude, door gaps do not. Nothing here reads which room an object or
the robot is in; the room views of :class:`~wrra.envs.geometry.RoomView` only narrow
the boxes a ray can meet, and ``SensorSuite(..., full=True)`` casts every ray against
every box of the house instead (the reference the fast path is tested against).

The odometer integrates the true motion with a random-walk error (its reading
drifts, like wheel odometry: position error grows with the square root of the
distance driven, heading error with the distance driven and the angle turned).
Every detection is stamped with the odometer's reading of its frame (``origin``).

Every random draw (missed and false detections, noise, odometry error) comes from
the world's generator, and none is made when the corresponding noise is off, so the
noise-free default consumes no randomness.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wrra.angles import wrap_angle
from wrra.envs.config import WorldConfig
from wrra.envs.geometry import Boxes, RoomView, StaticGeometry, hit_times
from wrra.perception.detections import DoorDetection, ObjectDetection, Pose, SensorFrame

__all__ = ["Frame", "SensorSuite", "camera_names"]

#: A camera frame is reused while the pose moved less than this (metres, radians)
#: since the last one; only without noise, where a new frame would read the same.
SKIP_TOLERANCE_M = 1e-6
SKIP_TOLERANCE_RAD = 1e-6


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
        self._rel = self._fov_min = self._in_range = np.zeros((0, 0))
        self._point_clear = np.zeros(0, dtype=np.int8)
        self._door_clear = np.zeros(0, dtype=np.int8)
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
        origin = np.array((x, y))
        if self.full or (x, y, view.room) != self._here:
            # What depends on the position only is kept while the robot turns in place:
            # offsets to the targets, field-of-view thresholds, and each sight line,
            # computed when first needed (1 clear, 0 hidden, -1 not yet known).
            self._here = (x, y, view.room)
            self._point_clear = np.full(len(view.points), -1, dtype=np.int8)
            self._door_clear = np.full(len(view.door_points), -1, dtype=np.int8)
            rel = view.targets - origin
            dist = np.hypot(rel[:, 0], rel[:, 1])[:, None]
            self._rel, self._fov_min, self._in_range = (
                rel,
                dist * self.axis_cos,
                dist <= self.axis_range,
            )
        # Pass 1 against the room's own walls and furniture: laser beams, sight lines to
        # this room's objects and to its door markers. Pass 2 against every reachable
        # box: the beams that left the room and sight lines to other rooms' objects.
        ct, st = math.cos(th), math.sin(th)
        rays1: list[np.ndarray] = []
        beams = None
        n_laser = 0
        if laser:
            beams = self.beam_local @ np.array(((ct, st), (-st, ct)))
            rays1.append(beams)
            n_laser = len(beams)
        in_view = cam = rel = loc = far = door_view = door_todo = None
        n_points = len(view.points)
        if (objects and n_points) or (doors and len(view.door_points)):
            # One pass over the object footprint points and door markers: columns are
            # the object cameras, then the door camera.
            rel = self._rel
            axes = np.array(((ct, -st), (st, ct))) @ self.axes
            infov = (rel @ axes >= self._fov_min) & self._in_range
            if objects and n_points:
                obj_fov = infov[:n_points, :-1]
                in_view = np.flatnonzero(obj_fov.any(axis=1))
                cam = np.argmax(obj_fov, axis=1)
                todo = in_view[self._point_clear[in_view] < 0]
                is_local = view.point_local[todo]
                loc, far = todo[is_local], todo[~is_local]
                rays1.append(rel[loc])
            if doors and len(view.door_points):
                door_view = np.flatnonzero(infov[n_points:, -1])
                door_todo = door_view[self._door_clear[door_view] < 0]
                rays1.append(rel[n_points + door_todo])
        rays = np.concatenate(rays1) if len(rays1) > 1 else rays1[0] if rays1 else np.zeros((0, 2))
        tt = hit_times(view.local, origin, rays)

        laser_out = None
        n_escaped = 0
        rays2: list[np.ndarray] = []
        if beams is not None:
            laser_out = tt[:n_laser].min(axis=1, initial=1.0)
            # A beam counts as stopped in pass 1 only if it stopped inside the room:
            # a wall box of this room may run on past it, behind another room's box.
            hx = x + laser_out * beams[:, 0]
            hy = y + laser_out * beams[:, 1]
            r = view.rect
            pad = self.geometry.wall_radius + 1e-6
            inside = (
                (hx >= r.x0 - pad) & (hx <= r.x1 + pad) & (hy >= r.y0 - pad) & (hy <= r.y1 + pad)
            )
            escaped = np.flatnonzero((laser_out >= 1.0) | ~inside)
            n_escaped = len(escaped)
            rays2.append(beams[escaped])
        if far is not None and len(far):
            rays2.append(rel[far])
        n2 = sum(len(r) for r in rays2)
        tt2 = hit_times(view.reach, origin, np.concatenate(rays2)) if n2 else np.ones((0, 0))
        if laser_out is not None:
            if n_escaped:
                laser_out[escaped] = tt2[:n_escaped].min(axis=1, initial=1.0)
            laser_out = laser_out * c.laser_range_m
            if c.laser_noise_m > 0:
                noise = rng.normal(0.0, c.laser_noise_m, n_laser)
                laser_out = np.clip(laser_out + noise, 0.0, c.laser_range_m)
        obj_out: tuple[ObjectDetection, ...] | None = None
        row = n_laser
        if objects:
            seen: dict[int, int] = {}
            if in_view is not None:
                for sub, sel, start in ((tt, loc, row), (tt2, far, n_escaped)):
                    if len(sel):
                        # A footprint point lies inside its own box: it is in sight
                        # when that box is the first one its sight line enters.
                        first = sub[start : start + len(sel)].argmin(axis=1)
                        self._point_clear[sel] = first == view.point_column[sel]
                row += len(loc)
                clear = in_view[self._point_clear[in_view] == 1]
                owners = view.point_owner[clear].tolist()
                for owner, k in zip(owners, cam[clear].tolist(), strict=True):
                    seen[owner] = min(seen.get(owner, k), k)
            obj_out = self._object_detections(seen, x, y, th, rng, false_ids, stamp)
        door_out: tuple[DoorDetection, ...] | None = None
        if doors:
            visible: list[int] = []
            if door_view is not None:
                if len(door_todo):
                    # Only walls hide a door marker.
                    block = tt[row : row + len(door_todo), : view.local.n_walls]
                    self._door_clear[door_todo] = block.min(axis=1, initial=1.0) >= 1.0
                clear = door_view[self._door_clear[door_view] == 1]
                visible = sorted(set(view.door_point_owner[clear].tolist()))
            door_out = self._door_detections(view, visible, x, y, th, rng, stamp)
        return Frame(obj_out, door_out, laser_out)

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
            self._odom_reading = Pose(x, y, wrap_angle(th))
            return self._odom_reading
        px, py, pth = last
        dx, dy = x - px, y - py
        dth = wrap_angle(th - pth)
        dist = math.hypot(dx, dy)
        if dist < 1e-12 and abs(dth) < 1e-12:
            return self._odom_reading
        c = self.config
        cp, sp = math.cos(pth), math.sin(pth)
        fwd, side = cp * dx + sp * dy, -sp * dx + cp * dy
        if c.odometer_noise_m > 0 and dist > 0:
            sd = c.odometer_noise_m * math.sqrt(dist)
            fwd += float(rng.normal(0.0, sd))
            side += float(rng.normal(0.0, sd))
        var_th = c.odometer_noise_rad**2 * dist + c.odometer_turn_noise_rad**2 * abs(dth)
        if var_th > 0:
            dth += float(rng.normal(0.0, math.sqrt(var_th)))
        r = self._odom_reading
        cr, sr = math.cos(r.theta), math.sin(r.theta)
        self._odom_reading = Pose(
            r.x + cr * fwd - sr * side,
            r.y + sr * fwd + cr * side,
            wrap_angle(r.theta + dth),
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
            bearing += float(rng.normal(0.0, c.bearing_noise_rad))
        if c.range_noise_m > 0:
            rng_m = max(0.0, rng_m + float(rng.normal(0.0, c.range_noise_m)))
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
                    facing += float(rng.normal(0.0, c.bearing_noise_rad))
            facing = wrap_angle(facing)
            out.append(DoorDetection(did, b, r, facing, door.width, stamp))
        return tuple(out)


def _restamp(detections: tuple | None, stamp: Pose) -> tuple | None:
    """The detections of a reused frame with the new frame's odometer stamp."""
    if detections is None:
        return None
    return tuple(replace(d, origin=stamp) for d in detections)
