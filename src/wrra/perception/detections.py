"""Typed sensor records: what the robot's cameras, odometer and laser report.

These are the interface between the simulated world (``wrra.envs``) and perception.
They hold no physics, so perception is tested with hand-made records.
Bearings are in radians relative to the robot's heading (counter-clockwise
positive, in ``[-pi, pi)``); ranges in metres from the robot's centre.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "BehaviorResult",
    "DoorDetection",
    "ObjectDetection",
    "Outcome",
    "Percept",
    "Pose",
    "SensorFrame",
]


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose: position in metres and heading in radians."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True, slots=True)
class ObjectDetection:
    """One object seen by a semantic object camera.

    ``origin`` is the odometer's pose when the frame was taken (``None`` in
    hand-made records: perception then uses its current pose estimate). It does not
    take part in equality.
    """

    object_id: str
    object_class: str
    bearing: float
    range: float
    camera: str = "object"
    origin: Pose | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class DoorDetection:
    """One door marker seen by the door camera.

    Markers are mounted on the room side of each door frame, like the paper's QR
    codes, so the camera reads the markers of the doors of the room it is in. A
    marker encodes its door's id and gap width; the camera also measures which way
    the marker faces (``facing``: the bearing, in the robot frame, of the marker's
    normal, which points into the robot's room). ``width`` and ``facing`` are
    ``None`` in hand-made records that do not give them. ``origin`` is the odometer's
    pose when the frame was taken (not part of equality).
    """

    door_id: str
    bearing: float
    range: float
    facing: float | None = None
    width: float | None = None
    origin: Pose | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True, eq=False)
class Percept:
    """Everything the sensors report at one instant.

    ``at_door`` names the door the robot stands in front of and faces (close enough
    to see the adjacent place through it), else ``None``. ``laser`` holds the range of
    each beam in metres, beams evenly spread over the scanner's field of view.
    """

    objects: tuple[ObjectDetection, ...]
    doors: tuple[DoorDetection, ...]
    pose: Pose
    at_door: str | None = None
    laser: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def door_ids(self) -> tuple[str, ...]:
        """The ids of the doors seen, sorted."""
        return tuple(sorted({d.door_id for d in self.doors}))


@dataclass(frozen=True, slots=True, eq=False)
class SensorFrame:
    """The sensors read at one instant during a behavior, in the order they were read.

    ``origin`` is the odometer's pose at that instant; ``objects`` / ``doors`` /
    ``laser`` are ``None`` for a sensor that was not due. ``laser_angles`` holds each
    beam's bearing in the robot frame (radians), ``laser_range`` the scanner's
    largest range (a beam reading it hit nothing).
    """

    origin: Pose
    objects: tuple[ObjectDetection, ...] | None = None
    doors: tuple[DoorDetection, ...] | None = None
    laser: np.ndarray | None = None
    laser_angles: np.ndarray | None = None
    laser_range: float = 0.0


class Outcome(enum.Enum):
    """How a behavior ended."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"
    TIMED_OUT = "timed_out"


@dataclass(frozen=True, slots=True, eq=False)
class BehaviorResult:
    """The result of running one behavior in the world.

    ``objects_seen`` lists each object (first detection, by id) seen since the last
    door crossing within this behavior, or since its start when no door was crossed;
    ``objects_seen_before_crossing`` the ones seen before that crossing.
    ``crossed_door`` is the door whose gap the robot passed through, if any.
    ``doors_seen`` lists the doors the door camera has seen in the room the robot is in
    since it entered that room (during this behavior or before), sorted. ``percept``
    is the sensor reading when the behavior ended. ``failure`` names why a behavior
    did not succeed (``"blocked"``, ``"timeout"``, ...), ``None`` when it did.
    ``path_length`` is the distance driven as the robot's pose estimate measures it.
    """

    outcome: Outcome
    ticks: int
    seconds: float
    path_length: float
    objects_seen: tuple[ObjectDetection, ...]
    percept: Percept
    crossed_door: str | None = None
    objects_seen_before_crossing: tuple[ObjectDetection, ...] = ()
    doors_seen: tuple[str, ...] = ()
    message: str = ""
    failure: str | None = None

    @property
    def succeeded(self) -> bool:
        return self.outcome is Outcome.SUCCEEDED
