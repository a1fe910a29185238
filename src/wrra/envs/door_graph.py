"""The door graph of a house: rooms as nodes, one edge per door.

One graph serves layout validation (every room reachable from the start) and the
oracle (routes through doors).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import networkx as nx

if TYPE_CHECKING:
    from wrra.envs.layout_types import HouseLayout

__all__ = ["door_graph"]


def door_graph(layout: HouseLayout) -> nx.Graph:
    """The rooms as nodes and one edge per door.

    Nodes carry ``room_class``; edges carry ``door`` (its id) and ``weight``, the
    distance in metres from one room's centre to the door's centre and on to the
    other room's centre. Doors naming a room the layout lacks are left out.
    """
    graph = nx.Graph()
    centers = {}
    for r in layout.rooms:
        graph.add_node(r.id, room_class=r.room_class)
        centers[r.id] = r.rect.center
    for d in layout.doors:
        a, b = d.rooms
        if a in centers and b in centers:
            weight = math.dist(centers[a], d.position) + math.dist(d.position, centers[b])
            graph.add_edge(a, b, door=d.id, weight=weight)
    return graph
