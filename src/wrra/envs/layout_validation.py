"""The rules of a valid house layout, checked all at once.

:func:`validate_layout` collects every fault, each starting with its JSON path (e.g.
``doors[2].rooms[1]: no room 'r9'``), and raises one :class:`~wrra.errors.LayoutError`
whose ``faults`` lists them. The rules, in the order they are checked:

1. **Size.** At most :data:`~wrra.envs.dimensions.MAX_LAYOUT_ROOMS` rooms,
   :data:`~wrra.envs.dimensions.MAX_LAYOUT_DOORS` doors and
   :data:`~wrra.envs.dimensions.MAX_LAYOUT_OBJECTS` objects.
2. **Numbers.** Every number is finite; every coordinate and length lies within
   :data:`~wrra.envs.dimensions.MAX_COORDINATE` (1 km) of 0, every angle within
   :data:`~wrra.envs.dimensions.MAX_ROTATION` (two turns). Faults here stop the check:
   geometry on such numbers means nothing.
3. **Ids.** Unique per kind, and usable as constants of the relational vocabulary
   (``inRoom(kitchen)``, ``goToDoor(d1)``): what :class:`wrra.relational.logic.Atom`
   accepts as an argument, not starting with an upper-case letter (that is a variable).
4. **Classes.** Room and object classes the knowledge base knows (subclasses accepted
   through its class-hierarchy backoff).
5. **Rooms** at least :data:`~wrra.envs.dimensions.MIN_ROOM_SIDE` a side, not
   overlapping.
6. **Doors** join two different rooms on the wall they share, at least
   :data:`~wrra.envs.dimensions.MIN_DOOR_WIDTH` wide (the robot plus its clearance),
   leaving :data:`~wrra.envs.dimensions.DOOR_WALL_MARGIN` of wall each side; no two
   doors join the same pair of rooms.
7. **Objects** lie inside their room clear of the walls, overlap no other object and
   stay :data:`~wrra.envs.dimensions.DOOR_CLEARANCE` from every door centre.
8. **Target and start.** A room of the target class exists, and one of them can be
   recognised: it holds objects whose most likely room class (the KB's posterior)
   is the target class. The start room is not of that class and the robot's disc
   fits at the start pose.
9. **Reachability.** Every room is reachable from the start through doors
   (:func:`~wrra.envs.door_graph.door_graph`), and inside each room the robot's
   footprint can move between all its doors and the start
   (:func:`~wrra.envs.traversal.room_passage_faults`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import networkx as nx

from wrra.envs.dimensions import (
    DOOR_CLEARANCE,
    DOOR_WALL_MARGIN,
    MAX_COORDINATE,
    MAX_LAYOUT_DOORS,
    MAX_LAYOUT_OBJECTS,
    MAX_LAYOUT_ROOMS,
    MAX_ROTATION,
    MIN_DOOR_WIDTH,
    MIN_ROOM_SIDE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.door_graph import door_graph
from wrra.envs.planar import EPS, point_polygon_distance, polygons_overlap, shared_wall
from wrra.envs.traversal import room_passage_faults
from wrra.errors import LayoutError, UnknownConceptError
from wrra.perception.place_inference import most_likely_room
from wrra.relational.logic import Atom, is_variable

if TYPE_CHECKING:
    from wrra.envs.layout_types import ConceptSource, HouseLayout

__all__ = ["default_kb", "id_fault", "validate_layout"]


def default_kb() -> ConceptSource:
    """The shipped knowledge base, :meth:`wrra.kb.OmicsKB.load` (cached there)."""
    from wrra.kb import OmicsKB  # the KB is loaded (and cached) only when needed

    return OmicsKB.load()


def validate_layout(layout: HouseLayout, kb: ConceptSource | None = None) -> HouseLayout:
    """Check every rule of the module doc; return ``layout`` when all hold.

    Args:
        layout: the layout to check.
        kb: the knowledge base that must know every class; ``None`` loads
            :class:`wrra.kb.OmicsKB`.

    Raises:
        LayoutError: listing every fault found, each starting with its JSON path.
    """
    faults = _size_faults(layout)
    if not faults:
        numbers = _number_faults(layout)
        if numbers:  # geometry on such numbers means nothing; ids still do
            faults = sorted(numbers + _all_id_faults(layout), key=_section_order)
        else:
            faults = _rule_faults(layout, default_kb() if kb is None else kb)
    if faults:
        raise LayoutError.of(faults)
    return layout


def id_fault(ident: object) -> str | None:
    """Why ``ident`` cannot be a constant of the relational vocabulary, or ``None``.

    >>> id_fault("d1") is None
    True
    >>> id_fault("d-1")
    "'d-1' is not a name of ASCII letters, digits and '_' (e.g. 'd1')"
    >>> id_fault("Kitchen")
    "'Kitchen' starts with an upper-case letter, which makes it a variable"
    """
    if not isinstance(ident, str) or not ident.strip():
        return f"expected a non-empty string, got {ident!r}"
    try:
        Atom("id", (ident,))  # the vocabulary's own syntax for an argument
    except ValueError:
        return f"{ident!r} is not a name of ASCII letters, digits and '_' (e.g. 'd1')"
    if is_variable(ident):
        return f"{ident!r} starts with an upper-case letter, which makes it a variable"
    return None


# -- size and numbers --------------------------------------------------------------


def _size_faults(layout: HouseLayout) -> list[str]:
    out = []
    for section, limit in (
        ("rooms", MAX_LAYOUT_ROOMS),
        ("doors", MAX_LAYOUT_DOORS),
        ("objects", MAX_LAYOUT_OBJECTS),
    ):
        n = len(getattr(layout, section))
        if n > limit:
            out.append(f"{section}: {n} {section}; a layout has at most {limit} {section}")
    if not layout.rooms:
        out.append("rooms: a house needs at least one room")
    return out


def _number_faults(layout: HouseLayout) -> list[str]:
    out: list[str] = []

    def check(values: Sequence[object], path: str, angle_at: int | None = None) -> None:
        for i, v in enumerate(values):
            p = f"{path}[{i}]" if len(values) > 1 or angle_at is not None else path
            if isinstance(v, bool) or not isinstance(v, int | float):
                out.append(f"{p}: expected a number, got {v!r}")
            elif not math.isfinite(v):
                out.append(f"{p}: must be finite, got {v}")
            elif i == angle_at:
                if abs(v) > MAX_ROTATION:
                    out.append(f"{p}: angle {v:g} rad is beyond +-{MAX_ROTATION:g} (two turns)")
            elif abs(v) > MAX_COORDINATE:
                out.append(f"{p}: {v:g} m is beyond +-{MAX_COORDINATE:g} m (the house limit)")

    for i, r in enumerate(layout.rooms):
        q = r.rect
        check((q.x0, q.y0, q.x1, q.y1), f"rooms[{i}].rect")
    for i, d in enumerate(layout.doors):
        check(tuple(d.position), f"doors[{i}].position")
        check((d.width,), f"doors[{i}].width")
    for i, o in enumerate(layout.objects):
        check(tuple(o.pose), f"objects[{i}].pose", angle_at=2)
        check(tuple(o.footprint), f"objects[{i}].footprint")
    check(tuple(layout.start.pose), "start.pose", angle_at=2)
    return out


# -- the rules -----------------------------------------------------------------------


def _close(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def _room_class_fault(kb: ConceptSource, cls: str) -> str | None:
    if cls in kb.rooms:
        return None
    try:
        # The KB answers with the class it backs off to (a str or a record with .used).
        resolved = kb.resolve(cls)
        resolved = getattr(resolved, "used", resolved)
    except UnknownConceptError:
        resolved = None
    if resolved not in kb.rooms:
        return f"unknown room class {cls!r}{_close(cls, kb.rooms)}"
    return None


def _object_class_fault(kb: ConceptSource, cls: str) -> str | None:
    if cls in kb.objects:
        return None
    try:
        kb.resolve(cls)
    except UnknownConceptError as exc:
        return f"unknown object class {cls!r}: {exc}"
    return None


def _known_room(kb: ConceptSource, cls: str) -> str:
    """The KB's room class for ``cls``: itself, or the class it backs off to."""
    if cls in kb.rooms:
        return cls
    resolved = kb.resolve(cls)
    return str(getattr(resolved, "used", resolved))


