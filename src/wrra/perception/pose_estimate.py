"""The robot's pose estimate: odometry, corrected when a door marker is seen again
and, for the heading, by the walls in every laser scan.

Door markers are the landmarks (the paper's QR codes): the first sighting of a door
places it in the map from the current estimate; every later sighting compares where
the marker is seen with where the map has it and splits the disagreement between the
estimate and the marker. The gains are scalar Kalman gains per quantity (position,
heading): the estimate's variance grows with the odometry's random walk and shrinks
at each correction; a marker is placed with the estimate's variance plus its
sighting's (a door glimpsed from 4 m away under bearing noise may be half a metre
off) and is refined by each closer look, so a poor first sighting does not drag the
estimate after it. A sighting that disagrees beyond its noise is not used (cross-
correlations between the estimate and the markers are not tracked: this is not a
full EKF-SLAM). The map frame is the odometry frame at the start of the episode.

Walls run along two perpendicular directions in every house, and a laser scan sees
them (:mod:`wrra.perception.wall_heading`): their direction in the first scans, while
the heading is still exact, is kept, and each later scan that sees straight walls
corrects the heading toward it with the same kind of gain. Door markers alone are
too few for this: a full turn in place under strong turn noise bends the heading by
several degrees, and a room may have one door.

A real robot's localisation runs continuously, not between tasks: heading drift
over one long behavior (a search turning many times) would otherwise bend the map
the planner draws from the laser. :meth:`PoseEstimator.observe_frame` folds one
sensor frame (odometer stamp, then the door markers in view) as soon as it is read;
:class:`FrameLog` calls it for every frame the sensors log, and perception later
reads each frame's pose from the same call, so a frame is never folded twice.

Without odometry noise the estimate is the odometry reading, exactly.

>>> est = PoseEstimator(odometer_noise_m=0.02, bearing_noise_rad=0.01)
>>> est.reset(Pose(0.0, 0.0, 0.0))
Pose(x=0.0, y=0.0, theta=0.0)
>>> est.observe_door(DoorDetection("d1", bearing=0.0, range=3.0, facing=math.pi))
Pose(x=0.0, y=0.0, theta=0.0)
>>> est.landmark("d1").position
(3.0, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wrra.angles import wrap_angle
from wrra.perception.detections import DoorDetection, Pose, SensorFrame
from wrra.perception.wall_heading import fold, wall_direction

__all__ = ["FACE_GATE_CHI2", "GATE_CHI2", "DoorLandmark", "FrameLog", "PoseEstimator"]

#: A door sighting whose squared disagreement with the map's position exceeds this
#: many times its variance is not used: the 99.7 % point of a chi-square with two
#: degrees of freedom.
GATE_CHI2 = 11.6
#: The same for the face's direction (one degree of freedom: three sigma).
FACE_GATE_CHI2 = 9.0


@dataclass(frozen=True, slots=True)
class DoorLandmark:
    """A door marker's place in the map.

    Attributes:
        id: The door id the marker encodes.
        position: The door's centre in the map frame (metres).
        normals: Map-frame directions (radians) of the marker faces seen so far, one
            per side of the wall (each points into the room it was seen from).
        width: The gap width the marker encodes (metres), ``None`` if unknown.
        variance: Variance (m², per axis) of ``position``: the estimate's when the
            door was placed plus that sighting's own, shrunk by every later sighting.
        face_variances: Variance (rad²) of each of ``normals``, in the same order
            (missing entries count as 0).
    """

    id: str
    position: tuple[float, float]
    normals: tuple[float, ...]
    width: float | None
    variance: float
    face_variances: tuple[float, ...] = ()

    @property
    def wall_direction(self) -> float | None:
        """The wall's direction (radians, modulo pi) or ``None`` with no face seen."""
        return None if not self.normals else wrap_angle(self.normals[0] + math.pi / 2)

    def face_variance(self, k: int) -> float:
        """The variance (rad²) of face ``k``."""
        return self.face_variances[k] if k < len(self.face_variances) else 0.0


