"""The simulated house: a pymunk space of walls, furniture and a wheeled robot.

The robot is a dynamic disc driven as a unicycle: each tick the low-level controller
asks for a forward speed and a turning rate, the world bounds them (speed and
acceleration limits) and a pymunk velocity function applies them inside the step, so
the contact solver corrects the velocity before positions are integrated and the disc
cannot be pushed through a wall. Walls are static segments (radius = half the wall
thickness) with door gaps cut out; furniture are static boxes.

Sensors run at their configured rates (every few ticks), computed with numpy against
the cached static geometry (:mod:`wrra.envs.sensors`). Behaviors are run by the
high- and low-level controllers of :mod:`wrra.envs.actuation`.

>>> from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
>>> layout = HouseLayout(
...     "two", (Room("a", "LivingRoom", Rect(0, 0, 4, 4)), Room("b", "Kitchen", Rect(4, 0, 8, 4))),
...     (Door("d1", ("a", "b"), (4.0, 2.0), 0.9),),
...     (HouseObject("sofa1", "Sofa", "a", (1.0, 3.3, 0.0), (1.6, 0.7)),),
...     Start("a", (2.0, 2.0, 0.0)), "Kitchen")
>>> world = World(layout)
>>> world.go_to_door("d1").outcome.value
'succeeded'
>>> world.pass_door("d1").crossed_door, world.current_room()
('d1', 'b')
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wrra.envs import actuation
from wrra.envs.config import WorldConfig
from wrra.envs.geometry import StaticGeometry, static_geometry
from wrra.envs.layout import HouseLayout
from wrra.envs.sensors import SensorSuite
from wrra.errors import WrraError
from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Percept,
    Pose,
)

__all__ = ["World"]

_TWO_PI = 2.0 * math.pi


class _Drive:
    """The robot's pymunk velocity function: applies the current unicycle command.

    A module-level class (not a closure) so that the space pickles with it.
    """

    __slots__ = ("v", "w")

    def __init__(self) -> None:
        self.v = 0.0
        self.w = 0.0

    def __call__(self, body: Any, gravity: Any, damping: float, dt: float) -> None:
        a = body.angle
        body.velocity = (self.v * math.cos(a), self.v * math.sin(a))
        body.angular_velocity = self.w

    def __getstate__(self) -> tuple[float, float]:
        return (self.v, self.w)

    def __setstate__(self, state: tuple[float, float]) -> None:
        self.v, self.w = state


class _Contacts:
    """Counts the robot's contacts through pymunk's begin/separate callbacks."""

    def __init__(self) -> None:
        self.touching = 0
        self.events = 0

    def begin(self, arbiter: Any, space: Any, data: Any) -> None:
        self.touching += 1
        self.events += 1

    def separate(self, arbiter: Any, space: Any, data: Any) -> None:
        self.touching -= 1
        self.events += 1


class World:
    """A robot in a house: physics, sensors and the four behaviors.

    Args:
        layout: The house (walls, doors, furniture, start pose).
        config: World parameters; the defaults when ``None``.
        rng: The source of every random draw (sensor noise, false detections);
            ``numpy.random.default_rng(0)`` when ``None``. The noise-free default
            config draws nothing.

    Attributes:
        total_ticks: Control ticks since construction.
        path_length: Metres driven since construction.
        trajectory: The robot's centre after every tick, starting with the start pose.
    """

    def __init__(
        self,
        layout: HouseLayout,
        config: WorldConfig | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not isinstance(layout, HouseLayout):
            raise TypeError(f"World: layout must be a HouseLayout, got {type(layout).__name__}")
        if config is None:
            config = WorldConfig()
        if not isinstance(config, WorldConfig):
            raise TypeError(f"World: config must be a WorldConfig, got {type(config).__name__}")
        self.layout = layout
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._attach()
        x, y, th = (float(v) for v in layout.start.pose)
        self._space, self._body, self._drive, self._contacts = self._build_space(
            (x, y, th, 0.0, 0.0)
        )
        # Pickling rebuilds the space from the last tick without contacts (``_clean``:
        # x, y, angle, v, w) and replays the drive commands since (``_log``): pymunk's
        # cached contacts cannot be restored exactly, a contact-free state can.
        self._clean = (x, y, th, 0.0, 0.0)
        self._log: list[tuple[float, float]] = []
        self._dirty_until = -1
        self._events_seen = 0
        self.total_ticks = 0
        self.path_length = 0.0
        self.trajectory: list[tuple[float, float]] = [(float(x), float(y))]
        self._set_room(self._geo.room_at(x, y, layout.start.room) or layout.start.room)
        self._false_ids = [0]
        self._known_doors: dict[str, tuple[float, float]] = {}
        # Set once this room has been searched for doors from its look points.
        self._doors_surveyed = False
        self._objects: tuple[ObjectDetection, ...] = ()
        self._doors: tuple[DoorDetection, ...] = ()
        self._laser = np.full(config.laser_beams, config.laser_range_m)
        self._front_free = config.laser_range_m
        self._front_free_at = 0.0
        self._odom = Pose(float(x), float(y), _wrap(layout.start.pose[2]))
        # Per-behavior bookkeeping (None outside a behavior).
        self._seen: dict[str, ObjectDetection] | None = None
        self._seen_before: dict[str, ObjectDetection] | None = None
        self._crossed: str | None = None
        self._read(laser=True, objects=True, doors=True)

    # -- construction and pickling ---------------------------------------------------

    def _attach(self) -> None:
        """Bind the cached static geometry and the derived constants."""
        c = self.config
        max_range = max(c.object_camera_range_m, c.door_camera_range_m, c.laser_range_m)
        self._geo: StaticGeometry = static_geometry(self.layout, c.wall_thickness_m, max_range)
        self._sensors = SensorSuite(c, self._geo, self._false_classes())
        self._p_obj = c.period_ticks(c.object_camera_rate_hz)
        self._p_door = c.period_ticks(c.door_camera_rate_hz)
        self._p_laser = c.period_ticks(c.laser_rate_hz)
        self._p_odom = c.period_ticks(c.odometer_rate_hz)
        self._h = c.dt_s / c.substeps
        self._substeps = c.substeps
        # Cached contacts outlive a separation by the space's persistence (3 steps).
        self._persist_ticks = math.ceil(5 / c.substeps)
        self._dv = c.max_linear_accel_mps2 * c.dt_s
        self._dw = c.max_angular_accel_radps2 * c.dt_s
        self._window = None
        t = getattr(self, "total_ticks", 0)
        periods = (self._p_laser, self._p_obj, self._p_door, self._p_odom)
        self._next_frame = min((t // p + 1) * p for p in periods)
        if hasattr(self, "_room"):
            self._set_room(self._room)

    def _false_classes(self) -> tuple[str, ...]:
        c = self.config
        if c.false_detection_rate <= 0:
            return ()
        if c.false_detection_classes:
            return tuple(sorted(set(c.false_detection_classes)))
        try:  # the knowledge base's object classes
            from wrra.kb import OmicsKB

            return tuple(sorted(OmicsKB.load().objects))
        except (ImportError, OSError, WrraError):  # no usable knowledge base here
            return tuple(sorted({o.object_class for o in self.layout.objects}))

    def _build_space(
        self, state: tuple[float, float, float, float, float]
    ) -> tuple[Any, Any, _Drive, _Contacts]:
        """A new space with the robot at rest-free ``state = (x, y, angle, v, w)``."""
        import pymunk

        c = self.config
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.damping = 1.0
        space.iterations = c.solver_iterations
        space.collision_slop = c.collision_slop_m
        static = space.static_body
        shapes = []
        for x0, y0, x1, y1 in self._geo.walls:
            s = pymunk.Segment(static, (x0, y0), (x1, y1), c.wall_radius_m)
            s.friction = 0.0
            s.elasticity = 0.0
            shapes.append(s)
        for o in self.layout.objects:
            poly = pymunk.Poly(static, list(o.corners()) if hasattr(o, "corners") else _corners(o))
            poly.friction = 0.0
            poly.elasticity = 0.0
            shapes.append(poly)
        space.add(*shapes)
        # An infinite moment: contacts never turn the base, only the drive does.
        body = pymunk.Body(c.robot_mass_kg, float("inf"))
        x, y, th, v, w = state
        body.position = (x, y)
        body.angle = th
        # After a contact-free step the velocity function's output is the velocity.
        body.velocity = (v * math.cos(th), v * math.sin(th))
        body.angular_velocity = w
        disc = pymunk.Circle(body, c.robot_radius_m)
        disc.friction = 0.0
        disc.elasticity = 0.0
        drive = _Drive()
        drive.v, drive.w = v, w
        body.velocity_func = drive
        space.add(body, disc)
        contacts = _Contacts()
        space.on_collision(None, None, begin=contacts.begin, separate=contacts.separate)
        return space, body, drive, contacts

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in _DERIVED}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._attach()
        self._space, self._body, self._drive, self._contacts = self._build_space(self._clean)
        step, h, drive = self._space.step, self._h, self._drive
        for v, w in self._log:
            drive.v, drive.w = v, w
            for _ in range(self.config.substeps):
                step(h)
        self._events_seen = self._contacts.events

    # -- state ---------------------------------------------------------------------

    @property
    def pose(self) -> Pose:
        """The robot's true pose (heading wrapped into ``[-pi, pi)``)."""
        x, y = self._body.position
        return Pose(float(x), float(y), _wrap(self._body.angle))

    @property
    def sim_time(self) -> float:
        """Simulated seconds since construction."""
        return self.total_ticks * self.config.dt_s

    @property
    def space(self) -> Any:
        """The pymunk space (for benchmarks and inspection; do not step it directly)."""
        return self._space

    @property
    def geometry(self) -> StaticGeometry:
        """The layout's cached static geometry."""
        return self._geo

    @property
    def velocity(self) -> tuple[float, float]:
        """The commanded forward speed (m/s) and turning rate (rad/s)."""
        return (self._drive.v, self._drive.w)

    def current_room(self) -> str | None:
        """The id of the room whose rectangle holds the robot's centre."""
        return self._room

    def at_door(self) -> str | None:
        """The door of the current room whose front the robot stands at and faces."""
        c = self.config
        x, y = self._body.position
        th = self._body.angle
        best, best_d = None, math.inf
        for did in self._geo.room_doors.get(self._room, ()):
            dg = self._geo.doors[did]
            fx, fy = dg.front(self._room, c.door_front_m)
            dist = math.hypot(fx - x, fy - y)
            if dist > c.at_door_distance_m or dist >= best_d:
                continue
            face = math.atan2(dg.center[1] - y, dg.center[0] - x)
            if abs(_wrap(face - th)) <= c.at_door_heading_rad:
                best, best_d = did, dist
        return best

    # -- sensing -------------------------------------------------------------------

    def sense(self) -> Percept:
        """Read every sensor now."""
        self._read(laser=True, objects=True, doors=True)
        x, y = self._body.position
        self._odom = self._sensors.odometer(float(x), float(y), self._body.angle, self.rng)
        return self.percept()

    def percept(self) -> Percept:
        """The latest reading of every sensor, without reading them again."""
        return Percept(self._objects, self._doors, self._odom, self.at_door(), self._laser.copy())

    def _read(self, *, laser: bool, objects: bool, doors: bool) -> None:
        x, y = self.trajectory[-1]
        th = self._body.angle
        frame = self._sensors.read(
            self._geo.view(self._room),
            x,
            y,
            th,
            self.rng,
            laser=laser,
            objects=objects,
            doors=doors,
            false_ids=self._false_ids,
        )
        if frame.laser is not None:
            self._laser = frame.laser
            self._front_free = actuation.front_free(self, frame.laser)
            self._front_free_at = self.path_length
        if frame.objects is not None:
            self._objects = frame.objects
            if self._seen is not None:
                for det in frame.objects:
                    self._seen.setdefault(det.object_id, det)
        if frame.doors is not None:
            self._doors = frame.doors
            for det in frame.doors:
                a = th + det.bearing
                self._known_doors[det.door_id] = (
                    x + det.range * math.cos(a),
                    y + det.range * math.sin(a),
                )

    # -- physics -------------------------------------------------------------------

    def tick(self, v: float, w: float) -> bool:
        """Advance one control tick commanding forward speed ``v`` and turning rate ``w``.

        The command is clipped to the speed limits and approached within the
        acceleration limits. Sensors due at the new tick are read.

        Returns:
            True when a camera or the laser produced a new frame.
        """
        c = self.config
        d = self._drive
        vmax, wmax = c.max_linear_speed_mps, c.max_angular_speed_radps
        v = vmax if v > vmax else -vmax if v < -vmax else v
        w = wmax if w > wmax else -wmax if w < -wmax else w
        dv, dw = v - d.v, w - d.w
        d.v += self._dv if dv > self._dv else -self._dv if dv < -self._dv else dv
        d.w += self._dw if dw > self._dw else -self._dw if dw < -self._dw else dw
        if self._substeps == 1:
            self._space.step(self._h)
        else:
            for _ in range(self._substeps):
                self._space.step(self._h)
        x, y = self._body.position
        px, py = self.trajectory[-1]
        self.path_length += math.hypot(x - px, y - py)
        self.trajectory.append((x, y))
        t = self.total_ticks = self.total_ticks + 1
        contacts = self._contacts
        if contacts.touching or contacts.events != self._events_seen:
            self._events_seen = contacts.events
            self._dirty_until = t + self._persist_ticks
        if t > self._dirty_until:
            self._clean = (x, y, self._body.angle, d.v, d.w)
            if self._log:
                self._log = []
        else:
            self._log.append((d.v, d.w))
        x0, y0, x1, y1 = self._room_box
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            self._moved_room(x, y)
        if t < self._next_frame:
            return False
        periods = (self._p_laser, self._p_obj, self._p_door, self._p_odom)
        self._next_frame = min((t // p + 1) * p for p in periods)
        if t % self._p_odom == 0:
            self._odom = self._sensors.odometer(x, y, self._body.angle, self.rng)
        lz, ob, do = t % self._p_laser == 0, t % self._p_obj == 0, t % self._p_door == 0
        if lz or ob or do:
            self._read(laser=lz, objects=ob, doors=do)
            return True
        return False

    def _set_room(self, room: str) -> None:
        self._room = room
        r = self._geo.rooms[room].rect
        self._room_box = (r.x0, r.y0, r.x1, r.y1)

    def _moved_room(self, x: float, y: float) -> None:
        new = self._geo.room_at(x, y)
        if new is None or new == self._room:
            return
        old = self._room
        self._set_room(new)
        self._known_doors = {}
        self._doors_surveyed = False
        joins = [did for did in self._geo.room_doors[old] if self._geo.doors[did].other(old) == new]
        door = min(
            joins,
            key=lambda k: math.hypot(
                self._geo.doors[k].center[0] - x, self._geo.doors[k].center[1] - y
            ),
            default=None,
        )
        if self._seen is not None:
            for k, det in self._seen.items():
                self._seen_before.setdefault(k, det)  # type: ignore[union-attr]
            self._seen = {}
            self._crossed = door

    # -- behaviors -----------------------------------------------------------------

    def find_door(self, ignore: frozenset[str] = frozenset()) -> BehaviorResult:
        """findDoor(): turn in place (then from the room centre) until a door not in
        ``ignore`` is seen."""
        return actuation.find_door(self, frozenset(ignore))

    def go_to_door(self, door_id: str) -> BehaviorResult:
        """goToDoor(d): drive to the front of door ``d`` (seen or known) and face it."""
        return actuation.go_to_door(self, door_id)

    def pass_door(self, door_id: str) -> BehaviorResult:
        """goToNextPlace(p): from the front of ``door_id`` pass into the adjacent room."""
        return actuation.pass_door(self, door_id)

    def explore(self) -> BehaviorResult:
        """exploration(): look around the room (and from its centre if it is large)."""
        return actuation.explore(self)

    # -- rendering -------------------------------------------------------------------

    def render(self, width: int = 640, mode: str = "rgb_array", **kwargs: Any) -> np.ndarray:
        """Draw the house, the robot, its camera cones and trajectory.

        Args:
            width: Image width in pixels (the height follows the house's aspect).
            mode: ``"rgb_array"`` returns the image; ``"human"`` also shows it in a
                window (needs the ``render`` extra: pygame).
            **kwargs: Passed to :func:`wrra.envs.render.render_world`.

        Returns:
            An ``(H, W, 3)`` ``uint8`` image.
        """
        from wrra.envs import render

        frame = render.render_world(self, width=width, **kwargs)
        if mode == "human":
            if self._window is None:
                self._window = render.HumanWindow(title=f"wrra: {self.layout.name}")
            self._window.show(frame)
        elif mode != "rgb_array":
            raise ValueError(f"World.render: mode must be 'rgb_array' or 'human', got {mode!r}")
        return frame


_DERIVED = frozenset(
    {"_geo", "_sensors", "_body", "_drive", "_window", "_p_obj", "_p_door", "_p_laser"}
    | {"_p_odom", "_h", "_dv", "_dw", "_next_frame", "_room_box", "_space", "_contacts"}
    | {"_persist_ticks", "_substeps"}
)


def _wrap(a: float) -> float:
    return (a + math.pi) % _TWO_PI - math.pi


def _corners(o: Any) -> list[tuple[float, float]]:
    x, y, th = o.pose
    hw, hd = o.footprint[0] / 2.0, o.footprint[1] / 2.0
    c, s = math.cos(th), math.sin(th)
    return [
        (x + c * u - s * v, y + s * u + c * v)
        for u, v in ((-hw, -hd), (hw, -hd), (hw, hd), (-hw, hd))
    ]
