"""The high-level controller (HLC): the paper's four behaviors as simple actions.

A :class:`Controller` runs behaviors on a :class:`~wrra.envs.robot.Robot` and keeps
what the robot sensed in the place it is in (a :class:`~wrra.envs.costmap.LocalMap`
of laser hits and door estimates), started afresh when it passes a door. Behaviors
(paper section 3):

* ``find_door(ignore)``: turn counter-clockwise up to a full turn, succeeding as soon
  as the door camera sees a door not yet known here and not in ``ignore``; else visit
  the place's look points and its frontier and turn there; else face the next known
  door not in ``ignore`` and fail (``no_door``).
* ``explore()``: turn a full turn; in a place whose sensed extent is longer than
  ``large_room_m``, or that goes on beyond what the laser reached, visit its look
  points and its frontier and turn again; succeed if any object was seen (else
  ``nothing_seen``).
* ``go_to_door(d)``: drive to the front of ``d`` and face it. The door's centre comes
  from the door camera, its normal from the laser hits of its wall; a door whose wall
  the laser has not seen yet is approached first.
* ``pass_door(d)``: from the front of ``d`` drive through its centre to
  ``pass_depth_m`` beyond it, facing into the next place; in a shallower place
  (the laser's depth, or a door the camera shows across the way) to its middle.

Look points are the centre of the place's sensed extent (or, in a long place, the
quarter points of its long axis); the frontier is where laser beams ended in free
space that no full turn came near, visited nearest first. A findDoor that follows one
in vain in the same place also visits, once, the edges of space that furniture hides
from the laser (``LocalMap.hidden_frontier``), as a hallway whose far part lies
behind shelves from both walls. Drives are planned on the
local costmap and recover as ROS move_base does when
progress stops: back off, rotate in place (the laser marks what it sees), mark the
spot that blocked, replan and retry, at most ``recovery_attempts`` times; only then
does the behavior fail as ``blocked``. The marked spot stays in the place's map, so
a later attempt from the same pose plans another way. No plan leaves the place: the
gaps of its known doors (the one the robot came in by, and each door whose wall the
laser has seen) are closed on its costmap, as a wall across them; only
goToNextPlace passes a door. When the costmap holds no
path, the behavior first clears it as move_base's clear-costmap recovery does
(``clear_costmap``: forget the laser hits, which odometry drift smears across door
gaps; turn once around so the laser maps the place from here; replan), once per
behavior; if the spots marked blocked still close every way, it forgets them too
(``forget_blocked``) and turns and replans once more; only then does it fail as
``no_route``. When the pose source was corrected
between two behaviors (a door marker seen again), the place's map moves with it, so
it keeps its place relative to the robot. Every failed behavior carries one of
:data:`FAILURES` in ``BehaviorResult.failure``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable

import numpy as np

from wrra.angles import wrap_angle
from wrra.envs.costmap import LETHAL_MARGIN_M, LocalMap
from wrra.envs.llc import (
    WAYPOINT_M,
    Motion,
    Timeout,
    back_off,
    brake,
    drive,
    full_turn,
    turn_to,
)
from wrra.envs.robot import OdometerPose, PoseSource, Robot
from wrra.perception.detections import BehaviorResult, Outcome, Pose

__all__ = ["FAILURES", "Controller"]

Point = tuple[float, float]

#: Why a behavior failed (``BehaviorResult.failure``).
FAILURES: dict[str, str] = {
    "timeout": "the behavior's tick limit was reached",
    "blocked": "progress stopped and every recovery (back off, rotate, replan) failed",
    "no_route": "the costmap holds no free path to the goal, even after clearing it",
    "not_visible": "the door was not seen in this place",
    "not_at_door": "goToNextPlace needs the robot at the front of the door, facing it",
    "missed": "the drive ended but the robot is not at the front of the door",
    "not_through": "the robot did not get beyond the door",
    "no_door": "findDoor saw no door that is new or not ignored",
    "nothing_seen": "exploration saw no object",
}

#: The spot marked as blocked lies this far (metres) ahead of the disc's edge.
_BLOCK_AHEAD_M = 0.1
#: A disc this close (metres) to a mapped obstacle touches it: a stall there is
#: explained by that contact, and is not marked as an unseen obstacle ahead.
_TOUCH_M = 0.03
#: The laser guard stopped the robot when this little (metres) more than its stop
#: distance is free ahead (the free distance is estimated from a scan up to one laser
#: period old).
_GUARD_SLACK_M = 0.05
#: goToDoor replans when the door's estimated front moves this far (metres).
_FRONT_MOVED_M = 0.1
#: A drive may end this far (metres) from a goal that lies inside the inflation.
_GOAL_SHIFT_M = 0.3
#: A frontier look point lies this far (metres) short of the beam end it explores.
_FRONTIER_BACK_M = 1.0
#: A survey skips a look point this close (metres) to where the robot turned around.
_LOOKED_M = 0.5
#: A survey visits at most this many frontier points.
_MAX_FRONTIER_VISITS = 6
#: ... and then at most this many points beside space hidden behind furniture.
_MAX_HIDDEN_VISITS = 3
#: Unless the door's wall was seen, goToDoor first heads this far (metres) from it.
_APPROACH_M = 2.0
#: Hits this close (metres) to a door's centre along its normal are its own wall.
_JAMB_M = 0.2
#: Door-camera frames goToDoor waits at the front for the door's marker to be read.
_MARKER_FRAMES = 6
#: findDoor turns to the door it found when it lies this close (radians) to the edge
#: of the door camera's view, or beyond.
_VIEW_MARGIN_RAD = 0.1
#: goToDoor refines its goal at most this many times.
_MAX_REFINES = 6
#: The recovery step that clears the costmap (once per behavior, before ``no_route``).
_CLEAR_COSTMAP = "clear_costmap"
#: A known door's gap is closed on the costmap this far (metres) past each jamb.
_BAR_PAST_JAMB_M = 0.1
#: Points of a door's bar lie this far apart (metres).
_BAR_STEP_M = 0.05
#: The gap width assumed for a door whose marker gave none (metres).
_BAR_WIDTH_M = 1.0
#: A door is barred again where its estimated centre moved this far (metres).
_BAR_MOVED_M = 0.1


class _Failed(Exception):
    def __init__(self, failure: str, message: str) -> None:
        super().__init__(message)
        self.failure = failure
        self.message = message


class Controller:
    """Runs the behaviors on ``robot``, steering by ``pose``.

    Args:
        robot: The robot's interface (a :class:`~wrra.envs.world.World`).
        pose: Where the robot believes it is; its odometer when ``None``.

    Attributes:
        place: The local map of the place the robot is in.
        last_motion: The last behavior's :class:`~wrra.envs.llc.Motion` (its ticks,
            distance and recovery steps), ``None`` before the first behavior.
    """

    def __init__(self, robot: Robot, pose: PoseSource | None = None) -> None:
        self.robot = robot
        self.pose = pose if pose is not None else OdometerPose(robot)
        self.place = self._new_place()
        self.last_motion: Motion | None = None
        # The doors barred in this place, with the centre each bar was drawn at.
        self._barred: dict[str, Point] = {}
        self._door_widths: dict[str, float] = {}
        Motion(robot, self.pose, self.place, 0)  # what the sensors show now

    def _new_place(self) -> LocalMap:
        c = self.robot.config
        return LocalMap(c.robot_radius_m + c.clearance_m, c.robot_radius_m + LETHAL_MARGIN_M)

    # -- behaviors -----------------------------------------------------------------

    def find_door(self, ignore: frozenset[str] = frozenset()) -> BehaviorResult:
        """findDoor(): look for a door not known in this place and not in ``ignore``.

        It first looks for a door this place has not shown yet (turning, then from
        the look points), so that repeated calls find every door of a large room;
        the second call in vain in a place looks behind its furniture too (once). If
        there is none, it turns to the next known door counter-clockwise that is not
        in ``ignore`` and reports FAILED (``no_door``).
        """
        ignore = frozenset(ignore)
        robot = self.robot
        m = self._start(robot.config.find_door_max_ticks)
        place = self.place
        known = frozenset(place.doors) | ignore

        def sees_new() -> bool:
            return any(d.door_id not in known for d in robot.doors)

        def sees_other() -> bool:
            return any(d.door_id not in ignore for d in robot.doors)

        def body() -> BehaviorResult:
            if sees_other():
                return self._finish(m, Outcome.SUCCEEDED, None, "door in view")
            # A place already searched from its look points is not searched again.
            found = False
            if not place.surveyed:
                found = self._look_around(m, sees_new) or self._survey(m, sees_new)
            elif place.no_door_failures and not place.hidden_searched:
                # A second search in vain here: look behind the furniture, once.
                place.hidden_searched = True
                found = self._search_hidden(m, sees_new)
            if found:
                brake(m)
                self._keep_in_view(m, known)
                return self._finish(m, Outcome.SUCCEEDED, None, "new door in view")
            place.surveyed = True
            # Face the next known door counter-clockwise, so that repeated calls cycle
            # through all of them in order.
            p = m.pose
            turns = []
            for did, est in sorted(place.doors.items()):
                if did not in ignore:
                    bearing = math.atan2(est.y - p.y, est.x - p.x)
                    turns.append(((bearing - p.theta) % (2 * math.pi), bearing, did))
            if turns:
                _, bearing, did = min(turns)
                turn_to(m, bearing)
                if not any(d.door_id == did for d in robot.doors):
                    # Out of the door camera's range from here: look from the look
                    # point nearest to the door instead.
                    est = place.doors[did]
                    point = min(self._look_points(m), key=lambda q: math.dist(q, est.center))
                    if _dist(m.pose, point) > 2 * robot.config.goal_tolerance_m:
                        with contextlib.suppress(_Failed):
                            self._navigate(m, point)
                        p = m.pose
                        turn_to(m, math.atan2(est.y - p.y, est.x - p.x))
            if not sees_other():
                full_turn(m, sees_other)
            brake(m)
            place.no_door_failures += 1
            if sees_other():
                return self._finish(
                    m, Outcome.FAILED, "no_door", "no new door; a known door in view"
                )
            return self._finish(m, Outcome.FAILED, "no_door", "no door found")

        return self._run(m, body)

    def explore(self) -> BehaviorResult:
        """exploration(): turn around, and visit the look points of a large place."""
        robot = self.robot
        m = self._start(robot.config.explore_max_ticks)

        def body() -> BehaviorResult:
            self._look_around(m)
            xy = (m.pose.x, m.pose.y)
            ext = self.place.extent(xy)
            reach = self._frontier_reach
            if (
                ext is not None
                and max(ext[2] - ext[0], ext[3] - ext[1]) > robot.config.large_room_m
            ) or self.place.frontier(xy, self.place.looked_from, reach) is not None:
                self._survey(m, min_step=0.5)
            brake(m)
            self.place.surveyed = True  # the same look points findDoor() would use
            result = self._finish(m, Outcome.SUCCEEDED, None, "")
            if result.objects_seen:
                return result
            return dataclasses.replace(
                result, outcome=Outcome.FAILED, failure="nothing_seen", message="no object seen"
            )

        return self._run(m, body)

    def go_to_door(self, door_id: str) -> BehaviorResult:
        """goToDoor(d): drive to the front of door ``d`` and face it."""
        robot = self.robot
        m = self._start(robot.config.go_to_door_max_ticks)
        place = self.place
        depth = robot.config.door_front_m

        approach = [True]  # head for the door first while its wall is unseen
        start = (m.pose.x, m.pose.y)

        def front() -> tuple[Point, Point, bool] | None:
            """The goal, the door's centre, and whether the goal is the front."""
            frame = _facing(place.door_frame(door_id, (m.pose.x, m.pose.y)), start)
            if frame is None:
                return None
            (cx, cy), (nx, ny) = frame
            far = _dist(m.pose, (cx, cy)) > _APPROACH_M + depth
            if place.wall_seen(door_id) or not (approach[0] and far):
                d = self._front_depth((cx, cy), (nx, ny), depth)
                return (cx + nx * d, cy + ny * d), (cx, cy), True
            # Until the laser has seen the door's wall, approach the door to see it.
            near = (cx + nx * _APPROACH_M, cy + ny * _APPROACH_M)
            return place.nearest_free(near) or near, (cx, cy), False

        def body() -> BehaviorResult:
            goal = front()
            if goal is None:
                raise _Failed("not_visible", f"door {door_id!r} is neither in view nor known here")
            for _ in range(_MAX_REFINES):
                aim, _, final = goal

                def moved(aim: Point = aim, final: bool = final) -> bool:
                    new = front()
                    if new is None:
                        return False
                    return new[2] != final or (final and math.dist(new[0], aim) > _FRONT_MOVED_M)

                try:
                    status = self._navigate(m, aim, moved)
                except _Failed:
                    if final:
                        raise
                    status = "failed"  # no way to the approach point: go to the front
                if status != "stopped":
                    if final:
                        break
                    approach[0] = False  # there, and the wall still unseen: guess
                goal = front() or goal
            centre = goal[1]
            p = m.pose
            turn_to(m, math.atan2(centre[1] - p.y, centre[0] - p.x))
            brake(m)
            if robot.at_door() == door_id:
                self._read_marker(m, door_id)
                return self._finish(m, Outcome.SUCCEEDED, None, f"at door {door_id}")
            raise _Failed("missed", f"ended away from the front of door {door_id!r}")

        return self._run(m, body)

    def pass_door(self, door_id: str) -> BehaviorResult:
        """goToNextPlace(p) through ``door_id``: from its front, into the next place."""
        robot = self.robot
        c = robot.config
        m = self._start(c.pass_door_max_ticks)
        place = self.place

        def body() -> BehaviorResult:
            if door_id not in place.doors:
                raise _Failed("not_visible", f"door {door_id!r} was not seen in this place")
            if robot.at_door() != door_id:
                raise _Failed("not_at_door", f"not at the front of door {door_id!r}")
            frame = place.door_frame(door_id, (m.pose.x, m.pose.y))
            if frame is None:  # pragma: no cover - the door is known here
                raise _Failed("not_visible", f"door {door_id!r} was not seen in this place")
            (cx, cy), (nx, ny) = frame
            # The laser saw the next place through the gap: in a shallow one (a 1 m
            # room) stop in its middle rather than at the opposite wall.
            depth = self._front_depth((cx, cy), (-nx, -ny), c.pass_depth_m)
            target = (cx - nx * depth, cy - ny * depth)
            heading = math.atan2(-ny, -nx)
            new_place = self._new_place()

            def side() -> float:
                return (m.pose.x - cx) * nx + (m.pose.y - cy) * ny

            barred = self._barred

            def watch() -> None:
                if m.crossed is None and side() < 0.0:
                    m.cross(door_id, new_place)
                    self.place = new_place
                    # The door just passed bounds the new place too.
                    self._barred = {}
                    self._door_widths.update(m.door_widths)
                    self._bar(new_place, door_id, (cx, cy), (nx, ny))
                elif m.crossed == door_id and side() > 0.0:
                    # Backed out of the gap (a jamb stopped the disc): the robot is
                    # where it started, and a pass that ends here crossed nothing.
                    m.uncross(place)
                    self.place = place
                    self._barred = barred

            def shallower() -> bool:
                return 0.5 * self._door_ahead(new_place, door_id, (cx, cy), (nx, ny)) < (
                    depth - WAYPOINT_M
                )

            m.on_tick = watch
            turn_to(m, heading)
            attempt = 0
            while True:
                # Through the door's centre, on its axis.
                way = ((cx, cy), target) if side() > 0.2 else (target,)
                status = drive(m, way, shallower)
                if status == "arrived":
                    break
                if status == "stopped":
                    # A door of the next place lies across the way, closer than the
                    # laser showed (its gap let the beams through): the place ends
                    # at that door's wall, so stop in the middle before it.
                    depth = 0.5 * self._door_ahead(new_place, door_id, (cx, cy), (nx, ny))
                    target = (cx - nx * depth, cy - ny * depth)
                    continue
                if attempt == c.recovery_attempts:
                    raise _Failed("blocked", f"could not get through door {door_id!r}")
                m.recoveries.append("back_off")
                back_off(m, c.recovery_back_off_m)
                m.recoveries.append("replan")
                attempt += 1
            turn_to(m, heading)
            brake(m)
            m.on_tick = None
            if m.crossed == door_id and side() < -c.robot_radius_m:
                return self._finish(m, Outcome.SUCCEEDED, None, f"passed {door_id}")
            raise _Failed("not_through", f"did not get through door {door_id!r}")

        return self._run(m, body)

    # -- helpers ---------------------------------------------------------------------

    def _start(self, max_ticks: int) -> Motion:
        self._follow_correction()
        m = Motion(self.robot, self.pose, self.place, max_ticks)
        self.last_motion = m
        return m

    def _follow_correction(self) -> None:
        """Move the place's map with the pose estimate when it was corrected since the
        last behavior ended (a door marker seen again): the map was drawn from the
        uncorrected estimates, and planning needs it where the robot believes it is."""
        last = self.last_motion
        if last is None:
            return
        before, after = last.pose, self.pose()
        if (before.x, before.y, before.theta) != (after.x, after.y, after.theta):
            self.place.move((before.x, before.y, before.theta), (after.x, after.y, after.theta))

    def _run(self, m: Motion, body: Callable[[], BehaviorResult]) -> BehaviorResult:
        try:
            return body()
        except Timeout:
            m.on_tick = None
            return self._finish(m, Outcome.TIMED_OUT, "timeout", "tick limit reached")
        except _Failed as failed:
            m.on_tick = None
            try:
                brake(m)
            except Timeout:
                return self._finish(m, Outcome.TIMED_OUT, "timeout", "tick limit reached")
            return self._finish(m, Outcome.FAILED, failed.failure, failed.message)

    def _finish(
        self, m: Motion, outcome: Outcome, failure: str | None, message: str
    ) -> BehaviorResult:
        percept = self.robot.sense()
        m.perceive()
        c = self.robot.config
        return BehaviorResult(
            outcome=outcome,
            ticks=m.ticks,
            seconds=m.ticks * c.dt_s,
            path_length=m.path_length,
            objects_seen=tuple(m.seen.values()),
            percept=percept,
            crossed_door=m.crossed,
            objects_seen_before_crossing=tuple(m.seen_before.values()),
            doors_seen=tuple(sorted(self.place.doors)),
            message=message,
            failure=failure,
        )

    def _navigate(self, m: Motion, goal: Point, stop: Callable[[], bool] | None = None) -> str:
        """Drive to ``goal`` on the costmap, recovering as move_base does.

        Returns ``"arrived"`` or ``"stopped"``; raises :class:`_Failed` (``no_route``
        or ``blocked``) when it cannot get there.
        """
        c = self.robot.config
        for attempt in range(c.recovery_attempts + 1):
            route = self._plan(m, goal)
            if route is None and _CLEAR_COSTMAP not in m.recoveries:
                route = self._clear_and_replan(m, goal)
            if route is None:
                raise _Failed("no_route", f"no free path to {_fmt(goal)} on the costmap")
            m.routes.append(route)
            status = drive(m, route, stop)
            if status != "stalled":
                return status
            # Something the laser does not show stopped the robot: mark it (even after
            # the last attempt, so that a later behavior goes another way). When the
            # laser guard stopped it, or the disc touches a mapped obstacle (scraping
            # along furniture in a tight passage), the obstacle is mapped already,
            # and a mark ahead could close the only passage.
            p = m.pose
            touching = not m.place.clearance_free((p.x, p.y), c.robot_radius_m + _TOUCH_M)
            guarded = m.free_ahead() <= c.stop_distance_m + _GUARD_SLACK_M
            if not (guarded or touching):
                ahead = c.robot_radius_m + _BLOCK_AHEAD_M
                m.place.mark_blocked(
                    (p.x + ahead * math.cos(p.theta), p.y + ahead * math.sin(p.theta))
                )
            if attempt == c.recovery_attempts:
                break
            m.recoveries.append("back_off")
            back_off(m, c.recovery_back_off_m)
            m.recoveries.append("rotate")
            full_turn(m)
            m.recoveries.append("replan")
        raise _Failed("blocked", f"blocked on the way to {_fmt(goal)}")

    def _plan(self, m: Motion, goal: Point) -> tuple[Point, ...] | None:
        """A route to ``goal`` on the place's costmap, or ``None``."""
        self._bar_doors(m)
        route = m.place.plan((m.pose.x, m.pose.y), goal)
        if route is None:
            # A goal estimated from noisy readings may fall just inside the
            # inflation: the free point nearest to it will do.
            near = m.place.nearest_free(goal)
            if near is not None and math.dist(near, goal) <= _GOAL_SHIFT_M:
                route = m.place.plan((m.pose.x, m.pose.y), near)
        return route

    def _bar_doors(self, m: Motion) -> None:
        """Close the gaps of the place's known doors on its costmap, so that no plan
        leaves the place: only goToNextPlace passes a door. Unseen space counts as
        free, and without the bars a plan could detour out through one door and
        back in through another (or around an unseen wall) rather than pass a tight
        spot in this place. A door is barred once the laser has seen its wall (the
        bar continues that wall, and so leaves goToDoor's approach unchanged), and
        again where its estimate moved."""
        self._door_widths.update(m.door_widths)
        place = m.place
        for door_id in sorted(place.doors):
            if not place.wall_seen(door_id):
                continue
            frame = place.door_frame(door_id, (m.pose.x, m.pose.y))
            if frame is None:  # pragma: no cover - the door is known here
                continue
            barred = self._barred.get(door_id)
            if barred is not None and math.dist(barred, frame[0]) < _BAR_MOVED_M:
                continue
            self._bar(place, door_id, *frame)

    def _bar(self, place: LocalMap, door_id: str, centre: Point, normal: Point) -> None:
        """Mark a line of obstacle points across the gap of ``door_id``, along its
        wall (perpendicular to ``normal``) through ``centre``."""
        half = self._door_widths.get(door_id, _BAR_WIDTH_M) / 2 + _BAR_PAST_JAMB_M
        steps = np.arange(-half, half + 1e-9, _BAR_STEP_M)
        tx, ty = -normal[1], normal[0]
        place.add_hits(np.stack([centre[0] + steps * tx, centre[1] + steps * ty], axis=1))
        self._barred[door_id] = centre

    def _clear_and_replan(self, m: Motion, goal: Point) -> tuple[Point, ...] | None:
        """move_base's clear-costmap recovery before giving up on a route: forget
        the obstacles sensed from earlier (drifted) poses, turn once around so the
        laser maps the place again from this pose, and plan again."""
        route = self._forget_and_replan(m, goal, _CLEAR_COSTMAP, m.place.clear_obstacles)
        if route is None and m.place.blocked:
            # The spots where earlier drives stalled close every way: they are hints
            # that a way was blocked from where the robot stood then, not walls, and
            # with none left the robot tries again rather than give up the place.
            route = self._forget_and_replan(m, goal, "forget_blocked", m.place.forget_blocked)
        return route

    def _forget_and_replan(
        self, m: Motion, goal: Point, step: str, forget: Callable[[], None]
    ) -> tuple[Point, ...] | None:
        """Recovery ``step``: ``forget`` what the map sensed, turn once around so the
        laser maps the place from this pose, and plan again."""
        m.recoveries.append(step)
        forget()
        self._barred = {}  # the bars went with the obstacles; the next plan redraws them
        m.recoveries.append("rotate")
        full_turn(m)
        m.recoveries.append("replan")
        return self._plan(m, goal)

    def _keep_in_view(self, m: Motion, known: frozenset[str]) -> None:
        """After a search stopped on a new door: face it if braking from the turn
        carried it toward the edge of the door camera's view or beyond, and wait for
        the camera to read its marker (:meth:`_read_marker`)."""
        robot = self.robot
        new = [(did, est) for did, est in sorted(self.place.doors.items()) if did not in known]
        if not new:
            return
        p = m.pose
        off, did, est = min((_off_heading(p, (e.x, e.y)), d, e) for d, e in new)
        edge = 0.5 * robot.config.door_camera_fov_rad - _VIEW_MARGIN_RAD
        try:
            if off > edge:
                turn_to(m, math.atan2(est.y - p.y, est.x - p.x))
                brake(m)
        except Timeout:
            return
        self._read_marker(m, did)

    def _read_marker(self, m: Motion, door_id: str) -> None:
        """Stand still until the door camera reads ``door_id``'s marker, for at most
        :data:`_MARKER_FRAMES` of its frames (or what is left of the tick budget).

        At the front of a door and facing it, the camera sees its marker; one that
        reads a marker in a frame with probability 0.7 misses it in the last three
        frames of the approach once in 37 times, and the behavior then ended with the
        door out of the situation and no way through it but another search."""
        c = self.robot.config
        try:
            for _ in range(_MARKER_FRAMES * c.period_ticks(c.door_camera_rate_hz)):
                if any(d.door_id == door_id for d in self.robot.doors):
                    return
                m.tick(0.0, 0.0)
        except Timeout:
            return

    def _front_depth(self, centre: Point, normal: Point, depth: float) -> float:
        """How far from a door's ``centre`` along ``normal`` to stand: ``depth``, or
        in a place shallower than twice that, its middle (a 1 m room has no point
        ``door_front_m`` or ``pass_depth_m`` from a door that the disc fits in)."""
        c = self.robot.config
        far = self.place.depth(centre, normal, c.robot_radius_m, _JAMB_M)
        return min(depth, 0.5 * far)

    def _door_ahead(self, place: LocalMap, passed: str, centre: Point, normal: Point) -> float:
        """Metres from the ``passed`` door's ``centre`` along ``-normal`` (into the
        next place) to the nearest door of ``place`` whose gap lies across the disc's
        way: a door in the opposite wall, which the laser measuring the place's
        depth sees through. Infinite when there is none."""
        far = math.inf
        radius = self.robot.config.robot_radius_m
        for door_id, est in place.doors.items():
            if door_id == passed:
                continue
            rx, ry = est.x - centre[0], est.y - centre[1]
            along = -(rx * normal[0] + ry * normal[1])
            across = abs(rx * normal[1] - ry * normal[0])
            half = self._door_widths.get(door_id, _BAR_WIDTH_M) / 2
            if along > _JAMB_M and across < half + radius:
                far = min(far, along)
        return far

    @property
    def _frontier_reach(self) -> float:
        """How far (metres) from a full turn the laser counts as having looked: its
        range, less the margin a frontier look point keeps."""
        return self.robot.config.laser_range_m - _FRONTIER_BACK_M

    def _look_around(self, m: Motion, stop: Callable[[], bool] | None = None) -> bool:
        """Turn once around here; True when ``stop()`` fired."""
        self.place.looked_from.append((m.pose.x, m.pose.y))
        return full_turn(m, stop)

    def _survey(
        self, m: Motion, stop: Callable[[], bool] | None = None, min_step: float | None = None
    ) -> bool:
        """Visit the place's look points, then its frontier (where beams ended in free
        space nobody turned near), turning once around at each; True when ``stop()``
        fired."""
        c = self.robot.config
        min_step = 2 * c.goal_tolerance_m if min_step is None else min_step
        place = self.place
        for point in self._look_points(m):
            if any(math.dist(point, q) <= _LOOKED_M for q in place.looked_from):
                continue  # turned around there already: a search cut short resumes
            if _dist(m.pose, point) > min_step and self._visit(m, point, stop):
                return True
        reach = self._frontier_reach
        for _ in range(_MAX_FRONTIER_VISITS):
            end = place.frontier((m.pose.x, m.pose.y), place.looked_from, reach)
            if end is None:
                break
            # A look point short of the frontier, on the way from the robot.
            p = m.pose
            d = max(math.hypot(end[0] - p.x, end[1] - p.y), 1e-9)
            back = min(_FRONTIER_BACK_M, d)
            point = (end[0] - (end[0] - p.x) * back / d, end[1] - (end[1] - p.y) * back / d)
            point = place.nearest_free(point) or point
            if self._visit(m, point, stop):
                return True
            if _dist(m.pose, point) > 2 * _FRONTIER_BACK_M:
                place.looked_from.append(end)  # out of reach: give that end up
        return False

    def _search_hidden(self, m: Motion, stop: Callable[[], bool]) -> bool:
        """Visit the edges of space that furniture hides from the laser in this place
        (:meth:`~wrra.envs.costmap.LocalMap.hidden_frontier`), nearest first, turning
        once around at each; True when ``stop()`` fired."""
        place = self.place
        reach = self._frontier_reach
        for _ in range(_MAX_HIDDEN_VISITS):
            point = place.hidden_frontier((m.pose.x, m.pose.y), place.looked_from, reach)
            if point is None:
                return False
            point = place.nearest_free(point) or point
            if self._visit(m, point, stop):
                return True
            if _dist(m.pose, point) > _LOOKED_M:
                place.looked_from.append(point)  # out of reach: give it up
        return False

    def _visit(self, m: Motion, point: Point, stop: Callable[[], bool] | None) -> bool:
        """Drive to ``point`` (or as near as the way allows) and turn once around."""
        try:
            if self._navigate(m, point, stop) == "stopped":
                return True
        except _Failed:
            pass  # look around from where the robot got to
        return self._look_around(m, stop)

    def _look_points(self, m: Motion) -> list[Point]:
        """Where to turn around in this place: the centre of its sensed extent, or in
        a long place (long side over twice ``large_room_m``) the quarter points of its
        long axis, so that the cameras' range covers the far ends too; each moved to
        the nearest point of the sensed free space."""
        ext = self.place.extent((m.pose.x, m.pose.y))
        if ext is None:
            return [(m.pose.x, m.pose.y)]
        x0, y0, x1, y1 = ext
        w, h = x1 - x0, y1 - y0
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        if max(w, h) <= 2 * self.robot.config.large_room_m:
            raw = [(cx, cy)]
        elif w >= h:
            raw = [(x0 + w / 4, cy), (x1 - w / 4, cy)]
        else:
            raw = [(cx, y0 + h / 4), (cx, y1 - h / 4)]
        # The nearer end first, so the robot sweeps the place once.
        raw.sort(key=lambda q: _dist(m.pose, q))
        points = []
        for q in raw:
            free = self.place.nearest_free(q)
            points.append(q if free is None else free)
        return points


def _off_heading(pose: Pose, point: Point) -> float:
    """How far (radians) ``point`` lies off ``pose``'s heading."""
    return abs(wrap_angle(math.atan2(point[1] - pose.y, point[0] - pose.x) - pose.theta))


def _facing(frame: tuple[Point, Point] | None, ref: Point) -> tuple[Point, Point] | None:
    """A door's frame with its normal turned towards ``ref``: the front of a door
    stays on the side the behavior started from, even when a noisy estimate lets
    the robot stray past the door's line (else the normal, which points at the
    robot, would flip and lead it through the door)."""
    if frame is None:
        return None
    (cx, cy), (nx, ny) = frame
    if nx * (ref[0] - cx) + ny * (ref[1] - cy) < 0:
        return (cx, cy), (-nx, -ny)
    return frame


def _dist(p: Pose, q: Point) -> float:
    return math.hypot(q[0] - p.x, q[1] - p.y)


def _fmt(p: Point) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"
