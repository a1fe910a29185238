"""Situation inference: sensor records + place inference + semantic map → situation.

:class:`SituationInference` keeps the semantic map of one episode and turns each
behavior's result into the ground relational situation of the paper (section 3,
situations 1 to 5). Constants are lower case; room constants come from
``wrra.kb.constant_name`` (``"LivingRoom"`` → ``livingroom``).

Vocabulary, for the current place ``P``:

* Places are ``p1``, ``p2``, ... in order of first sighting; the robot starts in
  ``p1``. Doors keep their layout ids. A door is *visited* once the robot has
  passed through it, in either direction (a global flag).
* Each object detection is placed from the pose estimate of its frame
  (:mod:`wrra.perception.pose_estimate`) and assigned to the place it lies in
  (:mod:`wrra.perception.placement`): ``P``, or the place beyond a door of ``P``
  it was seen through (a new place, glimpsed only, when that door was never
  passed). The objects of ``P`` are those seen while the robot was in ``P``, over
  all its visits; its believed room is the argmax of
  ``kb.room_posterior([class of each object], prior="uniform")``. Glimpsed objects
  give the places beyond doors their beliefs (in the semantic map and the
  ``targetLikelyBehind`` atoms); the robot's own place is judged only by what it
  saw in it. Once the robot has been in a glimpsed place, an object glimpsed into it
  that lies outside the laser's extent of it (seen on through a second door) is
  taken out of it.
* A place is recognised when the robot comes back to it (by another door, or
  after a place was named for it): a door marker seen with the face another place
  saw it with (same side of the wall), or with the opposite face (that place is
  beyond the door), or an object seen again from inside while the pose estimate
  lies well inside that place's laser extent (:data:`REIDENTIFY_INSIDE_M`). The
  two places are merged, objects, doors, links and extents together.
* ``P`` has no object: ``inUnknownRoom()``. Until an ``exploration()`` has been run
  in ``P`` this is the whole situation (the paper's situation 4); once an
  exploration there found nothing, the door atoms below are added, so a room
  without objects does not trap the robot.
* ``P`` has objects, believed room ``r`` with posterior at least
  :data:`BELIEF_THRESHOLD`: ``inRoom(r)``; if ``r`` is the target class,
  ``inTargetRoom()`` and nothing else (the paper's situation 5, terminal);
  otherwise ``nonTargetRoom(r)`` plus the door atoms. Below the threshold,
  ``uncertainRoom()`` plus the door atoms, so the robot looks further instead of
  committing; once ``P`` has been explored (no more to look at), the most likely
  room is taken whatever its posterior. At reset the situation is never terminal: a
  start that looks like the target says ``uncertainRoom()`` until a behavior has been
  run.
* Door atoms: ``seeDoors()`` if the door camera sees a door now, else
  ``seeNoDoors()``; ``seeNonVisitedDoor(d)`` / ``seeVisitedDoor(d)`` for each door
  ``d`` seen now. A door is seen now when the last frame detected it, or one of
  the last :data:`DOOR_TRACK_FRAMES` door-camera frames of the behavior did (after
  any door crossing) and, from the current pose estimate, it lies no further off
  the camera's axis and no further away than it did then, up to the jitter of a
  noisy estimate (:data:`TRACK_SLACK`; so it is still in view): one frame that
  misses a marker in front of the robot does not take the door away.
  ``allDoorsVisited()`` if ``P``'s doors have been surveyed (an ``exploration()``
  ran in ``P``, or a ``findDoor()`` there searched in vain), ``P`` has a known door
  (one ever seen while in ``P``, also during a behavior) and every known door of
  ``P`` is visited, else ``notAllDoorsVisited()`` — so a robot that entered through
  a door and has not looked around yet does not take that one
  door for all of them; and, if the robot is at a door ``d`` it sees now,
  ``seeNextPlace(q)`` with ``q`` the place beyond ``d``: the known one if ``d`` was
  passed (or looked through) from ``P`` before, else a new place id reserved now
  and used when the robot then passes ``d``. For each door ``d`` of ``P`` (seen
  now, or from ``P`` before) whose place beyond was glimpsed but not entered:
  ``targetLikelyBehind(d)`` when its
  objects give the target class a posterior of at least :data:`BEHIND_THRESHOLD`,
  ``targetUnlikelyBehind(d)`` when they make another class its room at
  :data:`BELIEF_THRESHOLD`.

Valid behaviors (none in a terminal situation): ``findDoor()``, ``exploration()``,
``goToDoor(d)`` for each door seen now and ``goToNextPlace(q)`` for the
``seeNextPlace(q)`` atom, sorted by their text.

>>> from wrra.perception.detections import ObjectDetection, Percept, Pose
>>> class Kb:
...     rooms = ("Kitchen", "LivingRoom")
...     def room_posterior(self, objects, prior="uniform"):
...         return {"Kitchen": 0.2, "LivingRoom": 0.8}
>>> inference = SituationInference(Kb(), "Kitchen")
>>> sofa = ObjectDetection("sofa1", "Sofa", bearing=0.1, range=2.0)
>>> print(inference.reset(Percept((sofa,), (), Pose(0.0, 0.0, 0.0))))
inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from functools import lru_cache

import numpy as np

from wrra.angles import wrap_angle
from wrra.errors import UnknownConceptError
from wrra.kb.names import constant_name
from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.place_inference import PlaceBelief, PlaceInference, RoomKB
from wrra.perception.placement import PlaceExtent, classify, detection_point
from wrra.perception.pose_estimate import PoseEstimator
from wrra.perception.semantic_map import MapBuilder, PerceptionError, SemanticMap
from wrra.relational.logic import Atom, Situation

__all__ = [
    "BEHIND_THRESHOLD",
    "BELIEF_THRESHOLD",
    "CROSSING_ZONE_M",
    "DOOR_TRACK_FRAMES",
    "FACE_SIDE_M",
    "GAP_ZONE_M",
    "REIDENTIFY_INSIDE_M",
    "TRACK_SLACK",
    "SituationInference",
]

#: ``inRoom(r)`` (and ``inTargetRoom()``) hold only when the place's posterior of
#: ``r`` reaches this: ``r`` is more likely than every other room type together.
#: Below it the situation says ``uncertainRoom()`` and keeps the door atoms.
BELIEF_THRESHOLD = 0.5
#: ``targetLikelyBehind(d)`` holds when the objects glimpsed through ``d`` give the
#: target type at least this posterior; ``targetUnlikelyBehind(d)`` when they make
#: another type confidently (``BELIEF_THRESHOLD``) the place beyond.
BEHIND_THRESHOLD = 0.5
#: An object seen again marks a place mapped before only while the pose estimate lies
#: this far (metres) inside that place's laser extent: an object misplaced across a
#: wall lies near it, the robot standing in the room beyond does not.
REIDENTIFY_INSIDE_M = 0.3
#: A door marker's face identifies the place it is seen from only while the pose
#: estimate lies this far (metres) on the side the face points to (a door's front is
#: 0.7 m from it; just after a crossing the estimate may still be on the old side).
FACE_SIDE_M = 0.3
#: While a behavior passes a door, the marker faces seen within this distance
#: (metres) of its wall line identify no place (the estimate may be on the wrong
#: side of it).
CROSSING_ZONE_M = 0.5
#: The cameras show the doors of the room the robot's centre is in. With the pose
#: estimate inside the gap of a door of the place the behavior started in, and no
#: crossing counted, that may be the room beyond when the estimate lies across the
#: door's wall line from where the behavior started (a pass that backed out), or on
#: this side closer to the line than three standard deviations of the estimate
#: relative to the door's marker; either way at most this far (metres) from the line.
#: The other doors seen from there are given to no place.
GAP_ZONE_M = 0.25
#: The half width (metres) of a door's gap whose marker did not encode its width.
_DEFAULT_HALF_GAP_M = 0.5
#: Sightings of an object from a place are kept from origins at least this far apart
#: (metres), at most :data:`SIGHTINGS_KEPT` of them: one sighting from the doorway, where
#: a noisy estimate of another door's wall line can put the robot on its far side, must
#: not decide on its own that an object lies beyond a wall.
SIGHTING_SPACING_M = 0.5
#: The most sightings kept per object and place (the first ones far enough apart).
SIGHTINGS_KEPT = 6
#: A door detected in one of this many last door-camera frames (about a second at the
#: camera's rate) still counts as seen now, while it stays in view: a camera that
#: detects a marker in a frame with probability 0.9 (0.7) misses it in 3 frames
#: running once in a thousand (once in 37) times, in one frame once in 10 (3).
DOOR_TRACK_FRAMES = 3
_ROUND_OFF = 1e-9
#: How much further off the camera's axis (radians) and further away (metres) than
#: when it was detected a tracked door may lie under odometry noise: a noisy odometer
#: moves the estimate a little even while the robot stands still (its error grows
#: with the square root of the distance, so a micrometre of settling reads as
#: tens of micrometres), which a comparison up to round-off took for the door
#: leaving the view.
TRACK_SLACK = (0.02, 0.02)

IN_TARGET_ROOM = Atom("inTargetRoom")
IN_UNKNOWN_ROOM = Atom("inUnknownRoom")
UNCERTAIN_ROOM = Atom("uncertainRoom")
SEE_DOORS = Atom("seeDoors")
SEE_NO_DOORS = Atom("seeNoDoors")
NOT_ALL_DOORS_VISITED = Atom("notAllDoorsVisited")
ALL_DOORS_VISITED = Atom("allDoorsVisited")
FIND_DOOR = Atom("findDoor")
EXPLORATION = Atom("exploration")


@lru_cache(maxsize=4096)
def _atom(predicate: str, arg: str) -> Atom:
    # Atom validates its names with a regex; the same few atoms recur every step.
    return Atom(predicate, (arg,))


def _keep_sighting(kept: list[tuple[tuple, tuple, ObjectDetection]], sighting: tuple) -> None:
    """Add ``sighting`` (origin, point, detection) to ``kept`` unless there are
    :data:`SIGHTINGS_KEPT` already or one was taken within :data:`SIGHTING_SPACING_M`."""
    if len(kept) >= SIGHTINGS_KEPT:
        return
    origin = sighting[0]
    if all(math.dist(origin, o) >= SIGHTING_SPACING_M for o, _, _ in kept):
        kept.append(sighting)


class SituationInference:
    """Builds the semantic map of an episode and infers the ground situation.

    Args:
        kb: The knowledge base (``rooms`` and ``room_posterior``), e.g.
            ``wrra.kb.OmicsKB.load()``.
        target: The target room class, e.g. ``"Kitchen"``.
        prior: The room prior passed to ``kb.room_posterior`` (the paper's is
            ``"uniform"``).
        pose_estimator: Turns the odometer stamps of the detections into map poses
            (corrected at door markers); exact dead reckoning when ``None``.
        belief_threshold: See :data:`BELIEF_THRESHOLD`.
        behind_threshold: See :data:`BEHIND_THRESHOLD`.
        min_sightings: Frames an object must be seen in before it is placed: 2
            filters cameras' false detections (each is a single frame), 1 trusts
            every detection (right for noise-free cameras, and for hand-made
            records without a frame log, whose objects are seen once).

    Raises:
        UnknownConceptError: ``target`` is not one of ``kb.rooms``.
    """

    def __init__(
        self,
        kb: RoomKB,
        target: str,
        *,
        prior: str = "uniform",
        pose_estimator: PoseEstimator | None = None,
        belief_threshold: float = BELIEF_THRESHOLD,
        behind_threshold: float = BEHIND_THRESHOLD,
        min_sightings: int = 1,
    ) -> None:
        rooms = tuple(kb.rooms)
        if target not in rooms:
            raise UnknownConceptError(
                f"target room {target!r} is not a room of the knowledge base "
                f"(rooms: {', '.join(sorted(rooms))})"
            )
        for name, value in (
            ("belief_threshold", belief_threshold),
            ("behind_threshold", behind_threshold),
        ):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"SituationInference: {name} must be in [0, 1], got {value!r}")
        if int(min_sightings) < 1:
            raise ValueError(f"SituationInference: min_sightings must be >= 1, got {min_sightings}")
        self.min_sightings = int(min_sightings)
        self.kb = kb
        self.target = target
        self.belief_threshold = float(belief_threshold)
        self.behind_threshold = float(behind_threshold)
        self.estimator = pose_estimator if pose_estimator is not None else PoseEstimator()
        self._target_constant = constant_name(target)
        self._inference = PlaceInference(kb, prior=prior)
        self._checked_classes: set[str] = set()
        self._map: MapBuilder | None = None
        self._place = ""
        self._situation = Situation()
        self._probabilities: dict[Atom, float] = {}
        self._next: tuple[str, str] | None = None  # (door at, place beyond)
        self._valid: tuple[Atom, ...] = ()
        self._doors_seen: tuple[str, ...] = ()
        self._snapshot: SemanticMap | None = None
        self._surveyed: set[str] = set()  # places whose doors have been looked for
        self._extents: dict[str, PlaceExtent] = {}
        self._unplaced: set[str] = set()
        # Where each object was seen from, per place: (origin, point) of sightings
        # there from origins apart, to re-place it when a door of that place becomes
        # known.
        self._sightings: dict[tuple[str, str], list[tuple[tuple, tuple, ObjectDetection]]] = {}
        self._frames_seen: dict[str, int] = {}  # object id -> frames it was seen in
        self._waiting: dict[str, list[tuple[ObjectDetection, Pose, str]]] = {}
        self._behaviors = 0
        self._start_pose = Pose(0.0, 0.0, 0.0)  # the estimate when the last fold ended
        # The place and the estimate the last fold started with.
        self._fold_place, self._fold_pose = "", self._start_pose
        # (place, door) -> map direction of the door marker's face seen from the place
        self._faces: dict[tuple[str, str], float] = {}
        # Places holding an object seen again, from inside, in the current place.
        self._seen_elsewhere: set[str] = set()
        # The behavior's last door-camera frames since any crossing: (estimate, detections).
        self._door_track: deque[tuple[Pose, tuple[DoorDetection, ...]]] = deque(
            maxlen=DOOR_TRACK_FRAMES
        )

    # -- episode ------------------------------------------------------------------

    def reset(self, percept: Percept, frames: Sequence[SensorFrame] | None = None) -> Situation:
        """Start a new episode in place ``p1``.

        ``frames`` are the sensor frames read so far (the world's first reading); by
        default the percept is the only frame. The situation at reset is never
        terminal: a start that looks like the target room says ``uncertainRoom()``
        until a behavior has been run there.
        """
        frames = self._frames(percept, frames)
        self._check_objects((d for f in frames for d in (f.objects or ())), against_map=False)
        self._map = MapBuilder(self._inference)
        self._surveyed = set()
        self._extents = {}
        self._unplaced = set()
        self._sightings = {}
        self._frames_seen = {}
        self._waiting = {}
        self._behaviors = 0
        self._faces = {}
        self._seen_elsewhere = set()
        self._start_pose = self.estimator.reset(
            frames[0].origin if frames[0].origin is not None else percept.pose
        )
        self._place = self._map.new_place()
        self._map.enter(self._place)
        self._fold(frames, crossed=None)
        return self._perceive(percept)

    def update(
        self,
        behavior: Atom | str,
        result: BehaviorResult,
        frames: Sequence[SensorFrame] | None = None,
    ) -> Situation:
        """Fold one behavior's result into the map and infer the new situation.

        ``frames`` are the sensor frames read during the behavior, in order, ending
        with the final percept's (as :class:`~wrra.envs.sensors.SensorSuite` logs
        them). Without them the result's own lists stand in: objects seen before a
        door crossing, the crossing, the other objects and the final percept.

        Each frame moves the pose estimate (its odometer stamp), corrects it with the
        door markers in view, grows the laser's extent of the current place and
        places each object detection (:mod:`wrra.perception.placement`): in the
        current place, in the place beyond a door it was seen through, or nowhere. A
        crossing moves the robot to the place beyond the door (marking the door
        visited and connecting the two places) once the estimate has passed the
        door's wall line; an ``exploration()`` marks the current place explored.

        Raises:
            PerceptionError: ``reset`` was not called, or an object changed class.
            UnknownConceptError: An object class the knowledge base does not know
                (raised before anything is changed).
        """
        m = self._require_map()
        if isinstance(behavior, str):
            behavior = Atom.parse(behavior)
        percept = result.percept
        legacy = frames is None
        frames = self._result_frames(result) if legacy else self._frames(percept, frames)
        # Check everything that can fail before changing the map.
        self._check_objects(d for f in frames for d in (f.objects or ()))
        self._behaviors += 1
        self._fold(frames, crossed=result.crossed_door)
        if legacy:
            for seen in result.doors_seen:
                m.see_door(self._place, seen)
        if behavior.predicate == EXPLORATION.predicate and not behavior.args:
            m.mark_explored(self._place)
            self._surveyed.add(self._place)
        elif behavior == FIND_DOOR and not result.succeeded:
            self._surveyed.add(self._place)
        return self._perceive(percept)

    # -- frames -------------------------------------------------------------------

    @staticmethod
    def _frames(percept: Percept, frames: Sequence[SensorFrame] | None) -> list[SensorFrame]:
        if frames:
            return list(frames)
        return [SensorFrame(percept.pose, percept.objects, percept.doors)]

    def _result_frames(self, result: BehaviorResult) -> list[SensorFrame]:
        # Records without a frame log: the objects before the crossing, a frame
        # marking the crossing (``laser_range`` -1), then the rest.
        percept = result.percept
        out = [SensorFrame(self.estimator.pose, tuple(result.objects_seen_before_crossing))]
        if result.crossed_door is not None:
            out.append(SensorFrame(self.estimator.pose, laser_range=-1.0))
        out.append(SensorFrame(self.estimator.pose, tuple(result.objects_seen)))
        out.append(SensorFrame(percept.pose, percept.objects, percept.doors))
        return out

    def _fold(self, frames: Sequence[SensorFrame], crossed: str | None) -> None:
        m = self._require_map()
        est = self.estimator
        pending = crossed
        # Which side of the crossed door the robot started the behavior on.
        side = self._door_side(crossed, self._start_pose) if crossed is not None else None
        self._fold_place, self._fold_pose = self._place, self._start_pose
        sightings: list[tuple[ObjectDetection, Pose, str]] = []
        self._door_track.clear()  # what is in view now is judged from this behavior's frames
        for frame in frames:
            # The estimate may have folded the frame already, while the behavior ran
            # (a FrameLog): then this is the pose it had at that frame.
            pose = est.observe_frame(frame)
            if pending is not None:
                if frame.laser_range < 0:
                    now = True
                elif side is None:
                    now = frame is frames[-1]
                else:
                    now = self._door_side(pending, pose) != side
                if now:
                    self._cross(pending)
                    pending = None
            place = self._place
            # Close to the wall line of the door being crossed, the place the
            # estimate is in may lag (or lead) the truth: the faces seen from there
            # do not identify a place.
            settled = crossed is None or self._off_line(crossed, pose) >= CROSSING_ZONE_M
            doors = self._outside_gaps(place, pose, frame.doors)
            if doors is not None:
                self._door_track.append((pose, doors))
            for door in doors or ():
                m.see_door(place, door.door_id)
                if settled and door.facing is not None:
                    # The face of a marker points into the place it is seen from, so
                    # it names that place only with the estimate well on its side.
                    face = wrap_angle(pose.theta + door.facing)
                    cx, cy = est.door_position(door, pose)
                    ahead = (pose.x - cx) * math.cos(face) + (pose.y - cy) * math.sin(face)
                    if ahead > FACE_SIDE_M:
                        self._faces.setdefault((place, door.door_id), face)
            if frame.laser is not None and frame.laser_angles is not None:
                self._extent(place).add_scan(
                    pose,
                    np.asarray(frame.laser, dtype=float),
                    np.asarray(frame.laser_angles, dtype=float),
                    frame.laser_range,
                )
            for d in frame.objects or ():
                sightings.append((d, pose, place))
                self._frames_seen[d.object_id] = self._frames_seen.get(d.object_id, 0) + 1
        est.forget_frames()
        self._start_pose = est.pose
        if pending is not None:
            self._cross(pending)
        # Place the objects once the behavior's doors and scans are all in, and only
        # objects seen often enough (a false detection is a single frame).
        for detection, pose, place in sightings:
            oid = detection.object_id
            if self._frames_seen[oid] < self.min_sightings:
                self._waiting.setdefault(oid, []).append((detection, pose, place))
                continue
            for early in self._waiting.pop(oid, ()):
                self._place_object(*early)
            self._place_object(detection, pose, place)
        self._replace_objects()
        self._reidentify()

    def _replace_objects(self) -> None:
        """Move objects whose every sighting from a place went through a door of it
        that is known now (it was not when they were seen) to the place beyond."""
        m = self._require_map()
        by_object: dict[str, list[tuple[str, tuple, tuple, ObjectDetection]]] = {}
        for (oid, place), kept in self._sightings.items():
            by_object.setdefault(oid, []).extend((place, o, q, det) for o, q, det in kept)
        for oid, seen in by_object.items():
            held = m.place_of(oid)
            if held is None and oid not in self._unplaced:
                continue
            if held is not None and m.is_glimpsed(oid):
                # Glimpsed through a door into a place the laser has measured since
                # (the robot went in): an object outside that extent was seen
                # through a second door, beyond it.
                if not any(self._fits(held, q) for p, _, q, _ in seen if p != held):
                    m.remove_object(oid)
                    self._unplaced.add(oid)
                continue
            first = held if held is not None else seen[0][0]
            from_here = [s for s in seen if s[0] == first]
            if not from_here:
                continue
            place = from_here[0][0]
            marks = self._door_marks(place)
            verdicts = {classify(o, q, marks) for _, o, q, _ in from_here}
            if len(verdicts) != 1 or "here" in verdicts:
                continue
            (target,) = verdicts
            if target is None:
                # Every sighting lies beyond a wall of the place: not in it.
                if held is not None:
                    m.remove_object(oid)
                    self._unplaced.add(oid)
                continue
            beyond = m.beyond(target, place)
            if beyond is None:
                beyond = m.new_place()
                m.link(target, place, beyond)
            if not all(self._fits(beyond, q) for _, _, q, _ in from_here):
                if held is not None:  # through that door and a second one
                    m.remove_object(oid)
                    self._unplaced.add(oid)
                continue
            if held is None:
                self._unplaced.discard(oid)
                m.add_object(beyond, from_here[0][3], glimpse=True)
            elif beyond != held:
                m.move_object(oid, beyond, glimpse=True)

    # -- re-identification ----------------------------------------------------------

    def _reidentify(self) -> None:
        """Recognise a place the robot has mapped before, from what it sensed.

        * A door marker seen from the current place with the face another place saw
          it with: both places are on the same side of that door's wall, one room.
        * A door marker seen from here and, with the opposite face, from another
          place: that place is the one beyond the door (a door joins two places).
        * An object seen here from inside that another visited place holds (seen
          from inside it), while the estimate lies well inside that place's laser
          extent: the robot is back in that place.

        A recognised place is merged into the one named first (see
        :meth:`MapBuilder.merge`), evidence and all.
        """
        m = self._require_map()
        changed = True
        while changed:
            changed = False
            here = self._place
            for (place, door), face in list(self._faces.items()):
                if place != here:
                    continue
                for (other, other_door), other_face in list(self._faces.items()):
                    if other_door != door or other == here:
                        continue
                    if math.cos(other_face - face) > 0:
                        self._merge(other, here)
                        changed = True
                        break
                    beyond_here, beyond_other = m.beyond(door, here), m.beyond(door, other)
                    if beyond_here not in (None, other):
                        self._merge(other, beyond_here)  # both are the place beyond
                    elif beyond_other not in (None, here):
                        self._merge(here, beyond_other)  # both are the place here
                    else:
                        m.link(door, here, other)
                        continue
                    changed = True
                    break
                if changed:
                    break
            if changed:
                continue
            p = self.estimator.pose
            for other in sorted(self._seen_elsewhere):
                other = m.resolve(other)
                ext = self._extents.get(other)
                if (
                    other != here
                    and m.is_visited(other)
                    and ext is not None
                    and ext.box is not None
                    and ext.contains((p.x, p.y), margin=-REIDENTIFY_INSIDE_M)
                ):
                    self._merge(other, here)
                    changed = True
                    break
        self._seen_elsewhere = set()

    def _merge(self, a: str, b: str) -> None:
        """Merge places ``a`` and ``b`` (into the one named first) and move this
        episode's records of the merged places with them."""
        m = self._require_map()
        a, b = m.resolve(a), m.resolve(b)
        if a == b:
            return
        order = m.places
        keep, drop = sorted((a, b), key=order.index)
        m.merge(keep, drop)
        r = m.resolve
        extents: dict[str, PlaceExtent] = {}
        for place, ext in self._extents.items():
            held = extents.get(r(place))
            if held is None:
                extents[r(place)] = ext
            else:
                held.absorb(ext)
        self._extents = extents
        sightings: dict[tuple[str, str], list[tuple[tuple, tuple, ObjectDetection]]] = {}
        for (oid, place), kept in self._sightings.items():
            for sighting in kept:
                _keep_sighting(sightings.setdefault((oid, r(place)), []), sighting)
        self._sightings = sightings
        faces: dict[tuple[str, str], float] = {}
        for (place, door), face in self._faces.items():
            faces.setdefault((r(place), door), face)
        self._faces = faces
        self._surveyed = {r(p) for p in self._surveyed}
        self._waiting = {
            oid: [(d, pose, r(place)) for d, pose, place in seen]
            for oid, seen in self._waiting.items()
        }
        self._seen_elsewhere = {r(p) for p in self._seen_elsewhere}
        self._place = r(self._place)

    def _line_offset(self, door: str, p: Pose) -> float | None:
        """Pose ``p``'s signed distance (metres) from ``door``'s wall line, along the
        door's first known normal (``None`` when its face was never seen)."""
        mark = self.estimator.landmark(door)
        if mark is None or not mark.normals:
            return None
        n = mark.normals[0]
        return (p.x - mark.position[0]) * math.cos(n) + (p.y - mark.position[1]) * math.sin(n)

    def _off_line(self, door: str, p: Pose) -> float:
        """How far (metres) pose ``p`` is from ``door``'s wall line (infinite when
        the door's face was never seen)."""
        offset = self._line_offset(door, p)
        return math.inf if offset is None else abs(offset)

    def _outside_gaps(
        self, place: str, p: Pose, doors: tuple[DoorDetection, ...] | None
    ) -> tuple[DoorDetection, ...] | None:
        """``doors`` that name a door of ``place`` seen from pose ``p``: all of them,
        but with ``p`` in the uncertain zone of one of its doors' gaps (see
        :data:`GAP_ZONE_M`), only that door."""
        if not doors or place != self._fold_place:
            return doors
        gap = self._gap_near(place, p)
        return doors if gap is None else tuple(d for d in doors if d.door_id == gap)

    def _gap_near(self, place: str, p: Pose) -> str | None:
        """The door of ``place`` in whose gap pose ``p`` lies, across its wall line
        from the pose the fold started at or near it, else ``None``."""
        est = self.estimator
        for door in sorted(self._require_map().doors_of(place)):
            offset = self._line_offset(door, p)
            mark = est.landmark(door)
            if offset is None or mark is None or abs(offset) >= GAP_ZONE_M:
                continue
            n, (x0, y0) = mark.normals[0], mark.position
            lateral = (p.y - y0) * math.cos(n) - (p.x - x0) * math.sin(n)
            half = _DEFAULT_HALF_GAP_M if mark.width is None else mark.width / 2.0
            if abs(lateral) >= half:
                continue
            if (offset > 0) != self._door_side(door, self._fold_pose):
                return door
            if offset * offset < 9.0 * (est.variance[0] + mark.variance):
                return door
        return None

    def _door_side(self, door: str, p: Pose) -> bool | None:
        """Which side of ``door``'s wall line pose ``p`` is on (``None``: unknown)."""
        offset = self._line_offset(door, p)
        return None if offset is None else offset > 0

    def _cross(self, door: str) -> None:
        m = self._require_map()
        beyond = m.beyond(door, self._place)
        if beyond is None:
            beyond = m.new_place()
            m.link(door, self._place, beyond)
        m.mark_door_visited(door)
        m.enter(beyond)
        self._place = beyond
        self._door_track.clear()  # what was in view lies in the place left

    def _extent(self, place: str) -> PlaceExtent:
        ext = self._extents.get(place)
        if ext is None:
            ext = self._extents[place] = PlaceExtent()
        return ext

    def _door_marks(self, place: str) -> list:
        m = self._require_map()
        est = self.estimator
        marks = (est.landmark(d) for d in sorted(m.doors_of(place)))
        return [mark for mark in marks if mark is not None]

    def _place_object(self, detection: ObjectDetection, pose: Pose, place: str) -> None:
        m = self._require_map()
        point = detection_point(pose, detection.bearing, detection.range)
        origin = (pose.x, pose.y)
        _keep_sighting(
            self._sightings.setdefault((detection.object_id, place), []), (origin, point, detection)
        )
        marks = self._door_marks(place)
        where = classify(origin, point, marks)
        if where is not None and where != "here":
            beyond = m.beyond(where, place)
            if beyond is None:
                beyond = m.new_place()
                m.link(where, place, beyond)
            if self._fits(beyond, point):
                m.add_object(beyond, detection, glimpse=True)
                if m.place_of(detection.object_id) is not None:
                    self._unplaced.discard(detection.object_id)
            elif m.place_of(detection.object_id) is None:
                # Outside what the laser measured of the place beyond the door: seen
                # through a second door, further away.
                self._unplaced.add(detection.object_id)
            return
        extent = self._extent(place)
        extent.set_doors(marks)
        if where is None or not (extent.contains(point) or extent.faces(origin, point)):
            # Beyond a wall of this place, seen through a door not known yet:
            # better unplaced than misplaced.
            if m.place_of(detection.object_id) is None:
                self._unplaced.add(detection.object_id)
            return
        self._unplaced.discard(detection.object_id)
        held = m.place_of(detection.object_id)
        if held is not None and held != place and not m.is_glimpsed(detection.object_id):
            self._seen_elsewhere.add(held)
        m.add_object(place, detection)

    def _fits(self, place: str, point: tuple[float, float]) -> bool:
        """True unless the laser has measured ``place`` (the robot was in it) and
        ``point`` lies outside that extent."""
        ext = self._extents.get(place)
        if ext is None:
            return True
        ext.set_doors(self._door_marks(place))
        return ext.contains(point)

    def _check_objects(
        self, detections: Iterable[ObjectDetection], *, against_map: bool = True
    ) -> None:
        batch: dict[str, str] = {}
        for detection in detections:
            if against_map and self._map is not None:
                self._map.check_object(detection)
            seen = batch.setdefault(detection.object_id, detection.object_class)
            if seen != detection.object_class:
                raise PerceptionError(
                    f"object {detection.object_id!r} detected as both {seen!r} and "
                    f"{detection.object_class!r}"
                )
            cls = detection.object_class
            if cls not in self._checked_classes:
                self._inference.infer((cls,))  # raises for a class the KB cannot place
                self._checked_classes.add(cls)

    def _require_map(self) -> MapBuilder:
        if self._map is None:
            raise PerceptionError("no episode: call SituationInference.reset(percept) first")
        return self._map

    # -- the situation ------------------------------------------------------------

    def _perceive(self, percept: Percept) -> Situation:
        m = self._require_map()
        place = self._place
        in_view = self._outside_gaps(place, self.estimator.pose, percept.doors)
        doors_seen = tuple(sorted({d.door_id for d in in_view or ()} | self._tracked_doors()))
        for door in doors_seen:
            m.see_door(place, door)
        self._doors_seen = doors_seen
        self._snapshot = None
        self._next = None
        # The robot's own place is judged by what it saw there, not through a door.
        belief = m.belief(place, inside_only=True)
        atoms: list[Atom] = []
        probs: dict[Atom, float] = {}
        terminal = False
        if belief.room is None:
            atoms.append(IN_UNKNOWN_ROOM)
            with_doors = m.is_explored(place)
        else:
            for room_class, p in belief.posterior:
                probs[_atom("inRoom", constant_name(room_class))] = p
            room = constant_name(belief.room)
            # Once the place has been explored there is no more evidence to gather
            # in it, so the most likely room is taken even below the threshold;
            # otherwise a room holding one weak clue (a lone sofa) would never be
            # recognised.
            confident = belief.probability(belief.room) >= self.belief_threshold or m.is_explored(
                place
            )
            is_target = room == self._target_constant
            if confident and is_target and self._behaviors == 0:
                confident = False  # never terminal at reset: look before committing
            if not confident:
                atoms.append(UNCERTAIN_ROOM)
                probs[UNCERTAIN_ROOM] = 1.0 - belief.probability(belief.room)
            else:
                atoms.append(_atom("inRoom", room))
                if is_target:
                    atoms.append(IN_TARGET_ROOM)
                    terminal = True
                else:
                    atoms.append(_atom("nonTargetRoom", room))
                    probs[_atom("nonTargetRoom", room)] = belief.probability(belief.room)
            probs[IN_TARGET_ROOM] = belief.probability(self.target)
            with_doors = not terminal
        if with_doors:
            atoms.extend(self._door_atoms(m, place, percept, doors_seen, probs))
        self._situation = Situation(frozenset(atoms))
        for atom in atoms:
            probs.setdefault(atom, 1.0)
        self._probabilities = probs
        if terminal:
            self._valid = ()
        else:
            valid = [FIND_DOOR, EXPLORATION, *(_atom("goToDoor", d) for d in doors_seen)]
            if self._next is not None:
                valid.append(_atom("goToNextPlace", self._next[1]))
            self._valid = tuple(sorted(valid, key=str))
        return self._situation

    def _tracked_doors(self) -> set[str]:
        """Doors of the last door-camera frames that are still in view from the
        current estimate (see :data:`DOOR_TRACK_FRAMES`)."""
        est = self.estimator
        now = est.pose
        slack_rad, slack_m = (_ROUND_OFF, _ROUND_OFF) if est.exact else TRACK_SLACK
        doors: set[str] = set()
        for pose, detections in self._door_track:
            for door in detections:
                if door.door_id in doors:
                    continue
                cx, cy = est.door_position(door, pose)
                off_axis = abs(wrap_angle(math.atan2(cy - now.y, cx - now.x) - now.theta))
                # No further off the axis and no further away than when detected (up
                # to round-off, or a noisy estimate's jitter): then it lies in the
                # camera's field of view and range.
                if (
                    off_axis <= abs(door.bearing) + slack_rad
                    and math.hypot(cx - now.x, cy - now.y) <= door.range + slack_m
                ):
                    doors.add(door.door_id)
        return doors

    def _door_atoms(
        self,
        m: MapBuilder,
        place: str,
        percept: Percept,
        doors_seen: tuple[str, ...],
        probs: dict[Atom, float],
    ) -> list[Atom]:
        atoms = [SEE_DOORS if doors_seen else SEE_NO_DOORS]
        for door in doors_seen:
            visited = m.door_visited(door)
            atoms.append(_atom("seeVisitedDoor" if visited else "seeNonVisitedDoor", door))
        known = m.known_doors(place)
        # What was glimpsed beyond every door of this place, in view now or seen
        # from here before (a door out of view is one findDoor() away).
        for door in sorted(known | set(doors_seen)):
            atoms.extend(self._behind_atoms(m, place, door, probs))
        if place in self._surveyed and known and all(m.door_visited(d) for d in known):
            atoms.append(ALL_DOORS_VISITED)
        else:
            atoms.append(NOT_ALL_DOORS_VISITED)
        door = percept.at_door
        if door is not None and door in doors_seen:
            beyond = m.beyond(door, place)
            if beyond is None:
                beyond = m.new_place()
                m.link(door, place, beyond)
            self._next = (door, beyond)
            atoms.append(_atom("seeNextPlace", beyond))
        return atoms

    def _behind_atoms(
        self, m: MapBuilder, place: str, door: str, probs: dict[Atom, float]
    ) -> list[Atom]:
        beyond = m.beyond(door, place)
        if beyond is None or m.is_visited(beyond):
            return []  # only what was glimpsed of a place not entered yet
        belief = m.belief(beyond)
        if belief.room is None:
            return []
        p_target = belief.probability(self.target)
        likely = _atom("targetLikelyBehind", door)
        unlikely = _atom("targetUnlikelyBehind", door)
        probs[likely] = p_target
        probs[unlikely] = 1.0 - p_target
        if p_target >= self.behind_threshold:
            return [likely]
        if belief.room != self.target and (
            belief.probability(belief.room) >= self.belief_threshold
        ):
            return [unlikely]
        return []

    # -- queries ------------------------------------------------------------------

    @property
    def situation(self) -> Situation:
        """The current ground situation."""
        self._require_map()
        return self._situation

    @property
    def current_place(self) -> str:
        """The id of the place the robot is in."""
        self._require_map()
        return self._place

    @property
    def belief(self) -> PlaceBelief:
        """The current place's believed room and posterior (objects seen in it)."""
        return self._require_map().belief(self._place, inside_only=True)

    @property
    def believed_room(self) -> str | None:
        """The believed room class of the current place, ``None`` when unknown."""
        return self.belief.room

    @property
    def posterior(self) -> dict[str, float]:
        """The current place's room posterior (empty when unknown)."""
        return self.belief.as_dict()

    @property
    def atom_probabilities(self) -> dict[Atom, float]:
        """The probability of each atom of the situation (1.0 for the atoms that
        are not uncertain) and of the belief atoms that did not reach their
        threshold: ``inRoom(r)`` for every room type of the current place's
        posterior, ``inTargetRoom()``, ``uncertainRoom()`` (1 - the best
        posterior), ``targetLikelyBehind(d)`` / ``targetUnlikelyBehind(d)`` for
        each door of the place with objects glimpsed beyond it (P(target) and
        1 - it)."""
        self._require_map()
        return dict(self._probabilities)

    @property
    def pose_estimate(self) -> Pose:
        """The robot's pose estimate in the map frame."""
        return self.estimator.pose

    @property
    def unplaced_objects(self) -> frozenset[str]:
        """Objects seen that could not be placed (beyond a door not yet known)."""
        return frozenset(self._unplaced)

    def places(self) -> dict[str, dict[str, object]]:
        """Every place of the map with its belief: ``room`` (argmax class or
        ``None``), ``posterior``, ``objects`` (ids), ``visited`` (the robot has been
        there; False for a place only glimpsed through a door)."""
        snap = self.semantic_map
        return {
            p.id: {
                "room": p.room,
                "posterior": dict(p.posterior),
                "objects": p.objects,
                "visited": p.visited,
            }
            for p in snap.places
        }

    @property
    def is_terminal(self) -> bool:
        """True when the robot believes it is in the target room."""
        return IN_TARGET_ROOM in self._situation.atoms

    @property
    def doors_seen(self) -> tuple[str, ...]:
        """The doors the door camera sees now, sorted."""
        return self._doors_seen

    @property
    def map_builder(self) -> MapBuilder:
        """The live, mutable map of the episode (read it; perception updates it)."""
        return self._require_map()

    @property
    def semantic_map(self) -> SemanticMap:
        """A frozen snapshot of the map (built on first access after a change)."""
        m = self._require_map()
        if self._snapshot is None:
            self._snapshot = m.snapshot(self._place)
        return self._snapshot

    def valid_behaviors(self) -> tuple[Atom, ...]:
        """The ground behaviors applicable now, sorted by their text."""
        self._require_map()
        return self._valid

    def door_to(self, place: str) -> str:
        """The door the robot stands at that leads to ``place`` (for executing
        ``goToNextPlace(place)``).

        Raises:
            PerceptionError: The robot is not at a door it sees leading to ``place``.
        """
        self._require_map()
        if self._next is not None and self._next[1] == place:
            return self._next[0]
        if self._next is None:
            where = "is not at a door it sees through"
        else:
            where = f"is at door {self._next[0]}, which leads to {self._next[1]}"
        raise PerceptionError(f"no door leads to {place!r} from here: the robot {where}")

    def known_doors(self) -> frozenset[str]:
        """The doors ever seen while in the current place (findDoor's ignore set)."""
        return self._require_map().known_doors(self._place)

    def objects(self, place: str | None = None) -> tuple[tuple[str, str], ...]:
        """``(object id, class)`` of the objects of ``place`` (default: the current
        place), in sighting order."""
        m = self._require_map()
        return m.objects(self._place if place is None else place)

    def is_explored(self, place: str | None = None) -> bool:
        """True when an ``exploration()`` has been run in ``place`` (default: here)."""
        return self._require_map().is_explored(self._place if place is None else place)