class PoseEstimator:
    """Odometry dead reckoning with door-marker corrections.

    Args:
        odometer_noise_m: The odometer's position drift per sqrt(metre) driven.
        odometer_noise_rad: Its heading drift per sqrt(metre) driven.
        odometer_turn_noise_rad: Its heading drift per sqrt(radian) turned.
        range_noise_m: Standard deviation of a marker's range.
        bearing_noise_rad: Standard deviation of a marker's bearing and facing.
        laser_noise_m: Standard deviation of a laser range.
        wall_heading: Correct the heading by the walls in the laser scans.
    """

    def __init__(
        self,
        *,
        odometer_noise_m: float = 0.0,
        odometer_noise_rad: float = 0.0,
        odometer_turn_noise_rad: float = 0.0,
        range_noise_m: float = 0.0,
        bearing_noise_rad: float = 0.0,
        laser_noise_m: float = 0.0,
        wall_heading: bool = True,
    ) -> None:
        for name, value in (
            ("odometer_noise_m", odometer_noise_m),
            ("odometer_noise_rad", odometer_noise_rad),
            ("odometer_turn_noise_rad", odometer_turn_noise_rad),
            ("range_noise_m", range_noise_m),
            ("bearing_noise_rad", bearing_noise_rad),
            ("laser_noise_m", laser_noise_m),
        ):
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"PoseEstimator: {name} must be a number >= 0, got {value!r}")
        self.odometer_noise_m = odometer_noise_m
        self.odometer_noise_rad = odometer_noise_rad
        self.odometer_turn_noise_rad = odometer_turn_noise_rad
        self.range_noise_m = range_noise_m
        self.bearing_noise_rad = bearing_noise_rad
        self.laser_noise_m = laser_noise_m
        self.wall_heading = wall_heading
        self.exact = (
            odometer_noise_m == 0 and odometer_noise_rad == 0 and (odometer_turn_noise_rad == 0)
        )
        self.reset(Pose(0.0, 0.0, 0.0))

    @classmethod
    def from_config(cls, config: object) -> PoseEstimator:
        """An estimator tuned to a world config's odometry and camera noise."""
        return cls(
            odometer_noise_m=config.odometer_noise_m,  # type: ignore[attr-defined]
            odometer_noise_rad=config.odometer_noise_rad,  # type: ignore[attr-defined]
            odometer_turn_noise_rad=config.odometer_turn_noise_rad,  # type: ignore[attr-defined]
            range_noise_m=config.range_noise_m,  # type: ignore[attr-defined]
            bearing_noise_rad=config.bearing_noise_rad,  # type: ignore[attr-defined]
            laser_noise_m=config.laser_noise_m,  # type: ignore[attr-defined]
        )

    # -- state --------------------------------------------------------------------

    def reset(self, odometry: Pose) -> Pose:
        """Start a new episode: the map frame is the odometry frame, no landmarks."""
        self._odom = odometry
        # The estimate is the odometry reading moved by this rigid correction.
        self._dx = self._dy = self._dth = 0.0
        self._var_xy = 0.0
        self._var_th = 0.0
        self._landmarks: dict[str, DoorLandmark] = {}
        # The walls' direction modulo a quarter turn, and its variance (None: no scan
        # has shown straight walls yet).
        self._walls: float | None = None
        self._walls_var = 0.0
        # id(frame) -> (frame, its pose): the frame is kept so that its id is not reused.
        self._frames: dict[int, tuple[SensorFrame, Pose]] = {}
        self._pose = odometry
        return self._pose

    @property
    def pose(self) -> Pose:
        """The current estimate in the map frame."""
        return self._pose

    @property
    def variance(self) -> tuple[float, float]:
        """The estimate's position (m²) and heading (rad²) variance."""
        return (self._var_xy, self._var_th)

    def landmark(self, door_id: str) -> DoorLandmark | None:
        """The map entry of a door marker seen before, else ``None``."""
        return self._landmarks.get(door_id)

    @property
    def landmarks(self) -> dict[str, DoorLandmark]:
        """Every door placed so far, by id (a copy)."""
        return dict(self._landmarks)

    def state(self) -> tuple:
        """Everything the estimator holds (for copying an episode)."""
        return (
            self._odom,
            self._dx,
            self._dy,
            self._dth,
            self._var_xy,
            self._var_th,
            dict(self._landmarks),
            self._pose,
            self._walls,
            self._walls_var,
        )

    # -- prediction and correction -------------------------------------------------

    def to_map(self, odometry: Pose) -> Pose:
        """An odometry reading expressed in the map frame with the current correction."""
        if self.exact:
            return odometry
        c, s = math.cos(self._dth), math.sin(self._dth)
        return Pose(
            c * odometry.x - s * odometry.y + self._dx,
            s * odometry.x + c * odometry.y + self._dy,
            wrap_angle(odometry.theta + self._dth),
        )

    def predict(self, odometry: Pose) -> Pose:
        """Move with a new odometry reading; the estimate's variance grows."""
        prev = self._odom
        self._odom = odometry
        dist = math.hypot(odometry.x - prev.x, odometry.y - prev.y)
        turn = abs(wrap_angle(odometry.theta - prev.theta))
        self._var_xy += self.odometer_noise_m**2 * dist
        self._var_th += self.odometer_noise_rad**2 * dist + self.odometer_turn_noise_rad**2 * turn
        # A heading error also moves the position as the robot drives on.
        self._var_xy += self._var_th * dist * dist / 3.0
        self._pose = self.to_map(odometry)
        return self._pose

    def observe_frame(self, frame: SensorFrame) -> Pose:
        """Fold one sensor frame: move with its odometer stamp, then correct with each
        door marker it holds; returns the estimate at that frame.

        A frame is folded once: a later call with the same frame returns the pose of
        the first, until :meth:`forget_frames`.
        """
        done = self._frames.get(id(frame))
        if done is not None and done[0] is frame:
            return done[1]
        pose = self.predict(frame.origin) if frame.origin is not None else self._pose
        if frame.laser is not None and frame.laser_angles is not None:
            pose = self.observe_scan(frame.laser_angles, frame.laser, frame.laser_range)
        for door in frame.doors or ():
            pose = self.observe_door(door)
        self._frames[id(frame)] = (frame, pose)
        return pose

    def observe_scan(self, angles: np.ndarray, ranges: np.ndarray, max_range: float) -> Pose:
        """Correct the heading by the walls in one laser scan; returns the estimate.

        The first scans that show straight walls give their direction (while the
        heading's variance is small, mostly they); every later one splits the
        disagreement between the heading and that direction by their variances. A
        disagreement beyond three standard deviations (a view of rotated furniture)
        is not used.
        """
        if self.exact or not self.wall_heading:
            return self._pose
        p = self._pose
        seen = wall_direction(angles, ranges, max_range, p.theta, self.laser_noise_m)
        if seen is None:
            return p
        if self._walls is None:
            self._walls, self._walls_var = seen.offset, seen.variance + self._var_th
            return p
        # The heading is too large by e where the walls look turned by e.
        e = fold(seen.offset - self._walls)
        total = self._var_th + self._walls_var + seen.variance
        if e * e > 9.0 * total:
            return p
        k_heading, k_walls = self._var_th / total, self._walls_var / total
        self._walls = fold(self._walls + k_walls * e)
        self._walls_var *= 1.0 - k_walls
        self._var_th *= 1.0 - k_heading
        self._set_estimate(Pose(p.x, p.y, p.theta - k_heading * e))
        return self._pose

    def forget_frames(self) -> None:
        """Drop the record of folded frames (perception has read their poses)."""
        self._frames = {}

    def door_position(self, door: DoorDetection, pose: Pose | None = None) -> tuple[float, float]:
        """Where a door detection puts the door centre, seen from ``pose`` (default:
        the current estimate)."""
        p = self._pose if pose is None else pose
        a = p.theta + door.bearing
        return (p.x + door.range * math.cos(a), p.y + door.range * math.sin(a))

    def observe_door(self, door: DoorDetection) -> Pose:
        """Place a door marker seen for the first time, or correct the estimate with
        one seen before; returns the estimate.

        A marker is placed with the variance of the estimate plus that of the
        sighting (range noise along the line of sight, bearing noise across it), so a
        door first glimpsed from afar is not trusted like one seen close up. A later
        sighting splits its disagreement with the map between the estimate and the
        marker by their variances (the face's direction corrects the heading the same
        way), and one beyond :data:`GATE_CHI2` (:data:`FACE_GATE_CHI2`) is not used:
        it disagrees with both by more than their noise explains.
        """
        p = self._pose
        seen = self.door_position(door)
        facing = None if door.facing is None else wrap_angle(p.theta + door.facing)
        mark = self._landmarks.get(door.door_id)
        r_var = self.range_noise_m**2 + (door.range * self.bearing_noise_rad) ** 2
        f_var = self.bearing_noise_rad**2
        if mark is None:
            self._landmarks[door.door_id] = DoorLandmark(
                door.door_id,
                seen,
                () if facing is None else (facing,),
                door.width,
                self._var_xy + r_var,
                () if facing is None else (self._var_th + f_var,),
            )
            return p
        x, y, th = p.x, p.y, p.theta
        normals, face_vars = (
            list(mark.normals),
            [mark.face_variance(k) for k in range(len(mark.normals))],
        )
        k_face = None if facing is None else _closest_index(mark.normals, facing)
        # Heading first, from the marker's face (it fixes the wall's direction).
        if k_face is not None:
            e = wrap_angle(normals[k_face] - facing)  # the heading is short by e
            var_th = 0.0 if self.exact else self._var_th
            total = var_th + face_vars[k_face] + f_var
            if total > 0 and e * e <= FACE_GATE_CHI2 * total:
                k_head, k_mark = var_th / total, face_vars[k_face] / total
                th = wrap_angle(th + k_head * e)
                normals[k_face] = wrap_angle(normals[k_face] - k_mark * e)
                face_vars[k_face] *= 1.0 - k_mark
                if not self.exact:
                    self._var_th *= 1.0 - k_head
                a = th + door.bearing
                seen = (x + door.range * math.cos(a), y + door.range * math.sin(a))
        position, variance = mark.position, mark.variance
        var_xy = 0.0 if self.exact else self._var_xy
        total = var_xy + variance + r_var
        nx, ny = position[0] - seen[0], position[1] - seen[1]
        if total > 0 and nx * nx + ny * ny <= GATE_CHI2 * total:
            k_pose, k_mark = var_xy / total, variance / total
            x, y = x + k_pose * nx, y + k_pose * ny
            position = (position[0] - k_mark * nx, position[1] - k_mark * ny)
            variance *= 1.0 - k_mark
            if not self.exact:
                self._var_xy *= 1.0 - k_pose
        if facing is not None and k_face is None:  # the wall's other side
            normals.append(facing)
            face_vars.append(self._var_th + f_var)
        self._landmarks[mark.id] = DoorLandmark(
            mark.id, position, tuple(normals), mark.width, variance, tuple(face_vars)
        )
        if not self.exact and (x, y, th) != (p.x, p.y, p.theta):
            self._set_estimate(Pose(x, y, th))
        return self._pose

    def _set_estimate(self, pose: Pose) -> None:
        """Make ``pose`` the estimate for the current odometry reading."""
        o = self._odom
        self._dth = wrap_angle(pose.theta - o.theta)
        c, s = math.cos(self._dth), math.sin(self._dth)
        self._dx = pose.x - (c * o.x - s * o.y)
        self._dy = pose.y - (s * o.x + c * o.y)
        self._pose = Pose(pose.x, pose.y, wrap_angle(pose.theta))


def _closest_index(normals: tuple[float, ...], facing: float) -> int | None:
    """The index of the stored face within 90 degrees of ``facing`` (the same side)."""
    for k, n in enumerate(normals):
        if abs(wrap_angle(n - facing)) < math.pi / 2:
            return k
    return None


class FrameLog(list):
    """A sensor log that folds every frame into a pose estimate as it is logged.

    Hand it to the sensors as their log: the estimate (and so a pose source reading
    it, e.g. the behaviors' ``EstimatedPose``) is corrected at each door marker in
    view while a behavior runs, not only once it has ended.

    >>> est = PoseEstimator(odometer_noise_m=0.02)
    >>> log = FrameLog(est)
    >>> log.append(SensorFrame(Pose(1.0, 0.0, 0.0)))
    >>> est.pose
    Pose(x=1.0, y=0.0, theta=0.0)
    """

    def __init__(self, estimator: PoseEstimator) -> None:
        super().__init__()
        self.estimator = estimator

    def append(self, frame: SensorFrame) -> None:
        super().append(frame)
        self.estimator.observe_frame(frame)

    def __reduce__(self) -> tuple:
        # A copy is a plain record of the frames: folding them again while unpickling
        # would move the copied estimate twice.
        return (list, (list(self),))
