"""The semantic map of the paper's Fig. 2, built during navigation.

The map has a topological part and a conceptual part:

* Topological: places ``p1``, ``p2``, ... named in order of first sighting (the
  robot starts in ``p1``; a place beyond a door becomes known when the robot stands
  at that door and sees through it, or when it passes the door; a place then
  recognised as one mapped before is merged into it, see :meth:`MapBuilder.merge`,
  and its id is not used again), doors with their layout ids (``d1``, ...) and a
  global "visited" flag (true once the robot has passed through the door in either
  direction), and connections
  ``place -- door -- place``.
* Conceptual: the objects seen, each with its class and the place it lies in
  (the place the robot was in, or the place beyond a door it was seen through: see
  :mod:`wrra.perception.placement`), and for each place with objects, including
  places only glimpsed through a door, its believed room class and the posterior
  over room classes (see :mod:`wrra.perception.place_inference`).

:class:`MapBuilder` is the mutable map the situation inference updates on every
behavior (plain dicts and sets, cheap). :class:`SemanticMap` is a frozen snapshot of
it, the value handed out for inspection, rendering and export:

* ``to_networkx()`` gives a ``networkx.MultiGraph``. Node keys are ``"<kind>:<id>"``
  (``"place:p1"``, ``"door:d1"``, ``"object:sofa1"``, ``"concept:LivingRoom"``);
  every node has ``kind`` (``"place"``, ``"door"``, ``"object"`` or ``"concept"``)
  and ``id``. Edges have ``kind``:

  ============  ==================  ===============================================
  kind          between             attributes
  ============  ==================  ===============================================
  connected     place -- place      ``door``: the door joining them (the edge key)
  at            door -- place       a door seen from, or leading into, the place
  at            object -- place     the object is assigned to the place
  isA           place -- concept    ``probability``: P(room class | objects);
                                    ``believed``: True for the argmax
  isA           object -- concept   ``probability`` 1.0
  ============  ==================  ===============================================

* ``to_rdf()`` / ``to_turtle()`` give the same content in RDF. Classes are in the
  KnowRob namespace ``http://knowrob.org/kb/knowrob.owl#`` (``knowrob:Sofa``,
  ``knowrob:Kitchen``); instances and relations in :data:`WRRA` (prefix ``wrra``):
  ``wrra:Place``, ``wrra:Door``, ``wrra:RoomBelief``, ``wrra:SemanticMap`` (classes);
  ``wrra:at``, ``wrra:connectedTo`` (symmetric, both directions written),
  ``wrra:connects`` (door to place), ``wrra:visited``, ``wrra:explored``,
  ``wrra:believedRoom``, ``wrra:hasRoomBelief``, ``wrra:roomClass``,
  ``wrra:probability`` (xsd:double), ``wrra:currentPlace`` (relations). Each
  object is typed by its KnowRob class; a place is typed ``wrra:Place`` and points
  to its believed class with ``wrra:believedRoom`` (a belief, not a fact).

networkx and rdflib are imported only by the export methods.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING
from urllib.parse import quote

from wrra.errors import WrraError
from wrra.kb.names import KNOWROB_NEW
from wrra.perception.detections import ObjectDetection
from wrra.perception.place_inference import UNKNOWN_PLACE, PlaceBelief, PlaceInference

if TYPE_CHECKING:
    import networkx
    import rdflib

__all__ = [
    "KNOWROB",
    "WRRA",
    "Connection",
    "DoorNode",
    "MapBuilder",
    "ObjectNode",
    "PerceptionError",
    "PlaceNode",
    "SemanticMap",
]

#: KnowRob's namespace, used for object and room classes.
KNOWROB = KNOWROB_NEW
#: The namespace of map instances (places, doors, objects) and map relations.
WRRA = "urn:wrra:map#"


class PerceptionError(WrraError, ValueError):
    """Sensor records or calls that contradict what perception already knows."""


@dataclass(frozen=True, slots=True)
class PlaceNode:
    """A place of the map.

    Attributes:
        id: ``p1``, ``p2``, ... in order of first sighting.
        room: The believed room class, ``None`` while no object was seen there.
        posterior: ``(room class, probability)`` pairs sorted by class; empty when
            the room is unknown.
        objects: Ids of the objects assigned to the place (seen in it, or through a
            door from the place next to it), in order of sighting.
        doors: Ids of the doors seen while in the place, in order of sighting.
        visited: The robot has been in the place (False for a place only seen
            through a door).
        explored: An ``exploration()`` behavior has been run in the place.
    """

    id: str
    room: str | None
    posterior: tuple[tuple[str, float], ...]
    objects: tuple[str, ...]
    doors: tuple[str, ...]
    visited: bool
    explored: bool

    def posterior_dict(self) -> dict[str, float]:
        return dict(self.posterior)


@dataclass(frozen=True, slots=True)
class DoorNode:
    """A door of the map: its layout id, whether it was passed through, and the
    places it is known to be at (seen from there or leading there), in map order."""

    id: str
    visited: bool
    places: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ObjectNode:
    """An object of the map: its id, class and the place it is assigned to (a
    one-element tuple)."""

    id: str
    object_class: str
    places: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Connection:
    """Places ``a`` and ``b`` are joined by ``door`` (``a`` comes first in the map)."""

    a: str
    b: str
    door: str


@dataclass(frozen=True, slots=True)
class SemanticMap:
    """A frozen snapshot of the semantic map; see the module docstring."""

    places: tuple[PlaceNode, ...] = ()
    doors: tuple[DoorNode, ...] = ()
    objects: tuple[ObjectNode, ...] = ()
    connections: tuple[Connection, ...] = ()
    current_place: str | None = None

    def place(self, place_id: str) -> PlaceNode:
        for node in self.places:
            if node.id == place_id:
                return node
        raise KeyError(f"no place {place_id!r} in the map (places: {self._ids(self.places)})")

    def door(self, door_id: str) -> DoorNode:
        for node in self.doors:
            if node.id == door_id:
                return node
        raise KeyError(f"no door {door_id!r} in the map (doors: {self._ids(self.doors)})")

    def object(self, object_id: str) -> ObjectNode:
        for node in self.objects:
            if node.id == object_id:
                return node
        raise KeyError(f"no object {object_id!r} in the map")

    @staticmethod
    def _ids(nodes: tuple[PlaceNode, ...] | tuple[DoorNode, ...]) -> str:
        return ", ".join(n.id for n in nodes) or "none"

    def to_networkx(self) -> networkx.MultiGraph:
        """The map as a ``networkx.MultiGraph`` (node and edge kinds in the module
        docstring); ``graph.graph["current_place"]`` names the robot's place."""
        import networkx as nx

        g = nx.MultiGraph(current_place=self.current_place)
        for p in self.places:
            g.add_node(
                f"place:{p.id}",
                kind="place",
                id=p.id,
                room=p.room,
                visited=p.visited,
                explored=p.explored,
                current=p.id == self.current_place,
            )
            for room_class, prob in p.posterior:
                g.add_node(f"concept:{room_class}", kind="concept", id=room_class)
                g.add_edge(
                    f"place:{p.id}",
                    f"concept:{room_class}",
                    key="isA",
                    kind="isA",
                    probability=prob,
                    believed=room_class == p.room,
                )
        for d in self.doors:
            g.add_node(f"door:{d.id}", kind="door", id=d.id, visited=d.visited)
            for place_id in d.places:
                g.add_edge(f"door:{d.id}", f"place:{place_id}", key="at", kind="at")
        for c in self.connections:
            g.add_edge(f"place:{c.a}", f"place:{c.b}", key=c.door, kind="connected", door=c.door)
        for o in self.objects:
            g.add_node(f"object:{o.id}", kind="object", id=o.id, object_class=o.object_class)
            g.add_node(f"concept:{o.object_class}", kind="concept", id=o.object_class)
            g.add_edge(
                f"object:{o.id}",
                f"concept:{o.object_class}",
                key="isA",
                kind="isA",
                probability=1.0,
            )
            for place_id in o.places:
                g.add_edge(f"object:{o.id}", f"place:{place_id}", key="at", kind="at")
        return g

    def to_rdf(self) -> rdflib.Graph:
        """The map as an ``rdflib.Graph`` in the KB's vocabulary (module docstring)."""
        from rdflib import OWL, RDF, RDFS, XSD, Graph, Literal, Namespace, URIRef

        kr = Namespace(KNOWROB)
        wr = Namespace(WRRA)

        def inst(name: str) -> URIRef:
            return wr[quote(name, safe="")]

        def cls(name: str) -> URIRef:
            return kr[quote(name, safe="")]

        g = Graph()
        g.bind("knowrob", kr)
        g.bind("wrra", wr)
        root = wr["map"]
        g.add((root, RDF.type, wr.SemanticMap))
        if self.current_place is not None:
            g.add((root, wr.currentPlace, inst(self.current_place)))
        for p in self.places:
            node = inst(p.id)
            g.add((node, RDF.type, wr.Place))
            g.add((node, RDFS.label, Literal(p.id)))
            g.add((node, wr.visited, Literal(p.visited)))
            g.add((node, wr.explored, Literal(p.explored)))
            if p.room is not None:
                g.add((node, wr.believedRoom, cls(p.room)))
            for room_class, prob in p.posterior:
                belief = inst(f"{p.id}_{room_class}")
                g.add((node, wr.hasRoomBelief, belief))
                g.add((belief, RDF.type, wr.RoomBelief))
                g.add((belief, wr.roomClass, cls(room_class)))
                g.add((belief, wr.probability, Literal(prob, datatype=XSD.double)))
                g.add((cls(room_class), RDF.type, OWL.Class))
        for d in self.doors:
            node = inst(d.id)
            g.add((node, RDF.type, wr.Door))
            g.add((node, RDFS.label, Literal(d.id)))
            g.add((node, wr.visited, Literal(d.visited)))
            for place_id in d.places:
                g.add((node, wr.at, inst(place_id)))
        for c in self.connections:
            g.add((inst(c.a), wr.connectedTo, inst(c.b)))
            g.add((inst(c.b), wr.connectedTo, inst(c.a)))
            g.add((inst(c.door), wr.connects, inst(c.a)))
            g.add((inst(c.door), wr.connects, inst(c.b)))
        for o in self.objects:
            node = inst(o.id)
            g.add((node, RDF.type, cls(o.object_class)))
            g.add((cls(o.object_class), RDF.type, OWL.Class))
            g.add((node, RDFS.label, Literal(o.id)))
            for place_id in o.places:
                g.add((node, wr.at, inst(place_id)))
        return g

    def to_turtle(self) -> str:
        """The RDF export serialized as Turtle."""
        return self.to_rdf().serialize(format="turtle")


