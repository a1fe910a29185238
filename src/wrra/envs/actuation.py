"""Actuation: the high-level controller (HLC) splits a behavior into simple actions,
the low-level controller (LLC) turns each into velocity commands tick by tick.

Simple actions: :class:`Turn` (turn in place by an angle), :class:`Drive` (follow
waypoints to a point) and :class:`Brake` (come to rest). The LLC drives a unicycle:
it turns in place when the goal lies far off its heading, otherwise drives forward
while steering, and slows down or stops when the latest laser scan shows an obstacle
in the corridor swept by the disc. The HLC plans each drive inside the current room:
straight when the segment keeps its clearance from walls and furniture, else along a
grid path (cached per room and goal) pulled tight into a few waypoints.

Behaviors (paper section 3):

* ``find_door(ignore)``: turn counter-clockwise up to a full turn, succeeding as soon
  as the door camera sees a door not in ``ignore``; else drive to the room centre and
  turn once more; else fail.
* ``explore()``: turn a full turn; in a room with a side longer than
  ``large_room_m`` (and the robot away from its centre) drive to the centre and turn
  again; succeed if any object was seen.
* ``go_to_door(d)``: drive to the front of ``d`` (known from a detection in this
  room) and face it.
* ``pass_door(d)``: from the front of ``d`` drive through the gap to ``pass_depth_m``
  beyond it, facing into the next room.

Every behavior stops at its tick limit (``TIMED_OUT``) and ends at rest when it can.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from wrra.envs.geometry import RoomView, point_box_distance, wrap_angle
from wrra.perception.detections import BehaviorResult, Outcome

if TYPE_CHECKING:
    from wrra.envs.world import World

__all__ = [
    "Brake",
    "Drive",
    "Turn",
    "explore",
    "find_door",
    "front_free",
    "go_to_door",
    "pass_door",
    "plan_route",
]

_TWO_PI = 2.0 * math.pi
#: Planning grid resolution in metres.
_CELL_M = 0.1
#: Intermediate waypoints count as reached this close (metres).
_WAYPOINT_M = 0.2
#: Beyond this heading error (radians) the LLC turns in place before driving.
_TURN_IN_PLACE_RAD = 0.6
#: Proportional gain of the steering (rad/s per rad of heading error).
_STEER_GAIN = 3.0


# -- simple actions ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Turn:
    """Turn in place by ``angle`` radians (counter-clockwise positive)."""

    angle: float


@dataclass(frozen=True, slots=True)
class Drive:
    """Drive through ``waypoints`` (metres), ending at rest-ready on the last one."""

    waypoints: tuple[tuple[float, float], ...]


@dataclass(frozen=True, slots=True)
class Brake:
    """Come to rest within the acceleration limits."""


class _Timeout(Exception):
    pass


class _Stuck(Exception):
    pass


class _Run:
    """Bookkeeping of one behavior: its tick budget and what it has seen."""

    def __init__(self, world: World, max_ticks: int) -> None:
        self.world = world
        self.limit = world.total_ticks + max_ticks
        self.t0 = world.total_ticks
        self.p0 = world.path_length
        world._seen, world._seen_before, world._crossed = {}, {}, None

    def tick(self, v: float, w: float) -> bool:
        if self.world.total_ticks >= self.limit:
            raise _Timeout
        return self.world.tick(v, w)

    def finish(self, outcome: Outcome, message: str = "") -> BehaviorResult:
        world = self.world
        percept = world.sense()
        seen = tuple(world._seen.values())  # type: ignore[union-attr]
        before = tuple(world._seen_before.values())  # type: ignore[union-attr]
        crossed = world._crossed
        world._seen = world._seen_before = None
        world._crossed = None
        ticks = world.total_ticks - self.t0
        return BehaviorResult(
            outcome=outcome,
            ticks=ticks,
            seconds=ticks * world.config.dt_s,
            path_length=world.path_length - self.p0,
            objects_seen=seen,
            percept=percept,
            crossed_door=crossed,
            objects_seen_before_crossing=before,
            doors_seen=tuple(sorted(world._known_doors)),
            message=message,
        )


# -- low-level controller ------------------------------------------------------------


def front_free(world: World, laser: np.ndarray) -> float:
    """Free distance (metres) ahead of the disc's edge in the corridor it sweeps.

    A beam that hit nothing reads the full range, so it never shortens the result.
    """
    sensors = world._sensors
    r = laser[sensors.forward]
    side = np.abs(r * sensors.forward_sin)
    ahead = np.where(side < sensors.corridor_half, r * sensors.forward_cos, np.inf)
    free = float(ahead.min(initial=world.config.laser_range_m + world.config.robot_radius_m))
    return free - world.config.robot_radius_m


def execute(
    run: _Run, action: Turn | Drive | Brake, stop: Callable[[], bool] | None = None
) -> bool:
    """Run one simple action to its end; True when ``stop()`` fired after a frame.

    Raises:
        _Timeout: The behavior's tick budget ran out.
        _Stuck: A drive made no progress for ``stuck_s`` seconds.
    """
    if isinstance(action, Turn):
        return _turn(run, action.angle, stop)
    if isinstance(action, Drive):
        return _drive(run, action.waypoints, stop)
    _brake(run)
    return False


def _turn(run: _Run, angle: float, stop: Callable[[], bool] | None) -> bool:
    world = run.world
    c = world.config
    body = world._body
    target = body.angle + angle
    wmax, acc, tol = c.max_angular_speed_radps, c.max_angular_accel_radps2, c.heading_tolerance_rad
    while True:
        rem = target - body.angle
        if abs(rem) < tol:
            return False
        # Decelerate within the limit, settling proportionally at the end.
        w = math.copysign(min(wmax, math.sqrt(2.0 * acc * abs(rem)), 4.0 * abs(rem)), rem)
        if run.tick(0.0, w) and stop is not None and stop():
            return True


def _drive(
    run: _Run, waypoints: tuple[tuple[float, float], ...], stop: Callable[[], bool] | None
) -> bool:
    world = run.world
    c = world.config
    body = world._body
    vmax, wmax = c.max_linear_speed_mps, c.max_angular_speed_radps
    acc, wacc = c.max_linear_accel_mps2, c.max_angular_accel_radps2
    slow, halt = c.slow_distance_m, c.stop_distance_m
    stuck_ticks = max(1, round(c.stuck_s / c.dt_s))
    i, last = 0, len(waypoints) - 1
    best, idle = math.inf, 0
    trajectory = world.trajectory
    while True:
        x, y = trajectory[-1]
        tx, ty = waypoints[i]
        dx, dy = tx - x, ty - y
        dist = math.hypot(dx, dy)
        if i < last and dist < _WAYPOINT_M:
            i += 1
            best, idle = math.inf, 0
            continue
        if i == last and dist < c.goal_tolerance_m:
            return False
        err = (math.atan2(dy, dx) - body.angle + math.pi) % _TWO_PI - math.pi
        if abs(err) > _TURN_IN_PLACE_RAD:
            v = 0.0
            w = math.copysign(min(wmax, math.sqrt(2.0 * wacc * abs(err))), err)
            idle = 0
        else:
            v = vmax
            if i == last:
                # Decelerate within the limit and settle exponentially near the goal.
                v = min(v, math.sqrt(2.0 * acc * dist), 2.5 * dist)
            # The scan is up to 1 / laser_rate_hz old: discount the distance driven since.
            free = world._front_free - (world.path_length - world._front_free_at)
            if free < dist + slow:
                v = min(v, vmax * min(max((free - halt) / (slow - halt), 0.0), 1.0))
            v *= math.cos(err)
            w = _STEER_GAIN * err
            if dist < best - 0.02:
                best, idle = dist, 0
            else:
                idle += 1
                if idle > stuck_ticks:
                    raise _Stuck
        if run.tick(v, w) and stop is not None and stop():
            return True


def _brake(run: _Run) -> None:
    drive = run.world._drive
    while abs(drive.v) > 1e-9 or abs(drive.w) > 1e-9:
        run.tick(0.0, 0.0)


# -- high-level planning ---------------------------------------------------------------


def _segment_clear(
    world: World, view: RoomView, p: tuple[float, float], q: tuple[float, float], exempt: float
) -> bool:
    """True when the disc, moving from ``p`` to ``q``, keeps its clearance from walls
    and this room's furniture (samples within ``exempt`` metres of ``p`` excepted)."""
    c = world.config
    margin = c.robot_radius_m + c.clearance_m
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    n = max(2, math.ceil(length / 0.05) + 1)
    t = np.linspace(0.0, 1.0, n)
    far = t * length >= exempt
    if not far.any():
        return True
    px = p[0] + t[far] * (q[0] - p[0])
    py = p[1] + t[far] * (q[1] - p[1])
    r = view.rect
    inner = world._geo.wall_radius + margin
    if (
        (px < r.x0 + inner).any()
        or (px > r.x1 - inner).any()
        or (py < r.y0 + inner).any()
        or (py > r.y1 - inner).any()
    ):
        return False
    if len(view.object_boxes) == 0:
        return True
    return bool((point_box_distance(px, py, view.object_boxes) >= margin).all())


