"""The simulated house: a pymunk space of walls, furniture and a wheeled robot.

The robot is a dynamic disc driven as a unicycle the way pymunk drives top-down
vehicles: a kinematic control body moves at the commanded forward speed and turning
rate, and pulls the robot through a :class:`pymunk.PivotJoint` and a
:class:`pymunk.GearJoint` whose force and torque are bounded
(``drive_max_force_n``, ``drive_max_torque_nm``). The contact solver weighs the pull
against the walls inside each step, so the disc cannot be pushed through a wall, and
no Python code runs per physics step. Walls are static segments (radius = half the
wall thickness) with door gaps cut out; furniture are static boxes.

Sensors run at their configured rates (every few ticks), computed with numpy against
the cached static geometry (:mod:`wrra.envs.sensors`). The world is the robot's body:
its public sensor readings, velocity command and :meth:`World.tick` form the
:class:`~wrra.envs.robot.Robot` interface that the behaviors of
:mod:`wrra.envs.hlc` use; it runs no behavior itself.

>>> from wrra.envs.hlc import Controller
>>> from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
>>> layout = HouseLayout(
...     "two", (Room("a", "LivingRoom", Rect(0, 0, 4, 4)), Room("b", "Kitchen", Rect(4, 0, 8, 4))),
...     (Door("d1", ("a", "b"), (4.0, 2.0), 0.9),),
...     (HouseObject("sofa1", "Sofa", "a", (1.0, 3.3, 0.0), (1.6, 0.7)),),
...     Start("a", (2.0, 2.0, 0.0)), "Kitchen")
>>> world = World(layout)
>>> robot = Controller(world)
>>> robot.go_to_door("d1").outcome.value
'succeeded'
>>> robot.pass_door("d1").crossed_door, world.current_room()
('d1', 'b')
"""

from __future__ import annotations

import functools
import math
from array import array
from collections.abc import Callable
from typing import Any

import numpy as np

from wrra.angles import wrap_angle
from wrra.envs.config import WorldConfig
from wrra.envs.geometry import DoorGeometry, StaticGeometry, static_geometry
from wrra.envs.layout import HouseLayout
from wrra.envs.sensors import SensorSuite
from wrra.errors import WrraError
from wrra.perception.detections import (
    DoorDetection,
    ObjectDetection,
    Percept,
    Pose,
)

__all__ = ["World", "physics_step"]