def _unrecognisable_target(layout: HouseLayout, kb: ConceptSource) -> str | None:
    """Why no room of the target class can be recognised, or ``None``.

    A place is recognised by the objects seen in it: the robot believes the most
    likely room class for them (the KB's posterior, ties to the class that sorts
    first, as :mod:`wrra.perception.place_inference` decides). So a target room must
    hold objects that, all seen, point to the target class. Rooms whose objects have
    unknown classes are left to those faults.
    """
    target = _known_room(kb, layout.target)
    held: dict[str, list[str]] = {}
    for o in layout.objects:
        held.setdefault(o.room, []).append(o.object_class)
    reasons = []
    for room in layout.rooms_of_class(layout.target):
        classes = held.get(room.id, [])
        if not classes:
            reasons.append(f"{room.id!r} holds no object")
            continue
        try:
            believed = most_likely_room(kb.room_posterior(classes))
        except UnknownConceptError:
            return None  # an unknown object class, reported as such
        if believed == target:
            return None
        reasons.append(
            f"the objects in {room.id!r} ({', '.join(sorted(classes))}) point to {believed!r}"
        )
    return (
        f"no room of class {layout.target!r} can be recognised, and a room is recognised "
        f"only by the objects in it: {'; '.join(reasons)}"
    )


def _id_faults(ids: Sequence[str], kind: str, section: str) -> list[str]:
    out, seen = [], {}
    for i, ident in enumerate(ids):
        why = id_fault(ident)
        if why:
            out.append(f"{section}[{i}].id: {why}")
        elif ident in seen:
            out.append(
                f"{section}[{i}].id: duplicate {kind} id {ident!r} (also {section}[{seen[ident]}])"
            )
        else:
            seen[ident] = i
    return out


