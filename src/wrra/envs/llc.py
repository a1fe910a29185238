"""The low-level controller (LLC): simple actions as velocity commands, tick by tick.

Simple actions: :func:`turn` (in place by an angle), :func:`drive` (through
waypoints), :func:`back_off` (straight back a little) and :func:`brake` (come to
rest). The LLC drives a unicycle on the pose estimate: it turns in place when the
goal lies far off its heading, otherwise drives forward while steering, and slows
down or stops when the latest laser scan shows an obstacle in the corridor the disc
sweeps. Every tick goes through the running behavior's :class:`Motion`, which keeps
that behavior's bookkeeping (its tick budget, distance, what it saw) and feeds the
place's :class:`~wrra.envs.costmap.LocalMap` with every new scan and door detection.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from wrra.angles import TWO_PI, wrap_angle
from wrra.envs.costmap import LocalMap
from wrra.envs.robot import PoseSource, Robot
from wrra.perception.detections import ObjectDetection, Pose

__all__ = ["Motion", "Timeout", "back_off", "brake", "drive", "turn"]

Point = tuple[float, float]
Stop = Callable[[], bool] | None

#: Intermediate waypoints count as reached this close (metres).
WAYPOINT_M = 0.1
#: Beyond this heading error (radians) the LLC turns in place before driving.
_TURN_IN_PLACE_RAD = 0.6
#: Proportional gain of the steering (rad/s per rad of heading error).
_STEER_GAIN = 3.0
#: Progress (metres) that resets a drive's stall counter.
_PROGRESS_M = 0.02
#: The laser guard ignores a hit that the disc driving straight would only graze, by
#: at most this much (metres): a wall the disc already touches at its side (after a
#: contact, in a 1 m wide room) lies a sliver inside its width for the beams just
#: ahead of the side, and counting those would stop every drive along it, even one
#: that veers away. The planner passes gaps at the robot's radius plus a sliver (a
#: door or a gap beside furniture at the narrowest width the robot can use), so the
#: guard watches the disc's own width, less this graze.
GUARD_GRAZE_M = 0.01
#: Speed (m/s) when backing off.
_BACK_OFF_SPEED = 0.2


class Timeout(Exception):
    """The behavior's tick budget ran out."""


class Motion:
    """One running behavior's motion: every tick it commands, and what it sensed.

    Args:
        robot: The robot's interface.
        pose: Where the robot believes it is.
        place: The local map of the place the robot is in.
        max_ticks: The behavior's tick budget.
    """

    def __init__(self, robot: Robot, pose: PoseSource, place: LocalMap, max_ticks: int) -> None:
        self.robot = robot
        self.pose_source = pose
        self.place = place
        self.config = robot.config
        self.max_ticks = max_ticks
        self.ticks = 0
        self.path_length = 0.0
        self.pose: Pose = pose()
        self.seen: dict[str, ObjectDetection] = {}
        self.seen_before: dict[str, ObjectDetection] = {}
        self.crossed: str | None = None
        #: The gap width each door's marker encodes, by door id (as seen so far).
        self.door_widths: dict[str, float] = {}
        #: The recovery steps taken, in order (``back_off``, ``rotate``, ``replan``,
        #: ``clear_costmap``, ``forget_blocked``).
        self.recoveries: list[str] = []
        #: The routes planned, in order (each a tuple of waypoints).
        self.routes: list[tuple[Point, ...]] = []
        #: Called after every tick (a behavior watching its pose), or ``None``.
        self.on_tick: Callable[[], None] | None = None
        c = self.config
        angles = robot.laser_angles
        forward = np.abs(angles) < math.pi / 2
        self._fwd_cos = np.cos(angles[forward])
        self._fwd_sin = np.sin(angles[forward])
        self._forward = np.flatnonzero(forward)
        #: Half width (metres) of the corridor ahead in which the laser guard stops
        #: for obstacles: the disc, less what it would only graze.
        self.corridor = c.robot_radius_m - GUARD_GRAZE_M
        self._scans = -1
        self.front_free = c.laser_range_m
        self._front_free_at = 0.0
        self.perceive()

    def tick(self, v: float, w: float) -> bool:
        """Command one tick; True when a sensor frame came in.

        Raises:
            Timeout: The tick budget is spent.
        """
        if self.ticks >= self.max_ticks:
            raise Timeout
        frame = self.robot.tick(v, w)
        self.ticks += 1
        p0, p = self.pose, self.pose_source()
        self.path_length += math.hypot(p.x - p0.x, p.y - p0.y)
        self.pose = p
        if self.on_tick is not None:
            self.on_tick()
        if frame:
            self.perceive()
        return frame

    def perceive(self) -> None:
        """Take the latest readings into the behavior's record and the place's map."""
        robot, p = self.robot, self.pose
        for det in robot.objects:
            self.seen.setdefault(det.object_id, det)
        here = (p.x, p.y, p.theta)
        for det in robot.doors:
            self.place.add_door(det.door_id, here, det.bearing, det.range, det.facing)
            if det.width is not None:
                self.door_widths[det.door_id] = det.width
        if robot.laser_scans != self._scans:
            self._scans = robot.laser_scans
            laser = robot.laser
            c = self.config
            self.place.add_scan(here, robot.laser_angles, laser, c.laser_range_m, c.laser_noise_m)
            r = laser[self._forward]
            side = np.abs(r * self._fwd_sin)
            # How far the disc drives straight before it touches a hit beside its
            # path (a hit off-centre touches the disc's rounded front later).
            reach = r * self._fwd_cos - np.sqrt(np.maximum(c.robot_radius_m**2 - side**2, 0.0))
            ahead = np.where(side < self.corridor, reach, np.inf)
            self.front_free = float(ahead.min(initial=c.laser_range_m))
            self._front_free_at = self.path_length

    def rescan(self) -> None:
        """Take the latest laser scan again (after :attr:`corridor` changed)."""
        self._scans = -1
        self.perceive()

    def free_ahead(self) -> float:
        """Free metres ahead of the disc's edge: the last scan's, less the distance
        driven since (the scan is up to one laser period old)."""
        return self.front_free - (self.path_length - self._front_free_at)

    def cross(self, door_id: str, place: LocalMap) -> None:
        """The robot passed ``door_id`` into a new place mapped by ``place``."""
        for k, det in self.seen.items():
            self.seen_before.setdefault(k, det)
        self.seen = {}
        self.crossed = door_id
        self.place = place

    def uncross(self, place: LocalMap) -> None:
        """The robot came back through the door it had passed, into ``place`` (the
        place it left): as if it had never crossed."""
        self.seen = {**self.seen_before, **self.seen}
        self.seen_before = {}
        self.crossed = None
        self.place = place


