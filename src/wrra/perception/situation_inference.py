"""Situation inference: sensor records + place inference + semantic map → situation.

:class:`SituationInference` keeps the semantic map of one episode and turns each
behavior's result into the ground relational situation of the paper (section 3,
situations 1 to 5). Constants are lower case; room constants come from
``wrra.kb.constant_name`` (``"LivingRoom"`` → ``livingroom``).

Vocabulary, for the current place ``P``:

* Places are ``p1``, ``p2``, ... in order of first sighting; the robot starts in
  ``p1``. Doors keep their layout ids. A door is *visited* once the robot has
  passed through it, in either direction (a global flag).
* The objects of ``P`` are all distinct objects (by id) seen while the robot was in
  ``P``, over all its visits. Its believed room is the argmax of
  ``kb.room_posterior([class of each object], prior="uniform")``, recomputed only
  when ``P``'s objects change.
* ``P`` has no object: ``inUnknownRoom()``. Until an ``exploration()`` has been run
  in ``P`` this is the whole situation (the paper's situation 4); once an
  exploration there found nothing, the door atoms below are added, so a room
  without objects does not trap the robot.
* ``P`` has objects, believed room ``r``: ``inRoom(r)``; if ``r`` is the target
  class, ``inTargetRoom()`` and nothing else (the paper's situation 5, terminal);
  otherwise ``nonTargetRoom(r)`` plus the door atoms.
* Door atoms: ``seeDoors()`` if the door camera sees a door now, else
  ``seeNoDoors()``; ``seeNonVisitedDoor(d)`` / ``seeVisitedDoor(d)`` for each door
  ``d`` seen now; ``allDoorsVisited()`` if ``P``'s doors have been surveyed (an
  ``exploration()`` ran in ``P``, or a ``findDoor()`` there searched in vain), ``P``
  has a known door (one ever seen while in ``P``, also during a behavior) and every
  known door of ``P`` is visited, else ``notAllDoorsVisited()`` — so a robot that
  entered through a door and has not looked around yet does not take that one
  door for all of them; and, if the robot is at a door ``d`` it sees now,
  ``seeNextPlace(q)`` with ``q`` the place beyond ``d``: the known one if ``d`` was
  passed (or looked through) from ``P`` before, else a new place id reserved now
  and used when the robot then passes ``d``.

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

from collections.abc import Iterable
from functools import lru_cache

from wrra.errors import UnknownConceptError
from wrra.perception.detections import BehaviorResult, ObjectDetection, Percept
from wrra.perception.place_inference import PlaceBelief, PlaceInference, RoomKB
from wrra.perception.semantic_map import MapBuilder, PerceptionError, SemanticMap
from wrra.relational.logic import Atom, Situation

try:
    from wrra.kb import constant_name
except ImportError:  # a knowledge-base package that does not re-export it
    from wrra.kb.names import constant_name

__all__ = ["SituationInference"]

IN_TARGET_ROOM = Atom("inTargetRoom")
IN_UNKNOWN_ROOM = Atom("inUnknownRoom")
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


class SituationInference:
    """Builds the semantic map of an episode and infers the ground situation.

    Args:
        kb: The knowledge base (``rooms`` and ``room_posterior``), e.g.
            ``wrra.kb.OmicsKB.load()``.
        target: The target room class, e.g. ``"Kitchen"``.
        prior: The room prior passed to ``kb.room_posterior`` (the paper's is
            ``"uniform"``).

    Raises:
        UnknownConceptError: ``target`` is not one of ``kb.rooms``.
    """

    def __init__(self, kb: RoomKB, target: str, *, prior: str = "uniform") -> None:
        rooms = tuple(kb.rooms)
        if target not in rooms:
            raise UnknownConceptError(
                f"target room {target!r} is not a room of the knowledge base "
                f"(rooms: {', '.join(sorted(rooms))})"
            )
        self.kb = kb
        self.target = target
        self._target_constant = constant_name(target)
        self._inference = PlaceInference(kb, prior=prior)
        self._checked_classes: set[str] = set()
        self._map: MapBuilder | None = None
        self._place = ""
        self._situation = Situation()
        self._next: tuple[str, str] | None = None  # (door at, place beyond)
        self._valid: tuple[Atom, ...] = ()
        self._doors_seen: tuple[str, ...] = ()
        self._snapshot: SemanticMap | None = None
        self._surveyed: set[str] = set()  # places whose doors have been looked for

    # -- episode ------------------------------------------------------------------

    def reset(self, percept: Percept) -> Situation:
        """Start a new episode in place ``p1``; the percept's objects and doors count
        for ``p1``."""
        self._check_objects(percept.objects, against_map=False)
        self._map = MapBuilder(self._inference)
        self._surveyed = set()
        self._place = self._map.new_place()
        self._map.enter(self._place)
        for detection in percept.objects:
            self._map.add_object(self._place, detection)
        return self._perceive(percept)

    def update(self, behavior: Atom | str, result: BehaviorResult) -> Situation:
        """Fold one behavior's result into the map and infer the new situation.

        Objects seen before a door crossing go to the place the robot was in; a
        crossing moves the robot to the place beyond the door (marking the door
        visited and connecting the two places); the other objects (and those of the
        final percept) go to the current place; an ``exploration()`` marks the
        current place explored.

        Raises:
            PerceptionError: ``reset`` was not called, or an object changed class.
            UnknownConceptError: An object class the knowledge base does not know
                (raised before anything is changed).
        """
        m = self._require_map()
        if isinstance(behavior, str):
            behavior = Atom.parse(behavior)
        percept = result.percept
        # Check everything that can fail before changing the map.
        self._check_objects(
            (*result.objects_seen_before_crossing, *result.objects_seen, *percept.objects)
        )
        for detection in result.objects_seen_before_crossing:
            m.add_object(self._place, detection)
        door = result.crossed_door
        if door is not None:
            beyond = m.beyond(door, self._place)
            if beyond is None:
                beyond = m.new_place()
                m.link(door, self._place, beyond)
            m.mark_door_visited(door)
            m.enter(beyond)
            self._place = beyond
        for detection in (*result.objects_seen, *percept.objects):
            m.add_object(self._place, detection)
        for seen in result.doors_seen:
            m.see_door(self._place, seen)
        if behavior.predicate == EXPLORATION.predicate and not behavior.args:
            m.mark_explored(self._place)
            self._surveyed.add(self._place)
        elif behavior == FIND_DOOR and not result.succeeded:
            self._surveyed.add(self._place)
        return self._perceive(percept)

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
        doors_seen = percept.door_ids
        for door in doors_seen:
            m.see_door(place, door)
        self._doors_seen = doors_seen
        self._snapshot = None
        self._next = None
        belief = m.belief(place)
        atoms: list[Atom] = []
        terminal = False
        if belief.room is None:
            atoms.append(IN_UNKNOWN_ROOM)
            with_doors = m.is_explored(place)
        else:
            room = constant_name(belief.room)
            atoms.append(_atom("inRoom", room))
            if room == self._target_constant:
                atoms.append(IN_TARGET_ROOM)
                terminal = True
            else:
                atoms.append(_atom("nonTargetRoom", room))
            with_doors = not terminal
        if with_doors:
            atoms.extend(self._door_atoms(m, place, percept, doors_seen))
        self._situation = Situation(frozenset(atoms))
        if terminal:
            self._valid = ()
        else:
            valid = [FIND_DOOR, EXPLORATION, *(_atom("goToDoor", d) for d in doors_seen)]
            if self._next is not None:
                valid.append(_atom("goToNextPlace", self._next[1]))
            self._valid = tuple(sorted(valid, key=str))
        return self._situation

    def _door_atoms(
        self, m: MapBuilder, place: str, percept: Percept, doors_seen: tuple[str, ...]
    ) -> list[Atom]:
        atoms = [SEE_DOORS if doors_seen else SEE_NO_DOORS]
        for door in doors_seen:
            visited = m.door_visited(door)
            atoms.append(_atom("seeVisitedDoor" if visited else "seeNonVisitedDoor", door))
        known = m.known_doors(place)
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
        """The current place's believed room and posterior."""
        return self._require_map().belief(self._place)

    @property
    def believed_room(self) -> str | None:
        """The believed room class of the current place, ``None`` when unknown."""
        return self.belief.room

    @property
    def posterior(self) -> dict[str, float]:
        """The current place's room posterior (empty when unknown)."""
        return self.belief.as_dict()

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