def _fmt(*values: float) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _all_id_faults(layout: HouseLayout) -> list[str]:
    faults = _id_faults([r.id for r in layout.rooms], "room", "rooms")
    faults += _id_faults([d.id for d in layout.doors], "door", "doors")
    return faults + _id_faults([o.id for o in layout.objects], "object", "objects")


def _section_order(fault: str) -> int:
    """Faults listed section by section, as the JSON form orders them."""
    for k, section in enumerate(("rooms", "doors", "objects", "start")):
        if fault.startswith(section):
            return k
    return 4


def _rule_faults(layout: HouseLayout, kb: ConceptSource) -> list[str]:
    faults = _all_id_faults(layout)
    index: dict[str, int] = {}
    for i, r in enumerate(layout.rooms):
        index.setdefault(r.id, i)
    geometry_ok = True

    def fault(path: str, message: str, geometric: bool = True) -> None:
        nonlocal geometry_ok
        faults.append(f"{path}: {message}")
        geometry_ok = geometry_ok and not geometric

    for i, r in enumerate(layout.rooms):
        why = _room_class_fault(kb, r.room_class)
        if why:
            fault(f"rooms[{i}].class", why, geometric=False)
        q = r.rect
        if q.width < MIN_ROOM_SIDE - EPS or q.height < MIN_ROOM_SIDE - EPS:
            fault(
                f"rooms[{i}].rect",
                f"room {r.id!r} is {q.width:g} m x {q.height:g} m; each side must be at "
                f"least {MIN_ROOM_SIDE:g} m (and x1 > x0, y1 > y0)",
            )
    # Sweep along x: only rooms whose x-ranges overlap are compared.
    order = sorted(range(len(layout.rooms)), key=lambda k: layout.rooms[k].rect.x0)
    active: list[int] = []
    overlaps = []
    for j in order:
        qb = layout.rooms[j].rect
        active = [i for i in active if layout.rooms[i].rect.x1 - qb.x0 > EPS]
        for i in active:
            qa = layout.rooms[i].rect
            if (
                min(qa.x1, qb.x1) - max(qa.x0, qb.x0) > EPS
                and min(qa.y1, qb.y1) - max(qa.y0, qb.y0) > EPS
            ):
                overlaps.append((max(i, j), min(i, j)))
        active.append(j)
    for j, i in sorted(overlaps):
        fault(
            f"rooms[{j}].rect",
            f"room {layout.rooms[j].id!r} overlaps room {layout.rooms[i].id!r} (rooms[{i}])",
        )

    pairs: dict[frozenset[str], str] = {}
    for i, d in enumerate(layout.doors):
        p = f"doors[{i}]"
        missing = False
        for k, rid in enumerate(d.rooms):
            if rid not in index:
                fault(f"{p}.rooms[{k}]", f"no room {rid!r}")
                missing = True
        if missing:
            continue
        if d.rooms[0] == d.rooms[1]:
            fault(f"{p}.rooms", f"a door joins two different rooms, got {d.rooms[0]!r} twice")
            continue
        pair = frozenset(d.rooms)
        if pair in pairs:
            fault(
                f"{p}.rooms",
                f"rooms {d.rooms[0]!r} and {d.rooms[1]!r} are already joined by door "
                f"{pairs[pair]!r}",
            )
        pairs.setdefault(pair, d.id)
        if d.width < MIN_DOOR_WIDTH - EPS:
            fault(
                f"{p}.width",
                f"door {d.id!r} is {d.width:g} m wide; the robot needs at least "
                f"{MIN_DOOR_WIDTH:g} m (its {2 * ROBOT_RADIUS:g} m plus clearance)",
            )
        wall = shared_wall(
            layout.rooms[index[d.rooms[0]]].rect, layout.rooms[index[d.rooms[1]]].rect
        )
        if wall is None:
            fault(f"{p}.rooms", f"rooms {d.rooms[0]!r} and {d.rooms[1]!r} share no wall")
            continue
        axis, c, lo, hi = wall
        along, across = (
            (d.position[1], d.position[0]) if axis == "x" else (d.position[0], d.position[1])
        )
        where = f"{'x' if axis == 'x' else 'y'} = {c:g} from {lo:g} to {hi:g}"
        if abs(across - c) > 1e-6 or not lo - EPS <= along <= hi + EPS:
            fault(
                f"{p}.position",
                f"{_fmt(*d.position)} is not on the wall that {d.rooms[0]!r} and "
                f"{d.rooms[1]!r} share ({where})",
            )
            continue
        half = d.width / 2.0 + DOOR_WALL_MARGIN
        if along - half < lo - 1e-6 or along + half > hi + 1e-6:
            fault(
                f"{p}.width",
                f"door {d.id!r} ({d.width:g} m at {_fmt(*d.position)}) does not fit the "
                f"shared wall ({where}) with {DOOR_WALL_MARGIN:g} m of wall each side",
            )

    polys = [o.corners() for o in layout.objects]
    inner_margin = WALL_THICKNESS / 2.0
    by_room: dict[str, list[int]] = {}
    for i, o in enumerate(layout.objects):
        p = f"objects[{i}]"
        why = _object_class_fault(kb, o.object_class)
        if why:
            fault(f"{p}.class", why, geometric=False)
        if o.room not in index:
            fault(f"{p}.room", f"no room {o.room!r}")
            continue
        if o.footprint[0] <= 0.0 or o.footprint[1] <= 0.0:
            fault(f"{p}.footprint", f"must be positive, got {_fmt(*o.footprint)}")
            continue
        q = layout.rooms[index[o.room]].rect
        if not q.contains(o.pose[0], o.pose[1]):
            fault(
                f"{p}.pose",
                f"object {o.id!r} at {_fmt(*o.pose[:2])} is outside its room {o.room!r}",
            )
            continue
        if not all(q.contains(x, y, inner_margin - 1e-6) for x, y in polys[i]):
            fault(
                f"{p}.pose",
                f"object {o.id!r} overlaps a wall of room {o.room!r} "
                f"(walls are {WALL_THICKNESS:g} m thick)",
            )
        for k in by_room.get(o.room, ()):
            if polygons_overlap(polys[i], polys[k]):
                fault(p, f"object {o.id!r} overlaps object {layout.objects[k].id!r} (objects[{k}])")
                break
        by_room.setdefault(o.room, []).append(i)
        for d in layout.doors:
            if (
                o.room in d.rooms
                and point_polygon_distance(*d.position, polys[i]) < DOOR_CLEARANCE - 1e-6
            ):
                fault(
                    f"{p}.pose",
                    f"object {o.id!r} is within {DOOR_CLEARANCE:g} m of the centre of door "
                    f"{d.id!r} (keep door fronts clear)",
                )

    why = _room_class_fault(kb, layout.target)
    if why:
        fault("target", why, geometric=False)
    elif not layout.rooms_of_class(layout.target):
        fault("target", f"no room of class {layout.target!r}", geometric=False)
    else:
        why = _unrecognisable_target(layout, kb)
        if why:
            fault("target", why, geometric=False)
    s = layout.start
    if s.room not in index:
        fault("start.room", f"no room {s.room!r}")
        return faults
    start_room = layout.rooms[index[s.room]]
    if start_room.room_class == layout.target:
        fault(
            "start.room",
            f"the start room {s.room!r} is of the target class {layout.target!r}",
            geometric=False,
        )
    x, y = s.pose[0], s.pose[1]
    if not start_room.rect.contains(x, y):
        fault("start.pose", f"{_fmt(x, y)} is outside the start room {s.room!r}")
    elif not start_room.rect.contains(x, y, inner_margin + ROBOT_RADIUS - 1e-6):
        fault(
            "start.pose",
            f"{_fmt(x, y)} is too close to a wall of room {s.room!r} for the robot "
            f"(radius {ROBOT_RADIUS:g} m)",
        )
    for i, o in enumerate(layout.objects):
        if o.room == s.room and point_polygon_distance(x, y, polys[i]) < ROBOT_RADIUS - 1e-6:
            fault(
                "start.pose", f"the robot at {_fmt(x, y)} overlaps object {o.id!r} (objects[{i}])"
            )

    reached = nx.node_connected_component(door_graph(layout), s.room)
    for i, r in enumerate(layout.rooms):
        if r.id not in reached:
            fault(
                f"rooms[{i}]",
                f"room {r.id!r} is not reachable from the start room {s.room!r} through doors",
                geometric=False,
            )
    if geometry_ok:
        faults += room_passage_faults(layout, index)
    return faults
