"""The planner's local costmap: what the laser and the door camera showed in this place.

As move_base ran without a static map in the paper, the robot plans only on what it
sensed since it entered the current place: every laser hit (a beam shorter than the
scanner's range) marks its cell as an obstacle, cells where recovery found the way
blocked are marked too, and the obstacles are inflated by the robot's radius plus
its clearance. As move_base's inflation layer, that inflation is a cost, not a wall:
a plan may pass closer (down to the robot's radius plus a sliver, the *lethal*
radius) where nothing wider exists, as through a door at the narrowest width the
robot can pass, and keeps to the middle of such a passage. Space the laser has not
seen counts as free (move_base's default without ``track_unknown_space``); the
low-level controller's laser guard and the recovery behaviors handle what that
optimism misses.

Door positions come from the door camera (a running mean of the detections in this
place); a door's normal from the direction its marker faces, or without it from the
laser hits of the wall it sits in.

>>> m = LocalMap(0.3)
>>> m.add_hits(np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)]))
>>> m.clear((0.0, 0.0), (1.0, 0.0)), m.clear((0.0, 0.0), (3.0, 0.0))
(True, False)
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

__all__ = ["CELL_M", "LETHAL_MARGIN_M", "DoorEstimate", "LocalMap"]

Point = tuple[float, float]

#: Costmap resolution in metres.
CELL_M = 0.1
#: A hit lies anywhere in its cell: the first plan keeps this much (half the cell's
#: diagonal) beyond the inflation, as the unseen side of an obstacle may be nearer.
_CELL_DOUBT_M = CELL_M * math.sqrt(0.5)
#: The lethal radius is the robot's radius plus this (metres): laser hits sample a
#: surface a few centimetres apart, so the true surface may lie a little nearer than
#: the nearest hit.
LETHAL_MARGIN_M = 0.02
#: Extra cost per cell step of passing a cell within the inflation (rising linearly
#: to twice this at the lethal radius): a plan detours far rather than pass within
#: the inflation, and keeps to the middle of a passage that leaves no other way.
_INFLATED_COST = 10.0
#: Margin in metres of free space kept around the robot and the goal in a plan's window.
_WINDOW_PAD_M = 2.0
#: When that window holds no path, the plan widens to the obstacles sensed within this
#: many metres (per axis) of the robot or the goal: a room's walls, bounded so that
#: hits seen far through a door gap do not make the grid huge.
_WIDE_WINDOW_M = 15.0
#: Wall hits within this ring (metres) around a door's centre fit the wall's direction.
_WALL_RING_M = (0.4, 1.6)
#: A hit lies on the fitted wall line when it is this close (metres).
_WALL_INLIER_M = 0.08
#: A hit this far (metres) behind a door's wall line lies in the next place.
_BEHIND_DOOR_M = 0.15
#: A hidden frontier is a run of at least this many metres of edge cells.
_HIDDEN_EDGE_M = 0.8
#: A door's wall is refitted once the map gained this many obstacle cells ...
_REFIT_HITS = 20
#: ... or the door's estimated centre moved this far (metres).
_REFIT_MOVE_M = 0.02
#: The refitted wall line keeps the hits this close (metres).
_WALL_REFIT_M = 0.04
#: Fewer inlier hits than this and the door's normal is taken as pointing at the robot.
_MIN_WALL_HITS = 5

#: A door's estimate averages about this many of its latest detections (door-camera
#: frames, 3 s at its rate): enough to divide the camera's noise by three.
_DOOR_WINDOW = 10

_NEIGHBOURS = tuple(
    (dj, di, math.hypot(dj, di)) for dj in (-1, 0, 1) for di in (-1, 0, 1) if dj or di
)


class DoorEstimate:
    """A door seen by the door camera: the mean of its latest detected centres, and of
    the directions its marker faced (a sum of unit vectors)."""

    __slots__ = ("fx", "fy", "n", "x", "y")

    def __init__(self) -> None:
        self.n = 0
        self.x = 0.0
        self.y = 0.0
        self.fx = 0.0
        self.fy = 0.0

    def add(self, x: float, y: float, facing: float | None = None) -> None:
        # A running mean over the first detections, then a moving average over the
        # latest ones: those agree with the current pose estimate, while older ones
        # were placed from poses the odometry has drifted from since.
        self.n += 1
        k = min(self.n, _DOOR_WINDOW)
        self.x += (x - self.x) / k
        self.y += (y - self.y) / k
        if facing is not None:
            self.fx += math.cos(facing)
            self.fy += math.sin(facing)

    def restart(self) -> None:
        """Start the mean afresh: the next detection replaces the estimate (kept
        until then), so detections made before the pose drifted no longer count."""
        self.n = 0

    @property
    def center(self) -> Point:
        return (self.x, self.y)

    @property
    def normal(self) -> Point | None:
        """The unit direction the door's marker faces (into this place), if seen."""
        norm = math.hypot(self.fx, self.fy)
        if norm < 1e-9:
            return None
        return (self.fx / norm, self.fy / norm)

    def __getstate__(self) -> tuple[int, float, float, float, float]:
        return (self.n, self.x, self.y, self.fx, self.fy)

    def __setstate__(self, state: tuple[float, ...]) -> None:
        n, self.x, self.y, *facing = state
        self.n = int(n)
        self.fx, self.fy = facing if facing else (0.0, 0.0)