def _grid(world: World, view: RoomView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The room's planning grid: cell centre x (nx,), y (ny,) and free mask (ny, nx)."""
    key = ("grid", view.room, world.config.robot_radius_m, world.config.clearance_m)
    cache = world._geo.plan_cache
    if key not in cache:
        c = world.config
        r = view.rect
        nx = max(1, math.floor(r.width / _CELL_M))
        ny = max(1, math.floor(r.height / _CELL_M))
        xs = r.x0 + (np.arange(nx) + 0.5) * (r.width / nx)
        ys = r.y0 + (np.arange(ny) + 0.5) * (r.height / ny)
        gx, gy = np.meshgrid(xs, ys)
        margin = c.robot_radius_m + c.clearance_m
        inner = world._geo.wall_radius + margin
        free = (
            (gx >= r.x0 + inner)
            & (gx <= r.x1 - inner)
            & (gy >= r.y0 + inner)
            & (gy <= r.y1 - inner)
        )
        if len(view.object_boxes):
            dist = point_box_distance(gx.ravel(), gy.ravel(), view.object_boxes).min(axis=1)
            free &= (dist >= margin).reshape(free.shape)
        cache[key] = (xs, ys, free)
    return cache[key]  # type: ignore[return-value]


def _nearest_free(
    xs: np.ndarray, ys: np.ndarray, free: np.ndarray, p: tuple[float, float]
) -> tuple[int, int] | None:
    if not free.any():
        return None
    jj, ii = np.nonzero(free)
    d = (xs[ii] - p[0]) ** 2 + (ys[jj] - p[1]) ** 2
    k = int(np.argmin(d))
    return int(jj[k]), int(ii[k])


_NEIGHBOURS = tuple(
    (dj, di, math.hypot(dj, di)) for dj in (-1, 0, 1) for di in (-1, 0, 1) if dj or di
)


def _distance_field(free: np.ndarray, goal: tuple[int, int]) -> np.ndarray:
    """Grid path lengths (in cells) to ``goal`` over free cells (chamfer relaxation)."""
    ny, nx = free.shape
    dist = np.full((ny + 2, nx + 2), np.inf)
    dist[goal[0] + 1, goal[1] + 1] = 0.0
    blocked = np.ones((ny + 2, nx + 2), dtype=bool)
    blocked[1:-1, 1:-1] = ~free
    blocked[goal[0] + 1, goal[1] + 1] = False
    for _ in range(4 * (nx + ny) + 8):
        new = dist.copy()
        core = new[1:-1, 1:-1]
        for dj, di, cost in _NEIGHBOURS:
            np.minimum(core, dist[1 + dj : ny + 1 + dj, 1 + di : nx + 1 + di] + cost, out=core)
        new[blocked] = np.inf
        if np.array_equal(new, dist):
            break
        dist = new
    return dist[1:-1, 1:-1]


def plan_route(world: World, goal: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Waypoints from the robot to ``goal`` inside the current room (HLC planning)."""
    view = world._geo.view(world._room)
    x, y = world._body.position
    start = (float(x), float(y))
    exempt = world.config.robot_radius_m + 0.05
    if _segment_clear(world, view, start, goal, exempt):
        return (goal,)
    xs, ys, free = _grid(world, view)
    g = _nearest_free(xs, ys, free, goal)
    s = _nearest_free(xs, ys, free, start)
    if g is None or s is None:
        return (goal,)
    cache = world._geo.plan_cache
    key = ("route", view.room, s, g, world.config.robot_radius_m, world.config.clearance_m)
    if key in cache:
        return cache[key] + (goal,)  # type: ignore[operator]
    fkey = ("field", view.room, g, world.config.robot_radius_m, world.config.clearance_m)
    if fkey not in cache:
        cache[fkey] = _distance_field(free, g)
    field: np.ndarray = cache[fkey]  # type: ignore[assignment]
    if not math.isfinite(field[s]):
        return (goal,)
    cells = [s]
    j, i = s
    ny, nx = field.shape
    while field[j, i] > 0.0:
        best = (field[j, i], j, i)
        for dj, di, _ in _NEIGHBOURS:
            jj, ii = j + dj, i + di
            if 0 <= jj < ny and 0 <= ii < nx and field[jj, ii] < best[0]:
                best = (field[jj, ii], jj, ii)
        if best[1:] == (j, i):
            break
        j, i = best[1], best[2]
        cells.append((j, i))
    points = [(float(xs[i]), float(ys[j])) for j, i in cells]
    # Pull the grid path tight: keep a cell only where the straight line breaks.
    way: list[tuple[float, float]] = []
    anchor, anchor_exempt = start, exempt
    prev = points[0]
    for p in points[1:]:
        if not _segment_clear(world, view, anchor, p, anchor_exempt):
            way.append(prev)
            anchor, anchor_exempt = prev, 0.0
        prev = p
    if not _segment_clear(world, view, anchor, goal, anchor_exempt):
        way.append(prev)
    route = tuple(way)
    cache[key] = route
    return (*route, goal)


def free_centre(world: World, room: str) -> tuple[float, float]:
    """The free planning cell nearest to the room's centre."""
    return free_point(world, room, world._geo.view(room).rect.center)


def free_point(world: World, room: str, point: tuple[float, float]) -> tuple[float, float]:
    """The free planning cell of ``room`` nearest to ``point``."""
    view = world._geo.view(room)
    xs, ys, free = _grid(world, view)
    cell = _nearest_free(xs, ys, free, point)
    if cell is None:
        return point
    return (float(xs[cell[1]]), float(ys[cell[0]]))


def look_points(world: World, room: str) -> list[tuple[float, float]]:
    """Where exploration turns around in a large room: its centre, or in a long room
    (long side over twice ``large_room_m``) the quarter points of its long axis, so
    that the cameras' range covers the far ends too."""
    rect = world._geo.rooms[room].rect
    cx, cy = rect.center
    if max(rect.width, rect.height) <= 2 * world.config.large_room_m:
        return [free_centre(world, room)]
    if rect.width >= rect.height:
        raw = [(rect.x0 + rect.width / 4, cy), (rect.x1 - rect.width / 4, cy)]
    else:
        raw = [(cx, rect.y0 + rect.height / 4), (cx, rect.y1 - rect.height / 4)]
    x, y = world._body.position
    # The nearer end first, so the robot sweeps the room once.
    raw.sort(key=lambda p: math.hypot(p[0] - x, p[1] - y))
    return [free_point(world, room, p) for p in raw]


def _door_frame(
    world: World, door_id: str
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The door's centre and inward normal, estimated from its detection and snapped to
    the nearest wall of the current room."""
    est = world._known_doors.get(door_id)
    if est is None:
        return None
    r = world._geo.rooms[world._room].rect
    ex, ey = est
    options = (
        (abs(ex - r.x0), (r.x0, ey), (1.0, 0.0)),
        (abs(ex - r.x1), (r.x1, ey), (-1.0, 0.0)),
        (abs(ey - r.y0), (ex, r.y0), (0.0, 1.0)),
        (abs(ey - r.y1), (ex, r.y1), (0.0, -1.0)),
    )
    _, centre, normal = min(options, key=lambda o: o[0])
    return centre, normal


# -- behaviors -------------------------------------------------------------------------


def _turn_to(run: _Run, heading: float, stop: Callable[[], bool] | None = None) -> bool:
    err = wrap_angle(heading - run.world._body.angle)
    return execute(run, Turn(err), stop)


def _safely(run: _Run, body: Callable[[], BehaviorResult]) -> BehaviorResult:
    try:
        return body()
    except _Timeout:
        return run.finish(Outcome.TIMED_OUT, "tick limit reached")
    except _Stuck:
        try:
            _brake(run)
        except _Timeout:
            return run.finish(Outcome.TIMED_OUT, "tick limit reached")
        return run.finish(Outcome.FAILED, "blocked: no progress")


def find_door(world: World, ignore: frozenset[str]) -> BehaviorResult:
    """findDoor(): see :mod:`wrra.envs.actuation`.

    It first looks for a door this room has not shown yet (turning, then from the look
    points of :func:`look_points`), so that repeated calls find every door of a large
    room, not only those in view from where the robot stands. If there is none, it
    settles for a known door that was not in view (``ignore``) and reports FAILED: the
    search for a new door was in vain (perception counts that as a survey of the
    room's doors), but the robot ends facing a door it can use.
    """
    run = _Run(world, world.config.find_door_max_ticks)
    known = frozenset(world._known_doors) | ignore

    def sees_new() -> bool:
        return any(d.door_id not in known for d in world._doors)

    def sees_other() -> bool:
        return any(d.door_id not in ignore for d in world._doors)

    def body() -> BehaviorResult:
        if sees_other():
            return run.finish(Outcome.SUCCEEDED, "door in view")
        # A room already searched from its look points is not searched again: every
        # door visible from them is known, and the robot would only drive about.
        found = False if world._doors_surveyed else execute(run, Turn(_TWO_PI), sees_new)
        if not found and not world._doors_surveyed:
            for point in look_points(world, world._room):
                x, y = world._body.position
                if math.hypot(point[0] - x, point[1] - y) > 2 * world.config.goal_tolerance_m:
                    found = execute(run, Drive(plan_route(world, point)), sees_new)
                    if not found:
                        found = execute(run, Turn(_TWO_PI), sees_new)
                if found:
                    break
        if found:
            _brake(run)
            return run.finish(Outcome.SUCCEEDED, "new door in view")
        world._doors_surveyed = True
        # No new door: face the next known door counter-clockwise, so that repeated
        # calls cycle through all of them in order (a turn that stopped at the first
        # door out of ``ignore`` could alternate between two and never show a third).
        x, y = world._body.position
        heading = world._body.angle
        turns = []
        for did, (dx, dy) in sorted(world._known_doors.items()):
            if did not in ignore:
                bearing = math.atan2(dy - y, dx - x)
                turns.append(((bearing - heading) % _TWO_PI, bearing, did))
        if turns:
            _, bearing, did = min(turns)
            _turn_to(run, bearing)
            if not any(d.door_id == did for d in world._doors):
                # Out of the door camera's range from here: look from the look point
                # nearest to the door instead.
                dx, dy = world._known_doors[did]
                point = min(
                    look_points(world, world._room),
                    key=lambda p: math.hypot(p[0] - dx, p[1] - dy),
                )
                x, y = world._body.position
                if math.hypot(point[0] - x, point[1] - y) > 2 * world.config.goal_tolerance_m:
                    execute(run, Drive(plan_route(world, point)))
                    x, y = world._body.position
                    _turn_to(run, math.atan2(dy - y, dx - x))
        if not sees_other():
            execute(run, Turn(_TWO_PI), sees_other)
        _brake(run)
        if sees_other():
            return run.finish(Outcome.FAILED, "no new door; a known door in view")
        return run.finish(Outcome.FAILED, "no door found")

    return _safely(run, body)


def explore(world: World) -> BehaviorResult:
    """exploration(): see :mod:`wrra.envs.actuation`."""
    run = _Run(world, world.config.explore_max_ticks)

    def body() -> BehaviorResult:
        execute(run, Turn(_TWO_PI))
        rect = world._geo.rooms[world._room].rect
        if max(rect.width, rect.height) > world.config.large_room_m:
            for point in look_points(world, world._room):
                x, y = world._body.position
                if math.hypot(point[0] - x, point[1] - y) > 0.5:
                    execute(run, Drive(plan_route(world, point)))
                    execute(run, Turn(_TWO_PI))
        _brake(run)
        world._doors_surveyed = True  # the same look points findDoor() would use
        result = run.finish(Outcome.SUCCEEDED, "")
        if result.objects_seen:
            return result
        return _with(result, Outcome.FAILED, "no object seen")

    return _safely(run, body)


def go_to_door(world: World, door_id: str) -> BehaviorResult:
    """goToDoor(d): see :mod:`wrra.envs.actuation`."""
    run = _Run(world, world.config.go_to_door_max_ticks)

    def body() -> BehaviorResult:
        frame = _door_frame(world, door_id)
        if frame is None:
            return run.finish(
                Outcome.FAILED, f"door {door_id!r} is neither in view nor known in this room"
            )
        (cx, cy), (nx, ny) = frame
        d = world.config.door_front_m
        front = (cx + nx * d, cy + ny * d)
        execute(run, Drive(plan_route(world, front)))
        x, y = world._body.position
        _turn_to(run, math.atan2(cy - y, cx - x))
        _brake(run)
        if world.at_door() == door_id:
            return run.finish(Outcome.SUCCEEDED, f"at door {door_id}")
        return run.finish(Outcome.FAILED, f"ended away from the front of door {door_id!r}")

    return _safely(run, body)


def pass_door(world: World, door_id: str) -> BehaviorResult:
    """goToNextPlace(p) through ``door_id``: see :mod:`wrra.envs.actuation`."""
    run = _Run(world, world.config.pass_door_max_ticks)
    room = world._room

    def body() -> BehaviorResult:
        if door_id not in world._geo.room_doors.get(room, ()):
            return run.finish(Outcome.FAILED, f"{door_id!r} is not a door of this room")
        if world.at_door() != door_id:
            return run.finish(Outcome.FAILED, f"not at the front of door {door_id!r}")
        frame = _door_frame(world, door_id)
        if frame is None:
            return run.finish(Outcome.FAILED, f"door {door_id!r} is not in view")
        (cx, cy), (nx, ny) = frame
        depth = world.config.pass_depth_m
        target = (cx - nx * depth, cy - ny * depth)
        heading = math.atan2(-ny, -nx)
        _turn_to(run, heading)
        execute(run, Drive((target,)))
        _turn_to(run, heading)
        _brake(run)
        other = world._geo.doors[door_id].other(room)
        if world._room == other:
            return run.finish(Outcome.SUCCEEDED, f"passed {door_id} into {other}")
        return run.finish(Outcome.FAILED, f"did not get through door {door_id!r}")

    return _safely(run, body)


def _with(result: BehaviorResult, outcome: Outcome, message: str) -> BehaviorResult:
    return BehaviorResult(
        outcome=outcome,
        ticks=result.ticks,
        seconds=result.seconds,
        path_length=result.path_length,
        objects_seen=result.objects_seen,
        percept=result.percept,
        crossed_door=result.crossed_door,
        objects_seen_before_crossing=result.objects_seen_before_crossing,
        message=message,
    )
