"""The oracle's route: the shortest door-to-door path to the nearest target room.

The route is measured the way the robot's behaviors move: from the start pose in a
straight line to the front point of the first door (0.7 m before it), through the
door to the point 0.9 m inside the next room, straight to the front of the next door,
and so on, ending 0.9 m inside a room of the target class. Its length is the oracle's
path length ℓ in SPL = S·ℓ/max(p, ℓ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx

from wrra.envs.dimensions import DOOR_FRONT_DISTANCE, PASS_DISTANCE
from wrra.envs.door_graph import door_graph
from wrra.envs.layout_types import HouseLayout
from wrra.errors import LayoutError

__all__ = ["OracleRoute", "door_graph", "oracle_route"]

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class OracleRoute:
    """A route through doors.

    Attributes:
        doors: the doors passed, in order.
        rooms: the rooms visited, the start room first and the target room last
            (one more than ``doors``).
        length: the path length in metres along ``waypoints``.
        waypoints: the start position, then for each door its front point in the
            room being left and the point 0.9 m inside the room being entered.
    """

    doors: tuple[str, ...]
    rooms: tuple[str, ...]
    length: float
    waypoints: tuple[Point, ...]


def oracle_route(
    layout: HouseLayout, target: str | None = None, avoid: frozenset[str] = frozenset()
) -> OracleRoute:
    """The shortest route from the start pose into the nearest room of class ``target``.

    Args:
        layout: a valid layout.
        target: a room class; ``None`` means ``layout.target``.
        avoid: doors the route must not pass (the next-best route when one failed).

    Raises:
        LayoutError: no room of the target class, or none reachable.
    """
    target = layout.target if target is None else target
    goals = {r.id for r in layout.rooms_of_class(target)}
    if not goals:
        raise LayoutError(f"target: no room of class {target!r} in layout {layout.name!r}")
    start_xy = (layout.start.pose[0], layout.start.pose[1])
    if layout.start.room in goals:
        return OracleRoute((), (layout.start.room,), 0.0, (start_xy,))

    # A state is (door passed, room entered); it sits PASS_DISTANCE inside that room.
    # Where the robot enters a room decides the next leg, so rooms alone are not enough.
    inside: dict[tuple[str, str], Point] = {}
    front: dict[tuple[str, str], Point] = {}
    for d in layout.doors:
        for room_id in d.rooms:
            inside[(d.id, room_id)] = layout.door_front(d.id, room_id, PASS_DISTANCE)
            front[(d.id, room_id)] = layout.door_front(d.id, room_id, DOOR_FRONT_DISTANCE)

    graph = nx.DiGraph()
    sink = ("", "")

    def leave(node: tuple[str, str] | str, room_id: str, here: Point, came_by: str) -> None:
        for d in layout.doors_of(room_id):
            if d.id == came_by or d.id in avoid:
                continue
            nxt = layout.other_room(d.id, room_id)
            f = front[(d.id, room_id)]
            cost = math.dist(here, f) + math.dist(f, inside[(d.id, nxt)])
            graph.add_edge(node, (d.id, nxt), weight=cost)

    leave("start", layout.start.room, start_xy, "")
    for (door_id, room_id), here in inside.items():
        if room_id in goals:
            graph.add_edge((door_id, room_id), sink, weight=0.0)
        else:
            leave((door_id, room_id), room_id, here, door_id)
    try:
        length, path = nx.single_source_dijkstra(graph, "start", sink, weight="weight")
    except (nx.NetworkXNoPath, nx.NodeNotFound) as exc:
        raise LayoutError(
            f"target: no room of class {target!r} is reachable from the start in layout "
            f"{layout.name!r}"
        ) from exc
    steps = path[1:-1]
    doors = tuple(door_id for door_id, _ in steps)
    rooms = (layout.start.room, *(room_id for _, room_id in steps))
    waypoints: list[Point] = [start_xy]
    for prev, (door_id, room_id) in zip(rooms[:-1], steps, strict=True):
        waypoints += [front[(door_id, prev)], inside[(door_id, room_id)]]
    return OracleRoute(doors, rooms, float(length), tuple(waypoints))