class LocalMap:
    """Obstacles and doors sensed in the current place, and planning on them.

    Args:
        inflation_m: Obstacles grow by this radius (robot radius plus clearance).
        lethal_m: No plan comes closer than this to an obstacle (the robot's radius
            plus a sliver); between the two, closeness costs. Defaults to
            ``inflation_m`` (no costly band).
    """

    def __init__(self, inflation_m: float, lethal_m: float | None = None) -> None:
        self.inflation_m = float(inflation_m)
        self.lethal_m = min(self.inflation_m, float(inflation_m if lethal_m is None else lethal_m))
        self._cells: set[int] = set()  # obstacle cells, as :func:`_cell_keys`
        self._hits: list[np.ndarray] = []
        self._points: np.ndarray = np.zeros((0, 2))
        self.doors: dict[str, DoorEstimate] = {}
        self._open: list[np.ndarray] = []
        # Each scan as (x, y, heading, beam angles, beam reach): what it showed free.
        self._scans: list[tuple[float, float, float, np.ndarray, np.ndarray]] = []
        #: Spots where a drive stalled (see :meth:`mark_blocked`).
        self.blocked: list[Point] = []
        #: Where the robot turned once around in this place.
        self.looked_from: list[Point] = []
        #: Set once every look point of this place was visited by a door search.
        self.surveyed = False
        #: How many door searches here found no door.
        self.no_door_failures = 0
        #: Set once a door search looked behind this place's furniture.
        self.hidden_searched = False
        self._grid_key: tuple[int, int, int, int, int] | None = None
        self._grid: np.ndarray = np.zeros((0, 0))
        self._hit_grid_key: tuple[int, int, int, int, int] | None = None
        self._hit_grid: np.ndarray = np.zeros((0, 0))
        self._version = 0
        # door id -> (obstacle cells, centre x, centre y, wall normal) at the last fit
        self._walls: dict[str, tuple[int, float, float, tuple[float, float] | None]] = {}

    # -- what was sensed ---------------------------------------------------------

    def add_hits(self, points: np.ndarray) -> None:
        """Mark laser hit points ``(N, 2)`` (world coordinates) as obstacles."""
        if not len(points):
            return
        points = np.asarray(points, dtype=float)
        keys = np.floor(points / CELL_M).astype(np.int64) @ _KEY_WEIGHTS + _KEY_BASE
        # One point per obstacle cell keeps the clearance checks short.
        cells, add = self._cells, self._cells.add
        # The first point of each cell not marked yet (``add`` returns None).
        keep = [k for k, key in enumerate(keys.tolist()) if key not in cells and not add(key)]
        if keep:
            self._hits.append(points[keep])
            self._version += 1

    def add_scan(
        self,
        pose: tuple[float, float, float],
        angles: np.ndarray,
        ranges: np.ndarray,
        max_range: float,
        noise: float = 0.0,
    ) -> None:
        """Add a laser scan taken at ``pose = (x, y, heading)``: its hits are
        obstacles, the ends of its beams that hit nothing are frontier (space the
        robot has not seen the end of). A beam within three standard deviations
        ``noise`` of the range counts as one that hit nothing."""
        hit = ranges < max_range - max(1e-6, 3.0 * noise)
        a = pose[2] + angles
        # Every beam's end at once: its range where it hit, else the full range.
        r = np.where(hit, ranges, max_range)
        ends = np.empty((len(a), 2))
        ends[:, 0] = pose[0] + r * np.cos(a)
        ends[:, 1] = pose[1] + r * np.sin(a)
        n_hit = int(np.count_nonzero(hit))
        self._scans.append((float(pose[0]), float(pose[1]), float(pose[2]), angles, r))
        if n_hit < len(hit):
            self._open.append(ends[~hit] if n_hit else ends)
        if n_hit:
            self.add_hits(ends[hit] if n_hit < len(hit) else ends)

    def mark_blocked(self, point: Point) -> None:
        """Mark ``point`` as an obstacle: recovery found the way blocked there. Unlike
        a laser hit, no plan may come closer to it than the robot already is, however
        close the robot stands (so a plan from the same pose goes another way)."""
        self.blocked.append((float(point[0]), float(point[1])))
        self.add_hits(np.array([point]))

    def forget_blocked(self) -> None:
        """Forget the spots marked blocked, and with them every obstacle sensed so
        far (:meth:`clear_obstacles`): the last recovery step when those spots alone
        close every way."""
        self.blocked = []
        self.clear_obstacles()

    def clear_obstacles(self) -> None:
        """Forget every laser hit and beam end sensed so far, as move_base's
        clear-costmap recovery resets its obstacle layer: hits taken from poses the
        odometry has drifted away from since smear across door gaps and close them.
        The spots marked blocked stay obstacles; each door's estimate restarts with
        its next detection."""
        self._cells = set()
        self._hits = []
        self._points = np.zeros((0, 2))
        self._open = []
        self._scans = []
        self._walls = {}
        self._version += 1
        if self.blocked:
            self.add_hits(np.array(self.blocked))
        for est in self.doors.values():
            est.restart()

    def move(self, before: tuple[float, float, float], after: tuple[float, float, float]) -> None:
        """Move everything sensed here rigidly with the robot's pose estimate, which was
        corrected from ``before`` to ``after`` (``(x, y, heading)``, the same odometry
        reading): the map was built from the estimates before the correction, so it
        keeps its place relative to the robot."""
        dth = after[2] - before[2]
        c, s = math.cos(dth), math.sin(dth)
        rot = np.array([[c, s], [-s, c]])  # row vectors: p @ rot is R(dth) p
        shift = np.array(after[:2]) - np.array(before[:2]) @ rot

        def move(points: np.ndarray) -> np.ndarray:
            return points @ rot + shift

        points = move(self.points) if len(self.points) else self.points
        self._open = [move(np.concatenate(self._open))] if self._open else []
        self._scans = [
            (*(float(v) for v in move(np.array([x, y]))), h + dth, a, r)
            for x, y, h, a, r in self._scans
        ]
        self.blocked = (
            [tuple(map(float, q)) for q in move(np.array(self.blocked))] if (self.blocked) else []
        )
        self.looked_from = (
            [tuple(map(float, q)) for q in move(np.array(self.looked_from))]
            if (self.looked_from)
            else []
        )
        for est in self.doors.values():
            est.x, est.y = (float(v) for v in move(np.array([est.x, est.y])))
            # The marker's facing turns with the correction too.
            est.fx, est.fy = (float(v) for v in np.array([est.fx, est.fy]) @ rot)
        self._cells = set()
        self._hits = []
        self._points = np.zeros((0, 2))
        self._walls = {}
        self._version += 1
        self.add_hits(points)

    def add_door(
        self,
        door_id: str,
        pose: tuple[float, float, float],
        bearing: float,
        rng: float,
        facing: float | None = None,
    ) -> None:
        """Add a door camera detection made at ``pose`` (``facing``: the bearing of
        the marker's normal in the robot frame, if measured)."""
        a = pose[2] + bearing
        est = self.doors.setdefault(door_id, DoorEstimate())
        est.add(
            pose[0] + rng * math.cos(a),
            pose[1] + rng * math.sin(a),
            None if facing is None else pose[2] + facing,
        )

    @property
    def points(self) -> np.ndarray:
        """Every obstacle point ``(N, 2)`` marked so far."""
        if len(self._hits) > 1 or (self._hits and self._points is not self._hits[0]):
            self._points = np.concatenate(self._hits)
            self._hits = [self._points]
        return self._points

    # -- doors ---------------------------------------------------------------------

    def door_frame(self, door_id: str, robot_xy: Point) -> tuple[Point, Point] | None:
        """The door's estimated centre and unit normal pointing into this place.

        The normal is the mean direction the door's marker faced, when the camera
        measured it; else perpendicular to the wall line fitted through the laser
        hits around the door (the line through the door's centre that most hits lie
        on), or, with too few hits, the direction from the door to the robot.
        """
        est = self.doors.get(door_id)
        if est is None:
            return None
        cx, cy = est.x, est.y
        facing = est.normal
        if facing is not None:
            return (cx, cy), facing
        tx, ty = robot_xy[0] - cx, robot_xy[1] - cy
        wall = self._wall(door_id, cx, cy)
        if wall is not None:
            nx, ny = wall
            if nx * tx + ny * ty < 0:
                nx, ny = -nx, -ny
            return (cx, cy), (nx, ny)
        d = max(math.hypot(tx, ty), 1e-9)
        return (cx, cy), (tx / d, ty / d)

    def wall_seen(self, door_id: str) -> bool:
        """True when the laser hits of the door's wall were seen (so that its
        neighbourhood is mapped; the normal may come from the door's marker)."""
        est = self.doors.get(door_id)
        if est is None:
            return False
        return self._wall(door_id, est.x, est.y) is not None

    def _wall(self, door_id: str, cx: float, cy: float) -> tuple[float, float] | None:
        """The wall normal at the door, refitted when the door's centre moved or the
        map gained hits since the last fit."""
        fit = self._walls.get(door_id)
        n = len(self._cells)
        if (
            fit is None
            or n >= fit[0] + _REFIT_HITS
            or abs(cx - fit[1]) + abs(cy - fit[2]) > _REFIT_MOVE_M
        ):
            fit = self._walls[door_id] = (n, cx, cy, self._wall_normal(cx, cy))
        return fit[3]

    def _wall_normal(self, cx: float, cy: float) -> tuple[float, float] | None:
        """A unit normal of the wall line through the hits around ``(cx, cy)``."""
        pts = self.points
        if len(pts) < _MIN_WALL_HITS:
            return None
        rel = pts - (cx, cy)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        ring = rel[(dist >= _WALL_RING_M[0]) & (dist <= _WALL_RING_M[1])]
        if len(ring) < _MIN_WALL_HITS:
            return None
        # Candidate lines through the door's centre and (at most 40 of) the hits.
        cand = ring[:: max(1, len(ring) // 40)]
        dirs = cand / np.hypot(cand[:, 0], cand[:, 1])[:, None]
        # Perpendicular distance of every hit to the line along every candidate.
        off = np.abs(ring[:, 0][None, :] * dirs[:, 1:2] - ring[:, 1][None, :] * dirs[:, 0:1])
        inliers = off < _WALL_INLIER_M
        chosen = ring[inliers[int(np.argmax(inliers.sum(axis=1)))]]
        if len(chosen) < _MIN_WALL_HITS:
            return None
        n = _fit_normal(chosen)
        return (float(n[0]), float(n[1]))

    # -- planning ------------------------------------------------------------------

    def _window(self, points: list[Point]) -> tuple[int, int, int, int]:
        xs = [p[0] for p in points]
        ys = [p[1] for p in points]
        pad = _WINDOW_PAD_M
        return (
            math.floor((min(xs) - pad) / CELL_M),
            math.floor((min(ys) - pad) / CELL_M),
            math.ceil((max(xs) + pad) / CELL_M),
            math.ceil((max(ys) + pad) / CELL_M),
        )

    def free_grid(
        self, window: tuple[int, int, int, int], radius: float | None = None
    ) -> np.ndarray:
        """Cells ``(ny, nx)`` of ``window = (i0, j0, i1, j1)`` clear of the inflated
        obstacles (cell ``(j, i)`` is centred at ``((i0 + i + 0.5) * CELL_M, ...)``),
        or, given ``radius``, whose centre lies at least that far from every hit."""
        if radius is None:
            return self.distance_grid(window) >= self.inflation_m + _CELL_DOUBT_M
        return self.hit_distance_grid(window) >= radius

    def distance_grid(self, window: tuple[int, int, int, int]) -> np.ndarray:
        """Metres from each cell of ``window`` to the nearest obstacle cell."""
        key = (*window, self._version)
        if key == self._grid_key:
            return self._grid
        i0, j0, i1, j1 = window
        occupied = np.zeros((j1 - j0, i1 - i0), dtype=bool)
        if self._cells:
            keys = np.fromiter(self._cells, dtype=np.int64, count=len(self._cells))
            cells = np.stack([keys // _KEY_SPAN - _KEY_OFFSET, keys % _KEY_SPAN - _KEY_OFFSET], 1)
            ok = (cells[:, 0] >= i0) & (cells[:, 0] < i1) & (cells[:, 1] >= j0) & (cells[:, 1] < j1)
            occupied[cells[ok, 1] - j0, cells[ok, 0] - i0] = True
        if occupied.any():
            dist = ndimage.distance_transform_edt(~occupied) * CELL_M
        else:
            dist = np.full(occupied.shape, np.inf)
        self._grid_key, self._grid = key, dist
        return dist

    def hit_distance_grid(self, window: tuple[int, int, int, int]) -> np.ndarray:
        """Metres from each cell centre of ``window`` to the nearest obstacle point
        (exact, where :meth:`distance_grid` rounds each hit to its cell)."""
        key = (*window, self._version)
        if key == self._hit_grid_key:
            return self._hit_grid
        i0, j0, i1, j1 = window
        shape = (j1 - j0, i1 - i0)
        pts = self.points
        if len(pts):
            xs = (np.arange(i0, i1) + 0.5) * CELL_M
            ys = (np.arange(j0, j1) + 0.5) * CELL_M
            gx, gy = np.meshgrid(xs, ys)
            dist, _ = cKDTree(pts).query(np.stack([gx.ravel(), gy.ravel()], 1))
            dist = dist.reshape(shape)
        else:
            dist = np.full(shape, np.inf)
        self._hit_grid_key, self._hit_grid = key, dist
        return dist

    def clearance_free(self, p: Point, radius: float | None = None) -> bool:
        """True when ``p`` lies at least ``radius`` (the inflation radius by default)
        from every obstacle."""
        pts = self.points
        if not len(pts):
            return True
        r = self.inflation_m if radius is None else radius
        d2 = (pts[:, 0] - p[0]) ** 2 + (pts[:, 1] - p[1]) ** 2
        return bool(d2.min() >= r * r)

    def clear(self, p: Point, q: Point, exempt: float = 0.0, margin: float | None = None) -> bool:
        """True when the disc moving straight from ``p`` to ``q`` keeps clear of the
        obstacles (the first ``exempt`` metres excepted: the robot may start close)
        and comes no closer to a blocked spot than it starts. ``margin`` is the
        distance kept (the inflation radius and half a cell by default: hits sample
        a surface a beam spacing apart)."""
        pts = self.points
        if not len(pts):
            return True
        if self.blocked and not self._away_from_blocked(p, q):
            return False
        dx, dy = q[0] - p[0], q[1] - p[1]
        length2 = dx * dx + dy * dy
        rx, ry = pts[:, 0] - p[0], pts[:, 1] - p[1]
        t = np.clip((rx * dx + ry * dy) / length2, 0.0, 1.0) if length2 > 0 else np.zeros(len(pts))
        ex, ey = rx - t * dx, ry - t * dy
        if margin is None:
            margin = self.inflation_m + 0.5 * CELL_M
        near = ex * ex + ey * ey < margin * margin
        if exempt > 0 and length2 > 0:
            near &= t * math.sqrt(length2) >= exempt
        return not bool(near.any())

    def _away_from_blocked(self, p: Point, q: Point) -> bool:
        b = np.array(self.blocked)
        dx, dy = q[0] - p[0], q[1] - p[1]
        length2 = dx * dx + dy * dy
        rx, ry = b[:, 0] - p[0], b[:, 1] - p[1]
        t = np.clip((rx * dx + ry * dy) / length2, 0.0, 1.0) if length2 > 0 else np.zeros(len(b))
        closest = np.hypot(rx - t * dx, ry - t * dy)
        start = np.hypot(rx, ry)
        # The spot lies at an obstacle's edge: the lethal radius, so that a spot on
        # furniture beside the only passage (0.6 m wide) does not close it.
        margin = self.lethal_m
        return not bool(((closest < margin) & (closest < start - 1e-9)).any())

    def nearest_free(
        self, p: Point, window: tuple[int, int, int, int] | None = None
    ) -> Point | None:
        """The free cell centre nearest to ``p`` (``p`` itself when it is free): clear
        of the inflation if any cell is, else of the lethal radius."""
        if self.clearance_free(p):
            return p
        window = window or self._window([p])
        free = self.free_grid(window)
        if not free.any():
            free = self.free_grid(window, self.lethal_m)
        if not free.any():
            return None
        jj, ii = np.nonzero(free)
        xs = (window[0] + ii + 0.5) * CELL_M
        ys = (window[1] + jj + 0.5) * CELL_M
        k = int(np.argmin((xs - p[0]) ** 2 + (ys - p[1]) ** 2))
        return (float(xs[k]), float(ys[k]))

    def plan(self, start: Point, goal: Point) -> tuple[Point, ...] | None:
        """Waypoints from ``start`` to ``goal`` around the inflated obstacles.

        Straight when the segment is clear of the inflation; else an A* path over
        the cells clear of the inflation by half a cell's diagonal (a hit lies
        anywhere in its cell), or, when there is none, over the cells clear of the
        lethal radius, costlier the nearer it passes to an obstacle; pulled tight
        into a few waypoints (no shortcut passes nearer to an obstacle than the path
        it replaces). ``None`` when no path exists.
        """
        exempt = self.inflation_m + CELL_M
        if self.clear(start, goal, exempt):
            return (goal,)
        window = self._window([start, goal])
        way = self._plan_in(window, start, goal)
        if way is None:
            # The way round may lie farther out than the window's margin, as round a
            # table that fills a room's middle: plan again over all that was sensed
            # here, as move_base's global planner plans over its whole costmap.
            wide = self._sensed_window(start, goal)
            if wide != window:
                way = self._plan_in(wide, start, goal)
        return way

    def _plan_in(
        self, window: tuple[int, int, int, int], start: Point, goal: Point
    ) -> tuple[Point, ...] | None:
        way = self._plan_on(window, start, goal, self.distance_grid(window), self.inflation_m)
        if way is None and self.lethal_m < self.inflation_m:
            way = self._plan_on(window, start, goal, self.hit_distance_grid(window), self.lethal_m)
        return way

    def _sensed_window(self, start: Point, goal: Point) -> tuple[int, int, int, int]:
        """The plan window around ``start``, ``goal`` and every obstacle point
        sensed within :data:`_WIDE_WINDOW_M` of either, with the usual margin."""
        pts = self.points
        corners = [start, goal]
        if len(pts):
            near = (np.abs(pts - start).max(axis=1) <= _WIDE_WINDOW_M) | (
                np.abs(pts - goal).max(axis=1) <= _WIDE_WINDOW_M
            )
            if near.any():
                lo, hi = pts[near].min(axis=0), pts[near].max(axis=0)
                corners += [(float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))]
        return self._window(corners)

    def _plan_on(
        self,
        window: tuple[int, int, int, int],
        start: Point,
        goal: Point,
        dist: np.ndarray,
        lethal: float,
    ) -> tuple[Point, ...] | None:
        """An A* plan over the cells whose ``dist`` is at least ``lethal`` (with the
        inflation: plus half a cell's diagonal)."""
        exempt = self.inflation_m + CELL_M
        infl = self.inflation_m
        tight = lethal < infl
        if not tight:
            lethal = infl + _CELL_DOUBT_M
        # Below the inflation a cell counts when a point of it may keep the lethal
        # radius: a 0.6 m gap need not be centred on a cell (see _centred).
        free = dist >= (lethal - 0.5 * CELL_M if tight else lethal)
        i0, j0 = window[0], window[1]
        ny, nx = free.shape

        def cell(p: Point) -> tuple[int, int]:
            return (
                min(max(math.floor(p[1] / CELL_M) - j0, 0), ny - 1),
                min(max(math.floor(p[0] / CELL_M) - i0, 0), nx - 1),
            )

        s, g = cell(start), cell(goal)
        # The robot may stand within the lethal radius (after a contact): let it
        # leave by the cells near it that its disc can still occupy.
        near = _disc(free.shape, s, infl / CELL_M)
        free |= near & (dist >= 0.5 * min(lethal, infl))
        free[s] = True
        free[g] = free[g] or self.clearance_free(goal, min(lethal, infl))
        if not free[g]:
            return None
        span = max(infl - self.lethal_m, 1e-9)
        penalty = np.where(
            dist < infl, _INFLATED_COST * (1.0 + np.clip((infl - dist) / span, 0.0, 1.0)), 0.0
        )
        cells = _astar(free, penalty, s, g)
        if cells is None:
            return None
        points = [((i0 + i + 0.5) * CELL_M, (j0 + j + 0.5) * CELL_M) for j, i in cells]
        if tight:
            centred = self._centred(points, [float(dist[j, i]) for j, i in cells], start)
            if centred is None:
                return None
            points, room = centred
        else:
            # On the inflation's grid every cell has room (hits rounded to cells).
            room = [infl] * len(points)
        way: list[Point] = []
        anchor, anchor_exempt = start, exempt
        prev, low = points[0], room[0]
        for p, r in zip(points[1:], room[1:], strict=True):
            low = min(low, r)
            if not self.clear(anchor, p, anchor_exempt, self._margin(low)):
                way.append(prev)
                anchor, anchor_exempt, low = prev, 0.0, r
            prev = p
        if not self.clear(anchor, goal, anchor_exempt, self._margin(low)):
            way.append(prev)
        return (*way, goal)

    def _centred(
        self, points: list[Point], dist: list[float], start: Point
    ) -> tuple[list[Point], list[float]] | None:
        """Each path cell's centre moved, within its cell, to the point farthest from
        the hits where it lies within the inflation, with the distance each keeps;
        ``None`` when a cell holds no point clear of the lethal radius (but near
        ``start``, where the robot stands already)."""
        infl = self.inflation_m
        tight = [k for k, d in enumerate(dist) if d < infl]
        if not tight:
            return points, [min(d, infl) for d in dist]
        tree = cKDTree(self.points)
        offsets = np.linspace(-0.4, 0.4, 5) * CELL_M
        ox, oy = (a.ravel() for a in np.meshgrid(offsets, offsets))
        points, room = list(points), [min(d, infl) for d in dist]
        for k in tight:
            cand = np.stack([points[k][0] + ox, points[k][1] + oy], 1)
            d, _ = tree.query(cand)
            best = int(np.argmax(d))
            if d[best] < self.lethal_m and math.dist(points[k], start) > infl:
                return None
            points[k] = (float(cand[best, 0]), float(cand[best, 1]))
            room[k] = min(float(d[best]), infl)
        return points, room

    def _margin(self, room: float) -> float:
        """The margin a shortcut keeps where the path it replaces had ``room``."""
        if room >= self.inflation_m:
            return self.inflation_m + 0.5 * CELL_M
        return max(self.lethal_m, room - 0.5 * CELL_M)

    def depth(self, origin: Point, direction: Point, half_width: float, skip: float) -> float:
        """Metres from ``origin`` along the unit ``direction`` to the nearest obstacle
        point within ``half_width`` of that ray and beyond ``skip`` metres (how deep
        the space before a door is); infinite when none was seen."""
        pts = self.points
        if not len(pts):
            return math.inf
        rx, ry = pts[:, 0] - origin[0], pts[:, 1] - origin[1]
        along = rx * direction[0] + ry * direction[1]
        across = np.abs(ry * direction[0] - rx * direction[1])
        ahead = along[(along > skip) & (across < half_width)]
        return float(ahead.min()) if len(ahead) else math.inf

    def _here(self, pts: np.ndarray, robot_xy: Point) -> np.ndarray:
        """``pts`` without those behind the wall of a known door (in the next place,
        seen through the door's gap)."""
        for door_id in self.doors:
            frame = self.door_frame(door_id, robot_xy)
            if frame is not None and len(pts):
                (cx, cy), (nx, ny) = frame
                pts = pts[(pts[:, 0] - cx) * nx + (pts[:, 1] - cy) * ny > -_BEHIND_DOOR_M]
        return pts

    def frontier(self, robot_xy: Point, looked_from: list[Point], reach: float) -> Point | None:
        """The nearest end of a beam that hit nothing in this place and that no full
        turn at ``looked_from`` came within ``reach`` metres of, if any: where the
        place goes on beyond what the robot has seen."""
        if not self._open:
            return None
        ends = self._here(np.concatenate(self._open), robot_xy)
        if len(ends) and self._cells:
            # An end within a cell of an obstacle met the wall at the laser's range.
            cells = np.floor(ends / CELL_M).astype(np.int64)
            walls = np.fromiter(self._cells, dtype=np.int64, count=len(self._cells))
            touching = np.zeros(len(ends), dtype=bool)
            for di in (-2, -1, 0, 1, 2):
                for dj in (-2, -1, 0, 1, 2):
                    touching |= np.isin(_cell_keys(cells + np.array([di, dj])), walls)
            ends = ends[~touching]
        for q in looked_from:
            ends = ends[np.hypot(ends[:, 0] - q[0], ends[:, 1] - q[1]) > reach]
        if not len(ends):
            return None
        k = int(np.argmin(np.hypot(ends[:, 0] - robot_xy[0], ends[:, 1] - robot_xy[1])))
        return (float(ends[k, 0]), float(ends[k, 1]))

    def seen_free(self, window: tuple[int, int, int, int]) -> np.ndarray:
        """Cells ``(ny, nx)`` of ``window`` that a laser scan of this place showed free:
        inside a scan's fan, nearer than the nearer of the two beams around them
        reached, by a cell (the beams are a few degrees apart, so a cell between two
        counts as seen only as far as both went)."""
        i0, j0, i1, j1 = window
        seen = np.zeros((j1 - j0, i1 - i0), dtype=bool)
        xs = (np.arange(i0, i1) + 0.5) * CELL_M
        ys = (np.arange(j0, j1) + 0.5) * CELL_M
        for x, y, heading, angles, reach in self._scans:
            if len(angles) < 2:
                continue
            far = float(reach.max())
            ci = slice(*np.searchsorted(xs, (x - far, x + far)))
            cj = slice(*np.searchsorted(ys, (y - far, y + far)))
            dx = xs[ci][None, :] - x
            dy = ys[cj][:, None] - y
            bearing = (np.arctan2(dy, dx) - heading + math.pi) % (2 * math.pi) - math.pi
            k = np.clip(np.searchsorted(angles, bearing), 1, len(angles) - 1)
            nearer = np.minimum(reach[k - 1], reach[k])
            inside = (bearing >= angles[0]) & (bearing <= angles[-1])
            seen[cj, ci] |= inside & (np.hypot(dx, dy) <= nearer - CELL_M)
        return seen

    def hidden_frontier(
        self, robot_xy: Point, looked_from: list[Point], reach: float
    ) -> Point | None:
        """A free point beside the nearest space this place hides behind furniture,
        if any: seen-free cells next to unseen cells that lie clear of every hit by
        the inflation radius (room for the robot), within ``reach`` of where the
        robot turned once around (so the laser would have seen them, were nothing in
        the way) and inside the place's sensed extent; in runs of at least
        :data:`_HIDDEN_EDGE_M`, away from the doors' far sides. ``None`` when there
        is none. Unlike :meth:`frontier` (where beams ended in free space), this
        finds what a furniture's shadow hides, as a hallway whose far part lies
        behind shelves from both walls."""
        ext = self.extent(robot_xy)
        if ext is None or not looked_from or not self._scans:
            return None
        pad = 2 * CELL_M
        window = (
            math.floor((ext[0] - pad) / CELL_M),
            math.floor((ext[1] - pad) / CELL_M),
            math.ceil((ext[2] + pad) / CELL_M),
            math.ceil((ext[3] + pad) / CELL_M),
        )
        seen = self.seen_free(window)
        dist = self.distance_grid(window)
        unseen = ~seen & (dist > self.inflation_m)
        edge = seen & ndimage.binary_dilation(unseen) & (dist > self.lethal_m)
        if not edge.any():
            return None
        labels, n = ndimage.label(edge, structure=np.ones((3, 3), dtype=bool))
        sizes = np.bincount(labels.ravel(), minlength=n + 1)
        # Runs shorter than this are the gaps between sparse hits on a wall seen
        # at a grazing angle, not an opening into hidden space.
        min_cells = math.ceil(_HIDDEN_EDGE_M / CELL_M)
        i0, j0 = window[0], window[1]
        jj, ii = np.nonzero(edge & (sizes[labels] >= min_cells))
        if not len(jj):
            return None
        cells = np.stack([(i0 + ii + 0.5) * CELL_M, (j0 + jj + 0.5) * CELL_M], 1)
        cells = self._here(cells, robot_xy)
        inside = (
            (cells[:, 0] >= ext[0])
            & (cells[:, 0] <= ext[2])
            & (cells[:, 1] >= ext[1])
            & (cells[:, 1] <= ext[3])
        )
        cells = cells[inside]
        looked = np.array(looked_from)
        d = np.hypot(cells[:, None, 0] - looked[None, :, 0], cells[:, None, 1] - looked[None, :, 1])
        # Near enough to a full turn for the laser to reach, yet not where one was made.
        cells = cells[(d.min(axis=1) <= reach) & (d.min(axis=1) > 2 * self.inflation_m)]
        if not len(cells):
            return None
        k = int(np.argmin(np.hypot(cells[:, 0] - robot_xy[0], cells[:, 1] - robot_xy[1])))
        return (float(cells[k, 0]), float(cells[k, 1]))

    def extent(self, robot_xy: Point) -> tuple[float, float, float, float] | None:
        """The box ``(x0, y0, x1, y1)`` where the walls of this place were seen: the
        bulk of the obstacle hits, leaving out those behind the wall of a known door
        (seen through its gap, in the next place)."""
        pts = self._here(self.points, robot_xy)
        if len(pts) < 8:
            return None
        lo = np.percentile(pts, 2, axis=0)
        hi = np.percentile(pts, 98, axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


#: Cell indices are offset and packed into one integer key (|index| < 2**20 cells).
_KEY_OFFSET = 2**20
_KEY_SPAN = 2**21
#: :func:`_cell_keys` as one product: ``cells @ _KEY_WEIGHTS + _KEY_BASE``.
_KEY_WEIGHTS = np.array([_KEY_SPAN, 1], dtype=np.int64)
_KEY_BASE = _KEY_OFFSET * _KEY_SPAN + _KEY_OFFSET


def _cell_keys(cells: np.ndarray) -> np.ndarray:
    """One integer per cell ``(i, j)`` of ``cells (N, 2)``."""
    return (cells[:, 0] + _KEY_OFFSET) * _KEY_SPAN + (cells[:, 1] + _KEY_OFFSET)


def _fit_normal(points: np.ndarray) -> np.ndarray:
    """The unit normal of the line through ``points`` (total least squares: the
    principal axis of their covariance, in closed form), refitted on the points that
    lie close to it (a jamb's rounded end is left out)."""
    for _ in range(3):
        d = points - points.mean(axis=0)
        sxx, syy, sxy = float(d[:, 0] @ d[:, 0]), float(d[:, 1] @ d[:, 1]), float(d[:, 0] @ d[:, 1])
        angle = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
        n = np.array([-math.sin(angle), math.cos(angle)])
        near = np.abs(d @ n) < _WALL_REFIT_M
        if near.all() or near.sum() < _MIN_WALL_HITS:
            break
        points = points[near]
    return n


def _disc(shape: tuple[int, ...], c: tuple[int, int], r: float) -> np.ndarray:
    jj, ii = np.ogrid[: shape[0], : shape[1]]
    return (jj - c[0]) ** 2 + (ii - c[1]) ** 2 <= r * r


def _astar(
    free: np.ndarray, penalty: np.ndarray, s: tuple[int, int], g: tuple[int, int]
) -> list[tuple[int, int]] | None:
    """Cells of a cheapest 8-connected path from ``s`` to ``g`` over ``free`` cells
    (a step costs its length times one plus the entered cell's ``penalty``)."""
    ny, nx = free.shape
    gj, gi = g
    best = {s: 0.0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(math.hypot(s[0] - gj, s[1] - gi), 0.0, s)]
    while heap:
        _, cost, cur = heapq.heappop(heap)
        if cur == g:
            path = [cur]
            while cur in came:
                cur = came[cur]
                path.append(cur)
            return path[::-1]
        if cost > best.get(cur, math.inf):
            continue
        j, i = cur
        for dj, di, step in _NEIGHBOURS:
            jj, ii = j + dj, i + di
            if not (0 <= jj < ny and 0 <= ii < nx) or not free[jj, ii]:
                continue
            new = cost + step * (1.0 + penalty[jj, ii])
            nxt = (jj, ii)
            if new < best.get(nxt, math.inf):
                best[nxt] = new
                came[nxt] = cur
                heapq.heappush(heap, (new + math.hypot(jj - gj, ii - gi), new, nxt))
    return None