class World:
    """A robot in a house: physics and sensors (the :class:`~wrra.envs.robot.Robot`).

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
        x, y, th = (float(v) for v in layout.start.pose)
        # Pickling rebuilds the space at the start pose and replays every tick's drive
        # command: pymunk's cached contacts and joint impulses cannot be restored
        # exactly, a replay reproduces them.
        self._log_v = array("d")
        self._log_w = array("d")
        self._v = 0.0
        self._w = 0.0
        self._attach()
        self.total_ticks = 0
        self.path_length = 0.0
        self.trajectory: list[tuple[float, float]] = [(float(x), float(y))]
        self._set_room(self._geo.room_at(x, y, layout.start.room) or layout.start.room)
        self._false_ids = [0]
        self._objects: tuple[ObjectDetection, ...] = ()
        self._doors: tuple[DoorDetection, ...] = ()
        self._laser = np.full(config.laser_beams, config.laser_range_m)
        self._laser.flags.writeable = False
        self._scans = 0
        self._odom = Pose(x, y, wrap_angle(th))
        self._read(laser=True, objects=True, doors=True)

    # -- construction and pickling ---------------------------------------------------

    def _attach(self) -> None:
        """Bind the cached static geometry, the derived constants and a new space."""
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
        self._dv = c.max_linear_accel_mps2 * c.dt_s
        self._dw = c.max_angular_accel_radps2 * c.dt_s
        self._vmax = c.max_linear_speed_mps
        self._wmax = c.max_angular_speed_radps
        self._window = None
        # A noise-free odometer read every tick is the pose itself: read when asked.
        self._odom_live = (
            self._p_odom == 1 and c.odometer_noise_m == 0 and c.odometer_noise_rad == 0
        )
        self._odom_at = -1
        t = getattr(self, "total_ticks", 0)
        # The cameras' and the laser's periods; the odometer is read on its own (it
        # may be due every tick, a frame every few).
        self._periods = (self._p_laser, self._p_obj, self._p_door)
        self._next_frame = min((t // p + 1) * p for p in self._periods)
        self._next_odom = math.inf if self._odom_live else (t // self._p_odom + 1) * self._p_odom
        self._space, self._body, self._control = self._build_space()
        self._step = physics_step(self._space, self._h)
        self._io = _BodyIO(self._body, self._control)
        # What the control body was last set to (see _pull).
        self._aim_v = self._aim_w = 0.0
        self._turned = False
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

    def _build_space(self) -> tuple[Any, Any, Any]:
        """A new space with the robot at rest at the start pose."""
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
            poly = pymunk.Poly(static, list(o.corners()))
            poly.friction = 0.0
            poly.elasticity = 0.0
            shapes.append(poly)
        space.add(*shapes)
        x, y, th = (float(v) for v in self.layout.start.pose)
        r = c.robot_radius_m
        body = pymunk.Body(c.robot_mass_kg, pymunk.moment_for_circle(c.robot_mass_kg, 0.0, r))
        body.position = (x, y)
        body.angle = th
        disc = pymunk.Circle(body, r)
        disc.friction = 0.0  # contacts push the disc, never turn it
        disc.elasticity = 0.0
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        control.position = (x, y)
        control.angle = th
        # Velocity motors (no position correction): max_bias 0.
        pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
        pivot.max_bias = 0.0
        pivot.max_force = c.drive_max_force_n
        gear = pymunk.GearJoint(control, body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = c.drive_max_torque_nm
        space.add(body, disc, control, pivot, gear)
        return space, body, control

    def _pull(self, v: float, w: float) -> None:
        """Set the control body's velocity for the command ``(v, w)`` and step.

        The control body is re-aimed along the robot's heading only when the speed
        changed or the robot turned since the last aim: a straight drive or a turn in
        place sets nothing, so a tick costs little more than the step.
        """
        io = self._io
        if v != self._aim_v or (v != 0.0 and self._turned):
            a = io.angle()
            io.set_velocity((v * math.cos(a), v * math.sin(a)))
            self._aim_v = v
            self._turned = False
        if w != self._aim_w:
            io.set_spin(w)
            self._aim_w = w
        if w != 0.0:
            self._turned = True
        if self._substeps == 1:
            self._step()
        else:
            for _ in range(self._substeps):
                self._step()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in _DERIVED}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._attach()
        pull = self._pull
        for v, w in zip(self._log_v, self._log_w, strict=True):
            pull(v, w)

    # -- the robot interface ---------------------------------------------------------

    @property
    def odometer(self) -> Pose:
        """The latest odometer reading."""
        if self._odom_live and self._odom_at != self.total_ticks:
            x, y = self._io.position()
            self._odom = Pose(x, y, wrap_angle(self._io.angle()))
            self._odom_at = self.total_ticks
        return self._odom

    @property
    def laser(self) -> np.ndarray:
        """The latest laser scan, one range in metres per beam (read only)."""
        return self._laser

    @property
    def laser_angles(self) -> np.ndarray:
        """Each laser beam's bearing in radians relative to the heading."""
        return self._sensors.laser_angles

    @property
    def laser_scans(self) -> int:
        """Laser scans taken since construction."""
        return self._scans

    @property
    def objects(self) -> tuple[ObjectDetection, ...]:
        """The object cameras' latest detections."""
        return self._objects

    @property
    def doors(self) -> tuple[DoorDetection, ...]:
        """The door camera's latest detections."""
        return self._doors

    @property
    def velocity(self) -> tuple[float, float]:
        """The commanded forward speed (m/s) and turning rate (rad/s), within limits."""
        return (self._v, self._w)

    def at_door(self) -> str | None:
        """The door marker the robot stands in front of and faces, if any."""
        c = self.config
        x, y = self._body.position
        th = self._io.angle()
        best, best_d = None, math.inf
        for did in self._geo.room_doors.get(self._room, ()):
            dg = self._geo.doors[did]
            fx, fy = dg.front(self._room, self._front_distance(dg))
            dist = math.hypot(fx - x, fy - y)
            if dist > c.at_door_distance_m or dist >= best_d:
                continue
            face = math.atan2(dg.center[1] - y, dg.center[0] - x)
            if abs(wrap_angle(face - th)) <= c.at_door_heading_rad:
                best, best_d = did, dist
        return best

    def _front_distance(self, dg: DoorGeometry) -> float:
        """How far from ``dg``'s centre its front lies in the current room:
        ``door_front_m``, or in a room shallower than twice that (a 1 m room), the
        middle between the door's wall and the opposite wall's face."""
        rect = self._geo.rooms[self._room].rect
        depth = rect.x1 - rect.x0 if dg.axis == "x" else rect.y1 - rect.y0
        return min(self.config.door_front_m, 0.5 * (depth - self._geo.wall_radius))

    def sense(self) -> Percept:
        """Read every sensor now."""
        self._read(laser=True, objects=True, doors=True)
        x, y = self._body.position
        self._odom = self._sensors.odometer(float(x), float(y), self._body.angle, self.rng)
        return self.percept()

    def percept(self) -> Percept:
        """The latest reading of every sensor, without reading them again."""
        return Percept(
            self._objects, self._doors, self.odometer, self.at_door(), self._laser.copy()
        )

    def tick(self, v: float, w: float) -> bool:
        """Advance one control tick commanding forward speed ``v`` and turning rate ``w``.

        The command is clipped to the speed limits and approached within the
        acceleration limits. Sensors due at the new tick are read.

        Returns:
            True when a camera or the laser produced a new frame.
        """
        vmax, wmax, dvm, dwm = self._vmax, self._wmax, self._dv, self._dw
        v = vmax if v > vmax else -vmax if v < -vmax else v
        w = wmax if w > wmax else -wmax if w < -wmax else w
        dv, dw = v - self._v, w - self._w
        v = self._v = self._v + (dvm if dv > dvm else -dvm if dv < -dvm else dv)
        w = self._w = self._w + (dwm if dw > dwm else -dwm if dw < -dwm else dw)
        self._log_v.append(v)
        self._log_w.append(w)
        self._pull(v, w)
        io = self._io
        x, y = io.position()
        px, py = self.trajectory[-1]
        self.path_length += math.hypot(x - px, y - py)
        self.trajectory.append((x, y))
        t = self.total_ticks = self.total_ticks + 1
        x0, y0, x1, y1 = self._room_box
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            self._moved_room(x, y)
        if t >= self._next_odom:
            self._next_odom = t + self._p_odom
            self._odom = self._sensors.odometer(x, y, io.angle(), self.rng)
        if t < self._next_frame:
            return False
        self._next_frame = min((t // p + 1) * p for p in self._periods)
        lz, ob, do = t % self._p_laser == 0, t % self._p_obj == 0, t % self._p_door == 0
        if lz or ob or do:
            self._read(laser=lz, objects=ob, doors=do)
            return True
        return False

    # -- ground truth (for the env, the oracle, rendering and tests) -------------------

    @property
    def pose(self) -> Pose:
        """The robot's true pose (heading wrapped into ``[-pi, pi)``)."""
        x, y = self._body.position
        return Pose(float(x), float(y), wrap_angle(self._body.angle))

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

    def current_room(self) -> str | None:
        """The id of the room whose rectangle holds the robot's centre."""
        return self._room

    # -- internals -------------------------------------------------------------------

    def _read(self, *, laser: bool, objects: bool, doors: bool) -> None:
        x, y = self.trajectory[-1]
        th = self._io.angle()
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
            frame.laser.flags.writeable = False
            self._laser = frame.laser
            self._scans += 1
        if frame.objects is not None:
            self._objects = frame.objects
        if frame.doors is not None:
            self._doors = frame.doors

    def _set_room(self, room: str) -> None:
        self._room = room
        r = self._geo.rooms[room].rect
        self._room_box = (r.x0, r.y0, r.x1, r.y1)

    def _moved_room(self, x: float, y: float) -> None:
        new = self._geo.room_at(x, y)
        if new is not None and new != self._room:
            self._set_room(new)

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
    {"_geo", "_sensors", "_body", "_control", "_window", "_p_obj", "_p_door", "_p_laser"}
    | {"_p_odom", "_h", "_dv", "_dw", "_vmax", "_wmax", "_next_frame", "_room_box", "_space"}
    | {"_substeps", "_io", "_aim_v", "_aim_w", "_turned", "_odom_live", "_odom_at"}
    | {"_periods", "_step", "_next_odom"}
)


def physics_step(space: Any, h: float) -> Callable[[], None]:
    """One bare physics step of ``space`` by ``h`` seconds, as a call without arguments.

    It calls chipmunk's ``cpSpaceStep`` through pymunk's cffi binding when pymunk
    exposes it: ``Space.step`` adds Python bookkeeping around it (mass checks, shapes
    added or removed during the step, post-step callbacks) that costs about as much as
    the step itself here and that the world never needs, since nothing is added or
    removed while it steps. Otherwise it is ``space.step``.
    """
    try:
        from pymunk._chipmunk_cffi import lib

        raw, step = space._space, lib.cpSpaceStep
    except (ImportError, AttributeError):  # another pymunk: the public way
        return functools.partial(space.step, h)
    return functools.partial(step, raw, h)


class _BodyIO:
    """Fast access to the robot's position and heading and the control body's
    velocities, through pymunk's cffi binding of chipmunk when pymunk exposes it
    (``Body.position`` builds a ``Vec2d`` per call, the largest cost of a tick after
    the step itself); through the public properties otherwise."""

    def __init__(self, body: Any, control: Any) -> None:
        try:
            from pymunk._chipmunk_cffi import lib

            b, c = body._body, control._body
            get_pos, get_angle = lib.cpBodyGetPosition, lib.cpBodyGetAngle
            set_vel, set_spin = lib.cpBodySetVelocity, lib.cpBodySetAngularVelocity
            get_pos(b)
        except (ImportError, AttributeError, TypeError):  # another pymunk: the public way
            self.position = lambda: tuple(body.position)
            self.angle = lambda: body.angle
            self.set_velocity = lambda vel: setattr(control, "velocity", vel)
            self.set_spin = lambda w: setattr(control, "angular_velocity", w)
            return

        def position() -> tuple[float, float]:
            p = get_pos(b)
            return (p.x, p.y)

        self.position = position
        self.angle = lambda: get_angle(b)
        self.set_velocity = lambda vel: set_vel(c, vel)
        self.set_spin = lambda w: set_spin(c, w)
