"""The robot's public interface: what the behaviors may use of the simulated world.

The behaviors (:mod:`wrra.envs.hlc`, :mod:`wrra.envs.llc`, :mod:`wrra.envs.costmap`)
see the world only through :class:`Robot`: sensor readings (odometer, laser scan,
camera detections), a velocity command and one control tick. They never read the
layout, the room the robot truly is in or its true pose; where the robot is comes
from a :data:`PoseSource` handed in by whoever runs them (:class:`OdometerPose` by
default), so a better estimator plugs in without touching the behaviors.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from wrra.envs.config import WorldConfig
from wrra.perception.detections import DoorDetection, ObjectDetection, Percept, Pose

__all__ = ["EstimatedPose", "MapCorrection", "OdometerPose", "PoseSource", "Robot"]

#: Where the robot believes it is now: called once per control tick by the behaviors.
PoseSource = Callable[[], Pose]


class Robot(Protocol):
    """The sensors and the drive of the robot, as the behaviors use them."""

    @property
    def config(self) -> WorldConfig:
        """The robot's parameters (speed and acceleration limits, sensor geometry)."""
        ...

    @property
    def total_ticks(self) -> int:
        """Control ticks since the robot was switched on (its clock)."""
        ...

    @property
    def odometer(self) -> Pose:
        """The latest odometer reading."""
        ...

    @property
    def laser(self) -> np.ndarray:
        """The latest laser scan: one range in metres per beam (read only)."""
        ...

    @property
    def laser_angles(self) -> np.ndarray:
        """Each beam's bearing in radians relative to the heading."""
        ...

    @property
    def laser_scans(self) -> int:
        """How many laser scans were taken so far (a new scan increments it)."""
        ...

    @property
    def objects(self) -> tuple[ObjectDetection, ...]:
        """The object cameras' latest detections."""
        ...

    @property
    def doors(self) -> tuple[DoorDetection, ...]:
        """The door camera's latest detections."""
        ...

    @property
    def velocity(self) -> tuple[float, float]:
        """The forward speed and turning rate the drive is executing now."""
        ...

    def at_door(self) -> str | None:
        """The door marker the robot stands in front of and faces, if any."""
        ...

    def tick(self, v: float, w: float) -> bool:
        """Command ``(v, w)`` for one control tick; True when a sensor frame came in."""
        ...

    def sense(self) -> Percept:
        """Read every sensor now."""
        ...


class MapCorrection(Protocol):
    """What :class:`EstimatedPose` needs of a pose estimate."""

    def to_map(self, odometry: Pose) -> Pose:
        """``odometry`` in the map frame."""
        ...


class OdometerPose:
    """The pose source that trusts the odometer: exact when odometry is noise-free.

    Args:
        robot: The robot whose odometer is read.
    """

    __slots__ = ("robot",)

    def __init__(self, robot: Robot) -> None:
        self.robot = robot

    def __call__(self) -> Pose:
        return self.robot.odometer

    def __getstate__(self) -> Robot:
        return self.robot

    def __setstate__(self, state: Robot) -> None:
        self.robot = state


class EstimatedPose:
    """The pose source that reads the odometer through a pose estimate's correction.

    ``estimate.to_map(odometry)`` maps an odometry reading into the map frame with the
    correction the last door-marker sighting gave (the identity while nothing corrected
    it), so the behaviors steer by the same pose perception places detections with.

    Args:
        robot: The robot whose odometer is read.
        estimate: Anything with ``to_map(Pose) -> Pose``, e.g.
            :class:`wrra.perception.PoseEstimator`.
    """

    __slots__ = ("estimate", "robot")

    def __init__(self, robot: Robot, estimate: MapCorrection) -> None:
        self.robot = robot
        self.estimate = estimate

    def __call__(self) -> Pose:
        return self.estimate.to_map(self.robot.odometer)

    def __getstate__(self) -> tuple[Robot, MapCorrection]:
        return self.robot, self.estimate

    def __setstate__(self, state: tuple[Robot, MapCorrection]) -> None:
        self.robot, self.estimate = state
