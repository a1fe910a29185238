"""The world's parameters: one frozen, validated value with physical units.

Time step choice: the control tick is ``dt_s = 0.05`` s (20 Hz) with one physics
sub-step. At the robot's top speed (0.6 m/s) the disc moves 3 cm per step, a tenth of
the 0.30 m between its centre and a wall's centre line on contact, so contacts are
found long before the body could cross a 0.10 m wall. The drive is a kinematic
control body pulling the robot through a pivot joint and a gear joint of bounded
force and torque (pymunk's way for top-down vehicles), so the contact solver weighs
every commanded velocity against the walls before positions are integrated. One
physics step per tick is enough: sub-steps would refine only contacts, which the solver
already finds several steps ahead (the wall-pushing and no-tunnelling tests hold at this
step), and each sub-step costs one more bare step in every tick. 20 Hz is also the rate
ROS move_base runs its controller at by default (``controller_frequency``). When
``substeps`` is raised, ``wrra bench world`` counts the bare steps of all of them.

The cameras run at 10/3 Hz (every 6th tick): turning at 1.5 rad/s moves the view
0.45 rad per frame, so every direction stays in the cameras' 70° (1.22 rad) and 90°
fields of view for at least two frames. The laser runs at 5/3 Hz (every 12th tick,
with every other camera frame): the LLC subtracts the distance driven since the last
scan from the free distance it measured, and the HLC's plans already keep clear of
what the laser saw, so the scan only guards against what the plan did not foresee.
See ``wrra bench world`` for what a tick and a behavior cost against a bare step.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from wrra.envs.dimensions import (
    DOOR_FRONT_DISTANCE,
    PASS_DISTANCE,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.errors import ConfigError

__all__ = ["NOISE_PRESETS", "WorldConfig"]

_POSITIVE = "> 0"
_NONNEG = ">= 0"
_PROB = "in [0, 1]"
_ANGLE = "in (0, 2*pi]"


@dataclass(frozen=True)
class WorldConfig:
    """All parameters of the simulated house world (SI units: m, s, rad, kg).

    >>> WorldConfig().replace(laser_beams=31).laser_beams
    31
    >>> WorldConfig.from_dict({"laser_beam": 31})
    Traceback (most recent call last):
    ...
    wrra.errors.ConfigError: WorldConfig: unknown field 'laser_beam' (did you mean 'laser_beams'?)
    """

    # -- physics -------------------------------------------------------------
    dt_s: float = 0.05
    """Control tick in seconds: the LLC issues one velocity command per tick."""
    substeps: int = 1
    """Physics sub-steps per tick (each ``dt_s / substeps`` seconds)."""
    solver_iterations: int = 10
    """Iterations of pymunk's contact solver per step."""
    collision_slop_m: float = 0.002
    """Overlap in metres that pymunk tolerates before pushing shapes apart."""

    # -- robot ---------------------------------------------------------------
    robot_radius_m: float = ROBOT_RADIUS
    """Radius of the disc-shaped wheeled base in metres."""
    robot_mass_kg: float = 20.0
    """Mass of the base in kilograms."""
    max_linear_speed_mps: float = 0.6
    """Largest forward speed in m/s (unicycle: no sideways motion)."""
    max_angular_speed_radps: float = 1.5
    """Largest turning rate in rad/s."""
    max_linear_accel_mps2: float = 1.0
    """Largest change of forward speed in m/s²."""
    max_angular_accel_radps2: float = 4.0
    """Largest change of turning rate in rad/s²."""
    drive_max_force_n: float = 400.0
    """Largest force in newtons the drive exerts to reach the commanded velocity (the
    pivot joint from the kinematic control body): what the robot pushes obstacles with."""
    drive_max_torque_nm: float = 50.0
    """Largest torque in newton metres the drive exerts to reach the turning rate (the
    gear joint from the control body)."""

    # -- house ---------------------------------------------------------------
    wall_thickness_m: float = WALL_THICKNESS
    """Wall thickness in metres; walls are segments of radius half this, centred on
    the room rectangles' edges."""

    # -- object cameras --------------------------------------------------------
    object_camera_offsets_rad: tuple[float, ...] = (0.35, -0.35)
    """Heading offset in radians of each semantic object camera (one per entry)."""
    object_camera_fov_rad: float = math.radians(70.0)
    """Full field of view of each object camera in radians."""
    object_camera_range_m: float = 6.0
    """Farthest object centre an object camera reports, in metres."""
    object_camera_rate_hz: float = 10.0 / 3.0
    """Object camera frames per simulated second (rounded to whole ticks)."""

    # -- door camera -----------------------------------------------------------
    door_camera_fov_rad: float = math.radians(90.0)
    """Full field of view of the door camera in radians, centred on the heading."""
    door_camera_range_m: float = 8.0
    """Farthest door centre the door camera reports, in metres."""
    door_camera_rate_hz: float = 10.0 / 3.0
    """Door camera frames per simulated second (rounded to whole ticks)."""

    # -- laser and odometer ----------------------------------------------------
    laser_beams: int = 45
    """Number of laser beams, evenly spread over the field of view."""
    laser_fov_rad: float = math.pi
    """Full field of view of the laser scanner in radians, centred on the heading."""
    laser_range_m: float = 5.0
    """Largest range in metres the laser reports (beams that hit nothing read this)."""
    laser_rate_hz: float = 5.0 / 3.0
    """Laser scans per simulated second (rounded to whole ticks)."""
    odometer_rate_hz: float = 20.0
    """Odometer readings per simulated second (rounded to whole ticks); the wheel
    encoders are read every control tick, so the pose estimate is never a tick old."""

    # -- noise (all zero / perfect by default; see ``WorldConfig.preset``) -------
    detection_probability: float = 1.0
    """Probability that a camera reports a visible object or door in one frame."""
    false_detection_rate: float = 0.0
    """Expected number of false object detections per object-camera frame (Poisson)."""
    false_detection_classes: tuple[str, ...] = ()
    """Object classes a false detection draws from; empty means the knowledge base's
    object classes (or, without one, the layout's)."""
    range_noise_m: float = 0.0
    """Standard deviation in metres of the range of each camera detection."""
    bearing_noise_rad: float = 0.0
    """Standard deviation in radians of the bearing of each camera detection (and of
    the direction a door marker faces)."""
    laser_noise_m: float = 0.0
    """Standard deviation in metres of each laser range that hit something (a beam
    that hit nothing reads ``laser_range_m``, exactly)."""
    odometer_noise_m: float = 0.0
    """Odometry position drift: standard deviation in metres of the forward and the
    sideways error of each motion, per square root of the metres driven (a random
    walk: after ``d`` metres the error's spread is ``sqrt(d)`` times this)."""
    odometer_noise_rad: float = 0.0
    """Odometry heading drift from driving: standard deviation in radians per square
    root of the metres driven."""
    odometer_turn_noise_rad: float = 0.0
    """Odometry heading drift from turning: standard deviation in radians per square
    root of the radians turned."""

    # -- behaviors (HLC) and control (LLC) -------------------------------------
    door_front_m: float = DOOR_FRONT_DISTANCE
    """Distance in metres of a door's front point from its centre, into the room."""
    pass_depth_m: float = PASS_DISTANCE
    """Distance in metres beyond the door centre where passing a door ends."""
    at_door_distance_m: float = 0.25
    """The robot is at a door when its centre is this close (metres) to the front."""
    at_door_heading_rad: float = 0.35
    """... and its heading is within this angle (radians) of facing the door centre."""
    large_room_m: float = 4.0
    """exploration() also visits the centre of rooms with a side longer than this (m)."""
    clearance_m: float = PASSAGE_CLEARANCE
    """Margin in metres the planner keeps between the robot's disc and obstacles."""
    goal_tolerance_m: float = 0.05
    """A drive ends when the robot's centre is this close (metres) to its goal."""
    heading_tolerance_rad: float = 0.03
    """A turn ends when the heading is this close (radians) to its goal."""
    stop_distance_m: float = 0.10
    """The LLC stops when the laser sees an obstacle this close (metres) ahead of the
    disc's edge in its path."""
    slow_distance_m: float = 0.6
    """The LLC slows down linearly from this free distance (metres) ahead."""
    stuck_s: float = 2.0
    """A drive stalls after this many seconds without 2 cm of progress."""
    recovery_attempts: int = 3
    """Recoveries (back off, rotate in place, replan) a stalled drive tries before the
    behavior fails as ``blocked``."""
    recovery_back_off_m: float = 0.2
    """How far in metres the robot backs off when a drive stalls."""
    find_door_max_ticks: int = 1200
    """Tick limit of findDoor()."""
    go_to_door_max_ticks: int = 800
    """Tick limit of goToDoor(d)."""
    pass_door_max_ticks: int = 300
    """Tick limit of goToNextPlace(p) (passing a door)."""
    explore_max_ticks: int = 1200
    """Tick limit of exploration()."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _BOOL_FIELDS:
                if not isinstance(value, bool):
                    raise ConfigError(
                        f"WorldConfig.{f.name}: expected true or false, got {value!r}"
                    )
                continue
            if f.name in _TUPLE_FIELDS:
                if isinstance(value, list):
                    value = tuple(value)
                    object.__setattr__(self, f.name, value)
                _check_tuple(f.name, value)
                continue
            rule = _RULES[f.name]
            if f.type == "int" or f.type is int:
                if not isinstance(value, int) or isinstance(value, bool):
                    raise ConfigError(f"WorldConfig.{f.name}: expected an integer, got {value!r}")
            elif not isinstance(value, int | float) or isinstance(value, bool):
                raise ConfigError(f"WorldConfig.{f.name}: expected a number, got {value!r}")
            if not math.isfinite(value) or not _ok(rule, value):
                raise ConfigError(f"WorldConfig.{f.name}: expected a value {rule}, got {value!r}")
        tick_hz = 1.0 / self.dt_s
        for name in _RATE_FIELDS:
            rate = getattr(self, name)
            if rate > tick_hz * (1 + 1e-9):
                raise ConfigError(
                    f"WorldConfig.{name}: {rate} Hz is faster than the control tick "
                    f"({tick_hz:g} Hz = 1 / dt_s)"
                )
        if self.slow_distance_m <= self.stop_distance_m:
            raise ConfigError(
                "WorldConfig.slow_distance_m: must be larger than stop_distance_m "
                f"({self.slow_distance_m} <= {self.stop_distance_m})"
            )

    # -- construction ----------------------------------------------------------

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> WorldConfig:
        """Build a config from a mapping of field overrides; unknown keys are errors."""
        if not isinstance(d, Mapping):
            raise ConfigError(f"WorldConfig: expected a mapping of fields, got {type(d).__name__}")
        _check_names(d)
        return cls(**dict(d))

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> WorldConfig:
        """A named sensor-noise setting, optionally with some fields changed.

        ``"ideal"``: perfect sensors (the defaults). ``"realistic"``: the paper's
        robot (a Pioneer 2DX with wheel odometry and a SICK-class laser, semantic
        cameras that read QR codes through a Kinect-class RGB-D camera).
        ``"hard"``: every noise several times worse. Each number and its source is
        in :data:`NOISE_PRESETS`.

        >>> WorldConfig.preset("realistic").detection_probability
        0.9
        >>> WorldConfig.preset("noisy")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        wrra.errors.ConfigError: WorldConfig.preset: unknown preset 'noisy' (presets: ...)

        Raises:
            ConfigError: unknown preset name or override field, or an invalid value.
        """
        if not isinstance(name, str) or name not in NOISE_PRESETS:
            raise ConfigError(
                f"WorldConfig.preset: unknown preset {name!r} "
                f"(presets: {', '.join(sorted(NOISE_PRESETS))})"
            )
        values = {field: value for field, (value, _source) in NOISE_PRESETS[name].items()}
        _check_names(overrides)
        values.update(overrides)
        return cls(**values)

    def replace(self, **changes: Any) -> WorldConfig:
        """A copy with some fields changed, validated like a new config."""
        _check_names(changes)
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (tuples stay tuples)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    # -- derived values --------------------------------------------------------

    def period_ticks(self, rate_hz: float) -> int:
        """Ticks between two frames of a sensor running at ``rate_hz``."""
        return max(1, round(1.0 / (rate_hz * self.dt_s)))

    @property
    def wall_radius_m(self) -> float:
        """The radius of the wall segments (half the thickness)."""
        return self.wall_thickness_m / 2.0


_TUPLE_FIELDS = ("object_camera_offsets_rad", "false_detection_classes")
_BOOL_FIELDS: tuple[str, ...] = ()
_RATE_FIELDS = ("object_camera_rate_hz", "door_camera_rate_hz", "laser_rate_hz", "odometer_rate_hz")
_RULES: dict[str, str] = {
    "dt_s": _POSITIVE,
    "substeps": ">= 1",
    "solver_iterations": ">= 1",
    "collision_slop_m": _NONNEG,
    "robot_radius_m": _POSITIVE,
    "robot_mass_kg": _POSITIVE,
    "max_linear_speed_mps": _POSITIVE,
    "max_angular_speed_radps": _POSITIVE,
    "max_linear_accel_mps2": _POSITIVE,
    "max_angular_accel_radps2": _POSITIVE,
    "drive_max_force_n": _POSITIVE,
    "drive_max_torque_nm": _POSITIVE,
    "wall_thickness_m": _POSITIVE,
    "object_camera_fov_rad": _ANGLE,
    "object_camera_range_m": _POSITIVE,
    "object_camera_rate_hz": _POSITIVE,
    "door_camera_fov_rad": _ANGLE,
    "door_camera_range_m": _POSITIVE,
    "door_camera_rate_hz": _POSITIVE,
    "laser_beams": ">= 1",
    "laser_fov_rad": _ANGLE,
    "laser_range_m": _POSITIVE,
    "laser_rate_hz": _POSITIVE,
    "odometer_rate_hz": _POSITIVE,
    "detection_probability": _PROB,
    "false_detection_rate": _NONNEG,
    "range_noise_m": _NONNEG,
    "bearing_noise_rad": _NONNEG,
    "laser_noise_m": _NONNEG,
    "odometer_noise_m": _NONNEG,
    "odometer_noise_rad": _NONNEG,
    "odometer_turn_noise_rad": _NONNEG,
    "door_front_m": _POSITIVE,
    "pass_depth_m": _POSITIVE,
    "at_door_distance_m": _POSITIVE,
    "at_door_heading_rad": _POSITIVE,
    "large_room_m": _POSITIVE,
    "clearance_m": _NONNEG,
    "goal_tolerance_m": _POSITIVE,
    "heading_tolerance_rad": _POSITIVE,
    "stop_distance_m": _NONNEG,
    "slow_distance_m": _POSITIVE,
    "stuck_s": _POSITIVE,
    "recovery_attempts": _NONNEG,
    "recovery_back_off_m": _NONNEG,
    "find_door_max_ticks": ">= 1",
    "go_to_door_max_ticks": ">= 1",
    "pass_door_max_ticks": ">= 1",
    "explore_max_ticks": ">= 1",
}


def _ok(rule: str, value: float) -> bool:
    if rule == _POSITIVE:
        return value > 0
    if rule == _NONNEG:
        return value >= 0
    if rule == ">= 1":
        return value >= 1
    if rule == _PROB:
        return 0.0 <= value <= 1.0
    if rule == _ANGLE:
        return 0.0 < value <= 2.0 * math.pi + 1e-12
    raise AssertionError(rule)  # pragma: no cover


def _check_tuple(name: str, value: object) -> None:
    if not isinstance(value, tuple):
        raise ConfigError(f"WorldConfig.{name}: expected a tuple, got {value!r}")
    if name == "object_camera_offsets_rad":
        if not value:
            raise ConfigError(f"WorldConfig.{name}: expected at least one camera")
        for i, x in enumerate(value):
            if (
                not isinstance(x, int | float)
                or isinstance(x, bool)
                or not -math.pi <= x <= math.pi
            ):
                raise ConfigError(
                    f"WorldConfig.{name}[{i}]: expected a number in [-pi, pi], got {x!r}"
                )
    else:
        for i, x in enumerate(value):
            if not isinstance(x, str) or not x:
                raise ConfigError(f"WorldConfig.{name}[{i}]: expected a class name, got {x!r}")


def _check_names(d: Mapping[str, Any]) -> None:
    import difflib

    known = [f.name for f in fields(WorldConfig)]
    for key in d:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(f"WorldConfig: unknown field {key!r}{hint}")


#: The named noise settings of :meth:`WorldConfig.preset`: for each preset, each
#: noise field's value and where it comes from. Fields not listed keep their default.
NOISE_PRESETS: dict[str, dict[str, tuple[float, str]]] = {
    "ideal": {
        "detection_probability": (1.0, "perfect sensors: every visible marker is read"),
        "false_detection_rate": (0.0, "perfect sensors"),
        "range_noise_m": (0.0, "perfect sensors"),
        "bearing_noise_rad": (0.0, "perfect sensors"),
        "laser_noise_m": (0.0, "perfect sensors"),
        "odometer_noise_m": (0.0, "perfect sensors"),
        "odometer_noise_rad": (0.0, "perfect sensors"),
        "odometer_turn_noise_rad": (0.0, "perfect sensors"),
    },
    "realistic": {
        "detection_probability": (
            0.9,
            "the paper's semantic cameras read QR codes on objects and doors; at 1-6 m "
            "and oblique views a Kinect-class 640x480 image misses some codes per frame",
        ),
        "false_detection_rate": (
            0.01,
            "QR codes carry Reed-Solomon error correction, so a wrongly decoded code is "
            "rare: about one frame in a hundred",
        ),
        "range_noise_m": (
            0.03,
            "Kinect depth random error grows with the square of distance: a few mm at "
            "1 m to about 4 cm at 5 m (Khoshelham and Elberink 2012); 3 cm at the "
            "cameras' typical 3-4 m",
        ),
        "bearing_noise_rad": (
            0.01,
            "a code's centre located to a few pixels in a 640-pixel, 57-degree image "
            "(0.0016 rad per pixel), plus the camera's mounting",
        ),
        "laser_noise_m": (
            0.01,
            "SICK LMS200 (the Pioneer's usual scanner): 5 mm statistical error (1 sigma) "
            "in its data sheet, doubled for surfaces and mounting",
        ),
        "odometer_noise_m": (
            0.02,
            "Pioneer 2DX wheel odometry: a few centimetres of position error over a "
            "4 m UMBmark square (Borenstein and Feng 1996), 2 cm per sqrt(m)",
        ),
        "odometer_noise_rad": (
            0.01,
            "heading drift while driving straight, about half a degree per sqrt(m) (same source)",
        ),
        "odometer_turn_noise_rad": (
            0.02,
            "heading error of differential-drive turns, about a degree per radian "
            "turned (Borenstein and Feng 1996; motion-model alphas of Thrun et al., "
            "Probabilistic Robotics, 2005)",
        ),
    },
    "hard": {
        "detection_probability": (
            0.7,
            "below the 0.8 of the noisy setting measured in the perception issue: "
            "poor light, motion blur",
        ),
        "false_detection_rate": (0.1, "twice the 0.05 per frame of that setting"),
        "range_noise_m": (
            0.1,
            "that setting's 0.1 m: Kinect depth error at 6-8 m (Khoshelham and Elberink 2012)",
        ),
        "bearing_noise_rad": (0.05, "that setting's 0.05 rad: about 30 pixels of error"),
        "laser_noise_m": (
            0.03,
            "Hokuyo URG-04LX data sheet: +-30 mm up to 1 m, 3 % of the distance beyond",
        ),
        "odometer_noise_m": (0.05, "2.5 times the realistic drift: slippery floors, carpets"),
        "odometer_noise_rad": (0.03, "3 times the realistic heading drift"),
        "odometer_turn_noise_rad": (0.05, "2.5 times the realistic turn error"),
    },
}