def turn(m: Motion, angle: float, stop: Stop = None) -> bool:
    """Turn in place by ``angle`` radians; True when ``stop()`` fired after a frame."""
    c = m.config
    wmax, acc, tol = c.max_angular_speed_radps, c.max_angular_accel_radps2, c.heading_tolerance_rad
    turned = 0.0
    last = m.pose.theta
    while True:
        rem = angle - turned
        if abs(rem) < tol:
            return False
        # Decelerate within the limit, settling proportionally at the end.
        w = math.copysign(min(wmax, math.sqrt(2.0 * acc * abs(rem)), 4.0 * abs(rem)), rem)
        frame = m.tick(0.0, w)
        turned += wrap_angle(m.pose.theta - last)
        last = m.pose.theta
        if frame and stop is not None and stop():
            return True


def turn_to(m: Motion, heading: float, stop: Stop = None) -> bool:
    """Turn in place to face ``heading`` (the shorter way)."""
    return turn(m, wrap_angle(heading - m.pose.theta), stop)


def full_turn(m: Motion, stop: Stop = None) -> bool:
    """Turn once around counter-clockwise."""
    return turn(m, TWO_PI, stop)


def drive(m: Motion, waypoints: tuple[Point, ...], stop: Stop = None) -> str:
    """Drive through ``waypoints``.

    Returns:
        ``"arrived"``, ``"stopped"`` (``stop()`` fired after a frame) or ``"stalled"``
        (no progress for ``stuck_s`` seconds: something blocks the way).
    """
    c = m.config
    vmax, wmax = c.max_linear_speed_mps, c.max_angular_speed_radps
    acc, wacc = c.max_linear_accel_mps2, c.max_angular_accel_radps2
    slow, halt = c.slow_distance_m, c.stop_distance_m
    stuck_ticks = max(1, round(c.stuck_s / c.dt_s))
    i, last = 0, len(waypoints) - 1
    best, idle = math.inf, 0
    while True:
        p = m.pose
        tx, ty = waypoints[i]
        dx, dy = tx - p.x, ty - p.y
        dist = math.hypot(dx, dy)
        if i < last and dist < WAYPOINT_M:
            i += 1
            best, idle = math.inf, 0
            continue
        if i == last and dist < c.goal_tolerance_m:
            return "arrived"
        err = wrap_angle(math.atan2(dy, dx) - p.theta)
        if abs(err) > _TURN_IN_PLACE_RAD:
            v = 0.0
            w = math.copysign(min(wmax, math.sqrt(2.0 * wacc * abs(err))), err)
            idle = 0
        else:
            v = vmax
            if i == last:
                # Decelerate within the limit and settle exponentially near the goal.
                v = min(v, math.sqrt(2.0 * acc * dist), 2.5 * dist)
            free = m.free_ahead()
            if free < dist + slow:
                v = min(v, vmax * min(max((free - halt) / (slow - halt), 0.0), 1.0))
            v *= math.cos(err)
            w = _STEER_GAIN * err
            if dist < best - _PROGRESS_M:
                best, idle = dist, 0
            else:
                idle += 1
                if idle > stuck_ticks:
                    return "stalled"
        if m.tick(v, w) and stop is not None and stop():
            return "stopped"


def back_off(m: Motion, distance: float) -> None:
    """Drive straight back ``distance`` metres (or until that makes no progress)."""
    c = m.config
    start = m.pose
    idle, best = 0, 0.0
    stuck_ticks = max(1, round(c.stuck_s / c.dt_s))
    while True:
        p = m.pose
        done = math.hypot(p.x - start.x, p.y - start.y)
        if done >= distance:
            break
        if done > best + 0.005:
            best, idle = done, 0
        else:
            idle += 1
            if idle > stuck_ticks:
                break
        m.tick(-_BACK_OFF_SPEED, 0.0)
    brake(m)


def brake(m: Motion) -> None:
    """Come to rest within the acceleration limits."""
    robot = m.robot
    while True:
        v, w = robot.velocity
        if abs(v) <= 1e-9 and abs(w) <= 1e-9:
            return
        m.tick(0.0, 0.0)