class MapBuilder:
    """The mutable semantic map that perception updates while the robot moves.

    Every method is cheap (dicts and sets); :meth:`snapshot` builds the frozen
    :class:`SemanticMap`. Beliefs are computed on demand and cached per place until
    an object is added to that place.

    Args:
        inference: Computes the room posterior of a place's objects.
    """

    def __init__(self, inference: PlaceInference) -> None:
        self.inference = inference
        self._places: list[str] = []
        self._objects: dict[str, dict[str, str]] = {}  # place -> object id -> class
        self._doors: dict[str, dict[str, None]] = {}  # place -> seen doors (ordered)
        self._visited_places: set[str] = set()
        self._explored: set[str] = set()
        self._object_class: dict[str, str] = {}
        self._object_places: dict[str, list[str]] = {}
        self._door_order: dict[str, None] = {}
        self._door_visited: set[str] = set()
        self._beyond: dict[tuple[str, str], str] = {}  # (door, from place) -> place
        self._connections: list[Connection] = []
        self._beliefs: dict[tuple[str, bool], PlaceBelief] = {}
        self._glimpsed: set[str] = set()  # objects only seen through a door so far
        self._named = 0  # places named so far (a merged place's id is never reused)
        self._merged: dict[str, str] = {}  # merged place -> the place it became

    # -- places -------------------------------------------------------------------

    @property
    def places(self) -> tuple[str, ...]:
        return tuple(self._places)

    def new_place(self) -> str:
        """Name the next place (``p<n+1>``, ``n`` the places named so far); it is not
        yet visited."""
        self._named += 1
        place = f"p{self._named}"
        self._places.append(place)
        self._objects[place] = {}
        self._doors[place] = {}
        return place

    def _check_place(self, place: str) -> None:
        if place not in self._objects:
            raise PerceptionError(f"unknown place {place!r} (places: {', '.join(self._places)})")

    def resolve(self, place: str) -> str:
        """The place ``place`` is now: itself, or the place it was merged into."""
        while place in self._merged:
            place = self._merged[place]
        return place

    def merge(self, keep: str, drop: str) -> None:
        """Recognise ``drop`` as the same place as ``keep``: its objects, doors, links
        and flags become ``keep``'s, and ``drop`` leaves the map (:meth:`resolve`
        maps it to ``keep``). A door joins two places, so two places that the same
        door leads to from ``keep`` and from ``drop`` are merged too.
        """
        self._check_place(keep)
        self._check_place(drop)
        if keep == drop:
            return
        for oid, cls in self._objects.pop(drop).items():
            self._objects[keep][oid] = cls
            self._object_places[oid] = [keep]
        for door in self._doors.pop(drop):
            self._doors[keep][door] = None
        if drop in self._visited_places:
            self._visited_places.discard(drop)
            self._visited_places.add(keep)
        if drop in self._explored:
            self._explored.discard(drop)
            self._explored.add(keep)
        self._places.remove(drop)
        self._merged[drop] = keep
        self._changed(keep)
        self._changed(drop)
        # Links: (door, drop) -> x becomes (door, keep) -> x; x -> drop becomes keep.
        also: list[tuple[str, str]] = []
        beyond = self._beyond
        self._beyond = {}
        for (door, a), b in beyond.items():
            a, b = (keep if a == drop else a), (keep if b == drop else b)
            if a == b:
                continue  # a door does not join a place to itself
            held = self._beyond.get((door, a))
            if held is not None and held != b:
                also.append((held, b))
                continue
            self._beyond[(door, a)] = b
        seen: set[tuple[str, str, str]] = set()
        connections = []
        for c in self._connections:
            a, b = (keep if c.a == drop else c.a), (keep if c.b == drop else c.b)
            if a == b:
                continue
            first, second = sorted((a, b), key=self._places.index)
            if (first, second, c.door) not in seen:
                seen.add((first, second, c.door))
                connections.append(Connection(first, second, c.door))
        self._connections = connections
        for a, b in also:
            a, b = self.resolve(a), self.resolve(b)
            if a != b:
                first, second = sorted((a, b), key=self._places.index)
                self.merge(first, second)

    def enter(self, place: str) -> None:
        """Record that the robot is (or has been) in ``place``."""
        self._check_place(place)
        self._visited_places.add(place)

    def is_visited(self, place: str) -> bool:
        """True once the robot has been in ``place`` (not just seen it through a door)."""
        return place in self._visited_places

    def mark_explored(self, place: str) -> None:
        self._check_place(place)
        self._explored.add(place)

    def is_explored(self, place: str) -> bool:
        return place in self._explored

    # -- objects ------------------------------------------------------------------

    def check_object(self, detection: ObjectDetection) -> None:
        """Raise if ``detection`` gives a known object a different class."""
        known = self._object_class.get(detection.object_id)
        if known is not None and known != detection.object_class:
            raise PerceptionError(
                f"object {detection.object_id!r} detected as {detection.object_class!r} "
                f"but earlier as {known!r}"
            )

    def add_object(self, place: str, detection: ObjectDetection, *, glimpse: bool = False) -> bool:
        """Assign an object to ``place``; True if it is new to the place.

        Each object belongs to one place. ``glimpse`` marks an object seen from
        another place through a door: a later sighting from inside a place moves it
        there, a glimpse never moves an object seen from inside its place.
        """
        self.check_object(detection)
        self._check_place(place)
        oid = detection.object_id
        objects = self._objects[place]
        if oid in objects:
            if not glimpse and oid in self._glimpsed:
                self._glimpsed.discard(oid)
                self._changed(place)
            return False
        held = self._object_places.get(oid)
        if held:
            if glimpse or oid not in self._glimpsed:
                return False
            old = held[0]
            del self._objects[old][oid]
            self._changed(old)
            held.clear()
        objects[oid] = detection.object_class
        self._object_class[oid] = detection.object_class
        self._object_places.setdefault(oid, []).append(place)
        if glimpse:
            self._glimpsed.add(oid)
        else:
            self._glimpsed.discard(oid)
        self._changed(place)
        return True

    def move_object(self, object_id: str, place: str, *, glimpse: bool) -> None:
        """Reassign a known object to ``place`` (perception learned better where it
        lies, e.g. a door it was seen through became known)."""
        self._check_place(place)
        held = self._object_places.get(object_id)
        if not held:
            raise PerceptionError(f"unknown object {object_id!r}")
        old = held[0]
        cls = self._objects[old].pop(object_id)
        self._changed(old)
        held[:] = [place]
        self._objects[place][object_id] = cls
        if glimpse:
            self._glimpsed.add(object_id)
        else:
            self._glimpsed.discard(object_id)
        self._changed(place)

    def remove_object(self, object_id: str) -> None:
        """Take an object out of its place (it was found to lie elsewhere)."""
        held = self._object_places.get(object_id)
        if not held:
            raise PerceptionError(f"unknown object {object_id!r}")
        old = held.pop()
        del self._objects[old][object_id]
        self._changed(old)
        self._glimpsed.discard(object_id)

    def is_glimpsed(self, object_id: str) -> bool:
        """True for an object only seen through a door so far."""
        return object_id in self._glimpsed

    def doors_of(self, place: str) -> frozenset[str]:
        """The doors known to bound ``place``: seen from it, passed or looked
        through from it."""
        linked = {d for (d, p) in self._beyond if p == place}
        return frozenset(self._doors[place]) | linked

    def place_of(self, object_id: str) -> str | None:
        """The place an object is assigned to, ``None`` if unknown."""
        held = self._object_places.get(object_id)
        return held[0] if held else None

    def object_classes(self, place: str) -> tuple[str, ...]:
        """The classes of the place's objects, one entry per object, in sighting order."""
        return tuple(self._objects[place].values())

    def objects(self, place: str) -> tuple[tuple[str, str], ...]:
        """``(object id, class)`` of the place's objects, in sighting order."""
        self._check_place(place)
        return tuple(self._objects[place].items())

    def has_objects(self, place: str) -> bool:
        return bool(self._objects[place])

    def belief(self, place: str, *, inside_only: bool = False) -> PlaceBelief:
        """The place's believed room and posterior (recomputed only after a change).

        By default over all the place's objects, glimpsed ones included;
        ``inside_only`` counts only the objects seen while in the place (what the
        situation of the place the robot is in rests on).
        """
        key = (place, inside_only)
        belief = self._beliefs.get(key)
        if belief is None:
            objects = self._objects[place]
            classes = [c for o, c in objects.items() if not (inside_only and o in self._glimpsed)]
            belief = self.inference.infer(classes) if classes else UNKNOWN_PLACE
            self._beliefs[key] = belief
        return belief

    def _changed(self, place: str) -> None:
        self._beliefs.pop((place, False), None)
        self._beliefs.pop((place, True), None)

    # -- doors --------------------------------------------------------------------

    def see_door(self, place: str, door: str) -> None:
        """Record that ``door`` was seen while in ``place``."""
        self._doors[place][door] = None
        self._door_order[door] = None

    def known_doors(self, place: str) -> frozenset[str]:
        """The doors ever seen while in ``place``."""
        return frozenset(self._doors[place])

    def door_visited(self, door: str) -> bool:
        return door in self._door_visited

    def mark_door_visited(self, door: str) -> None:
        self._door_order[door] = None
        self._door_visited.add(door)

    def beyond(self, door: str, place: str) -> str | None:
        """The place reached by passing ``door`` from ``place``, if known."""
        return self._beyond.get((door, place))

    def link(self, door: str, a: str, b: str) -> None:
        """Record that ``door`` joins places ``a`` and ``b``."""
        self._check_place(a)
        self._check_place(b)
        if self._beyond.get((door, a)) == b:
            return
        self._beyond[(door, a)] = b
        self._beyond[(door, b)] = a
        self._door_order[door] = None
        first, second = sorted((a, b), key=self._places.index)
        self._connections.append(Connection(first, second, door))

    # -- export -------------------------------------------------------------------

    def snapshot(self, current_place: str | None) -> SemanticMap:
        """A frozen copy of the map."""
        place_rank = {p: i for i, p in enumerate(self._places)}
        door_places: dict[str, set[str]] = {d: set() for d in self._door_order}
        for place, doors in self._doors.items():
            for door in doors:
                door_places[door].add(place)
        for (door, place), _ in self._beyond.items():
            door_places[door].add(place)
        places = tuple(
            PlaceNode(
                id=p,
                room=(belief := self.belief(p)).room,
                posterior=belief.posterior,
                objects=tuple(self._objects[p]),
                doors=tuple(self._doors[p]),
                visited=p in self._visited_places,
                explored=p in self._explored,
            )
            for p in self._places
        )
        doors = tuple(
            DoorNode(
                id=d,
                visited=d in self._door_visited,
                places=tuple(sorted(door_places[d], key=place_rank.__getitem__)),
            )
            for d in self._door_order
        )
        objects = tuple(
            ObjectNode(id=o, object_class=c, places=tuple(self._object_places[o]))
            for o, c in self._object_class.items()
        )
        return SemanticMap(places, doors, objects, tuple(self._connections), current_place)
