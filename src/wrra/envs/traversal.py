"""Can the robot's footprint move between a room's doors? A clearance check on a grid.

Inside each room, the free space is sampled on a grid of :data:`TRAVERSAL_CELL`
metres (at most 400 cells a side: coarser in rooms over 20 m). A cell is passable when
the robot's disc fits there with
:data:`~wrra.envs.dimensions.PASSAGE_CLEARANCE` to spare: its exact distance to the
room's inner wall faces and to every object footprint is at least ``ROBOT_RADIUS +
PASSAGE_CLEARANCE`` less half a cell (a passage's midline may fall between cell centres).
So a gap of :data:`~wrra.envs.dimensions.MIN_DOOR_WIDTH` is always open, and one
narrower than ``MIN_DOOR_WIDTH - TRAVERSAL_CELL`` always closed.

The robot can go between two places of a room when passable cells join them
(4-neighbours). Every door of a room, and the start pose in the start room, must be
joined this way; otherwise the room's furniture closes a passage, and the fault names
the room, the doors cut off and the objects that block them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
from scipy import ndimage

from wrra.envs.dimensions import (
    DOOR_FRONT_DISTANCE,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.geometry import point_box_distance
from wrra.envs.planar import door_normal, shared_wall

if TYPE_CHECKING:
    from wrra.envs.layout_types import HouseLayout, Room

__all__ = ["TRAVERSAL_CELL", "room_passage_faults"]

#: The largest grid cell in metres; big rooms use more cells, up to _MAX_CELLS a side.
TRAVERSAL_CELL = 0.05
_MAX_CELLS = 400
_NEED = ROBOT_RADIUS + PASSAGE_CLEARANCE


def room_passage_faults(layout: HouseLayout, index: dict[str, int]) -> list[str]:
    """One fault per room of a (geometrically valid) layout whose furniture cuts its
    doors (or the start) apart; ``index`` maps room ids to their position."""
    faults = []
    for room in layout.rooms:
        objects = [o for o in layout.objects if o.room == room.id]
        doors = [d for d in layout.doors if room.id in d.rooms]
        with_start = layout.start.room == room.id
        if not objects or len(doors) + with_start < 2:
            continue  # an empty room (at least 1 m a side) always lets the robot through
        fault = _room_fault(layout, room, objects, doors, with_start)
        if fault:
            faults.append(f"rooms[{index[room.id]}]: {fault}")
    return faults


def _room_fault(layout, room: Room, objects, doors, with_start: bool) -> str | None:
    q = room.rect
    inset = WALL_THICKNESS / 2.0
    x0, y0, x1, y1 = q.x0 + inset, q.y0 + inset, q.x1 - inset, q.y1 - inset
    cell = max(TRAVERSAL_CELL, (x1 - x0) / _MAX_CELLS, (y1 - y0) / _MAX_CELLS)
    nx_, ny_ = max(1, math.ceil((x1 - x0) / cell)), max(1, math.ceil((y1 - y0) / cell))
    xs = x0 + (np.arange(nx_) + 0.5) * (x1 - x0) / nx_
    ys = y0 + (np.arange(ny_) + 0.5) * (y1 - y0) / ny_
    gx, gy = np.meshgrid(xs, ys, indexing="xy")  # (ny, nx)
    clearance = np.minimum.reduce([gx - x0, x1 - gx, gy - y0, y1 - gy])
    # Exact distances to each object, computed only near it: farther cells are clear of it.
    reach = _NEED + 2 * cell
    near_objects = []  # per object: its window of cells and their distances to it
    for o in objects:
        corners = np.array(o.corners())
        lo, hi = corners.min(axis=0) - reach, corners.max(axis=0) + reach
        cols = slice(*np.searchsorted(xs, (lo[0], hi[0])))
        rows = slice(*np.searchsorted(ys, (lo[1], hi[1])))
        box = np.array([(o.pose[0], o.pose[1], o.footprint[0] / 2, o.footprint[1] / 2, o.pose[2])])
        wx, wy = gx[rows, cols], gy[rows, cols]
        dist = point_box_distance(wx.ravel(), wy.ravel(), box)[:, 0].reshape(wx.shape)
        clearance[rows, cols] = np.minimum(clearance[rows, cols], dist)
        near_objects.append((rows, cols, dist))
    passable = clearance >= _NEED - cell / 2.0
    labels, _ = ndimage.label(passable)
    flat = labels.ravel()
    px, py = gx.ravel(), gy.ravel()

    graph = nx.Graph()
    places: list[str] = []
    for d in doors:
        other = d.rooms[1] if d.rooms[0] == room.id else d.rooms[0]
        wall = shared_wall(q, layout.room(other).rect)
        if wall is None:
            continue
        nrm = door_normal(q, wall)
        # The door's entry: its gap carried into the room up to the door's front point.
        along = py - d.position[1] if wall[0] == "x" else px - d.position[0]
        depth = (px - d.position[0]) * nrm[0] + (py - d.position[1]) * nrm[1]
        entry = (np.abs(along) <= d.width / 2.0) & (depth <= DOOR_FRONT_DISTANCE + cell)
        place = f"door {d.id!r}"
        places.append(place)
        graph.add_node(place)
        graph.add_edges_from((place, int(k)) for k in np.unique(flat[entry]) if k)
    if with_start:
        sx, sy = layout.start.pose[0], layout.start.pose[1]
        near = np.hypot(px - sx, py - sy) <= PASSAGE_CLEARANCE + 2 * cell
        place = "the start"
        places.append(place)
        graph.add_node(place)
        graph.add_edges_from((place, int(k)) for k in np.unique(flat[near]) if k)
    parts = [c for c in nx.connected_components(graph) if any(isinstance(p, str) for p in c)]
    if len(parts) <= 1:
        return None
    parts.sort(key=lambda c: min(places.index(p) for p in c if isinstance(p, str)))
    part_of = {k: i for i, c in enumerate(parts) for k in c if not isinstance(k, str)}
    # A blocking object borders passable space of two cut-off parts.
    blockers = []
    for o, (rows, cols, dist) in zip(objects, near_objects, strict=True):
        rim = labels[rows, cols][(dist <= reach) & (labels[rows, cols] > 0)]
        if len({part_of.get(int(lab)) for lab in np.unique(rim)} - {None}) >= 2:
            blockers.append(o.id)
    named = [
        " and ".join(sorted((p for p in c if isinstance(p, str)), key=places.index)) for c in parts
    ]
    by = f" (blocked by {', '.join(repr(b) for b in blockers)})" if blockers else ""
    return (
        f"furniture in room {room.id!r} leaves no passage {2 * _NEED:g} m wide for the "
        f"robot from {named[0]} to {' or '.join(named[1:])}{by}"
    )
