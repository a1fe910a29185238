"""Floor plans of generated houses: room rectangles and which rooms share a wall.

One plan per house shape, each drawn from a seeded generator: a hallway hub with rows
of rooms (:func:`hub_plan`), a grid of merged cells (:func:`merged_grid_plan`), a narrow
corridor with narrow, long rooms (:func:`corridor_plan`), two parallel hallways
(:func:`two_hallway_plan`) and a plain grid (:func:`lattice_plan`). The generator
(:mod:`wrra.envs.generator`) puts doors, classes and furniture on a plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wrra.envs.layout_types import Rect
from wrra.envs.planar import shared_wall

__all__ = [
    "FloorPlan",
    "RetryDraw",
    "adjacency",
    "corridor_plan",
    "cumulative",
    "hub_plan",
    "lattice_plan",
    "merged_grid_plan",
    "sizes",
    "split",
    "two_hallway_plan",
]

# Sides of train and eval rooms.
_MIN_SIDE, _MAX_SIDE = 3.0, 5.0
_HALL_DEPTH = (3.0, 3.6)
# Stress: rooms and corridors from 1 m wide, rooms from 2 m up to 12 m long. Shorter
# rooms could hold no object: furniture keeps DOOR_CLEARANCE (1.2 m) from each door's
# centre, and a room is recognised only by the objects in it.
_STRESS_SIDE = 1.0
_STRESS_WIDTH = (1.0, 3.0)
_STRESS_LENGTH = (2.0, 12.0)
_STRESS_CORRIDOR = (1.0, 2.0)
# The corridor runs on past its last doors at one end, so it too has room for objects.
_STRESS_CORRIDOR_END = (1.6, 3.0)
# Large: hallways narrower than the rooms.
_LARGE_HALL_DEPTH = (2.0, 3.0)


class RetryDraw(Exception):
    """This draw cannot be completed; draw again from the same generator."""


@dataclass(frozen=True, slots=True)
class FloorPlan:
    """Room rectangles, the hallway hub if there is one, and the pairs that may get a door."""

    rects: tuple[Rect, ...]
    hub: int | None  # index of the hallway hub, if any
    edges: tuple[tuple[int, int], ...]  # adjacent pairs (i < j), sorted


def sizes(rng: np.random.Generator, count: int) -> list[float]:
    """``count`` room sides from 3 to 5 m, in 0.1 m steps."""
    return [round(float(v), 1) for v in rng.uniform(_MIN_SIDE, _MAX_SIDE, size=count)]


def cumulative(widths: list[float], origin: float = 0.0) -> list[float]:
    """The edges of rooms of these widths placed side by side from ``origin``."""
    edges = [origin]
    for w in widths:
        edges.append(round(edges[-1] + w, 3))
    return edges


def split(
    rng: np.random.Generator, total: float, count: int, minimum: float = _MIN_SIDE
) -> list[float]:
    """``count`` widths of at least ``minimum`` that sum to ``total``."""
    spare = total - minimum * count
    shares = rng.dirichlet(np.ones(count)) * spare
    widths = [round(minimum + float(s), 1) for s in shares[:-1]]
    widths.append(round(total - sum(widths), 3))
    if widths[-1] < minimum:
        raise RetryDraw
    return widths


def hub_plan(rng: np.random.Generator, n: int) -> FloorPlan:
    """A hallway (room 0) 3 to 3.6 m deep with rooms on one or both of its sides."""
    side = n - 1
    one_sided = side <= 4 and rng.random() < 0.4
    top = side if one_sided else math.ceil(side / 2)
    bottom = side - top
    top_widths = sizes(rng, top)
    xs_top = cumulative(top_widths)
    length = xs_top[-1]
    xs_bottom = cumulative(split(rng, length, bottom)) if bottom else []
    if xs_bottom:
        xs_bottom[-1] = length  # the same float, so the end walls line up exactly
    hall = round(float(rng.uniform(*_HALL_DEPTH)), 1)
    bottom_depths = sizes(rng, bottom)
    base = max(bottom_depths, default=0.0)
    y_hall0, y_hall1 = base, round(base + hall, 3)
    rects = [Rect(0.0, y_hall0, length, y_hall1)]
    for i, d in enumerate(sizes(rng, top)):
        rects.append(Rect(xs_top[i], y_hall1, xs_top[i + 1], round(y_hall1 + d, 3)))
    for j, d in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y_hall0 - d, 3), xs_bottom[j + 1], y_hall0))
    return FloorPlan(tuple(rects), 0, adjacency(rects))


def merged_grid_plan(rng: np.random.Generator, n: int) -> FloorPlan:
    """A grid of up to 6 columns whose cells merge into ``n`` rooms, a corner now and
    then left out."""
    cells = n + int(rng.integers(0, n // 3 + 2))
    rows = int(rng.integers(1, 4))
    cols = math.ceil(cells / rows)
    while cols > 6:
        rows += 1
        cols = math.ceil(cells / rows)
    xs, ys = cumulative(sizes(rng, cols)), cumulative(sizes(rng, rows))
    grid = {
        (r, c): Rect(xs[c], ys[r], xs[c + 1], ys[r + 1]) for r in range(rows) for c in range(cols)
    }
    # Leave out a corner cell now and then (an L-shaped outline) while it stays connected.
    corners = [(0, 0), (0, cols - 1), (rows - 1, 0), (rows - 1, cols - 1)]
    if rows >= 2 and cols >= 2 and len(grid) > n and rng.random() < 0.4:
        del grid[corners[int(rng.integers(len(corners)))]]
    rects = [grid[k] for k in sorted(grid)]
    while len(rects) > n:
        pairs = [
            (i, j)
            for i in range(len(rects))
            for j in range(i + 1, len(rects))
            if _mergeable(rects[i], rects[j])
        ]
        if not pairs:
            raise RetryDraw
        i, j = pairs[int(rng.integers(len(pairs)))]
        a, b = rects[i], rects[j]
        merged = Rect(min(a.x0, b.x0), min(a.y0, b.y0), max(a.x1, b.x1), max(a.y1, b.y1))
        rects = [r for k, r in enumerate(rects) if k not in (i, j)] + [merged]
        rects.sort(key=lambda r: (r.y0, r.x0))
    return FloorPlan(tuple(rects), None, adjacency(rects))


def _mergeable(a: Rect, b: Rect) -> bool:
    """True when the two rectangles share a whole edge, so their union is a rectangle."""
    wall = shared_wall(a, b)
    if wall is None:
        return False
    if wall[0] == "x":
        return a.y0 == b.y0 and a.y1 == b.y1
    return a.x0 == b.x0 and a.x1 == b.x1


def adjacency(rects: list[Rect], min_shared: float = _MIN_SIDE) -> tuple[tuple[int, int], ...]:
    """The pairs of rooms whose shared wall is at least ``min_shared`` long."""
    out = []
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            wall = shared_wall(rects[i], rects[j])
            if wall is not None and wall[3] - wall[2] >= min_shared - 1e-9:
                out.append((i, j))
    return tuple(out)


def _stress_side(rng: np.random.Generator, low: float, high: float, p_low: float) -> float:
    """``low`` with probability ``p_low``, else uniform in ``[low, high]`` (0.1 m steps)."""
    if rng.random() < p_low:
        return low
    return round(float(rng.uniform(low, high)), 1)


def corridor_plan(rng: np.random.Generator, n: int) -> FloorPlan:
    """A corridor (room 0) with narrow, long rooms on one or both sides, running on
    past the rooms at one end."""
    side = n - 1
    top = side if side <= 5 and rng.random() < 0.3 else math.ceil(side / 2)
    bottom = side - top
    xs_top = cumulative([_stress_side(rng, *_STRESS_WIDTH, 0.35) for _ in range(top)])
    length = xs_top[-1]
    if length < _STRESS_SIDE * bottom:
        raise RetryDraw
    xs_bottom = cumulative(split(rng, length, bottom, _STRESS_SIDE)) if bottom else []
    if xs_bottom:
        xs_bottom[-1] = length
    corridor = _stress_side(rng, *_STRESS_CORRIDOR, 0.5)
    bottom_depths = [_stress_side(rng, *_STRESS_LENGTH, 0.2) for _ in range(bottom)]
    base = max(bottom_depths, default=0.0)
    y0, y1 = base, round(base + corridor, 3)
    end = _stress_side(rng, *_STRESS_CORRIDOR_END, 0.0)
    # The corridor's free end: past the last room, or before the first one.
    x0, x1 = (0.0, round(length + end, 3)) if rng.random() < 0.5 else (-end, length)
    rects = [Rect(x0, y0, x1, y1)]
    for i in range(top):
        depth = _stress_side(rng, *_STRESS_LENGTH, 0.2)
        rects.append(Rect(xs_top[i], y1, xs_top[i + 1], round(y1 + depth, 3)))
    for j, depth in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y0 - depth, 3), xs_bottom[j + 1], y0))
    return FloorPlan(tuple(rects), 0, adjacency(rects, min_shared=_STRESS_SIDE))


def two_hallway_plan(rng: np.random.Generator, n: int) -> FloorPlan:
    """Two parallel hallways (rooms 0 and 1) with rows of rooms below, between and
    above them; each hallway borders six rooms or more."""
    side = n - 2
    splits = [
        (b, m, side - b - m)
        for m in range(3, side)
        for b in range(1, side - m)
        if b + m >= 6 and side - b >= 6 and side - b - m >= 1
    ]
    if not splits:
        raise RetryDraw
    b, m, t = splits[int(rng.integers(len(splits)))]
    xs_mid = cumulative(sizes(rng, m))
    length = xs_mid[-1]
    if length < _MIN_SIDE * max(b, t):
        raise RetryDraw
    xs_bottom, xs_top = cumulative(split(rng, length, b)), cumulative(split(rng, length, t))
    xs_bottom[-1] = xs_top[-1] = length
    hall1, hall2 = (round(float(rng.uniform(*_LARGE_HALL_DEPTH)), 1) for _ in range(2))
    bottom_depths = sizes(rng, b)
    mid_depth = sizes(rng, 1)[0]
    y0 = max(bottom_depths)
    y1 = round(y0 + hall1, 3)
    y2 = round(y1 + mid_depth, 3)
    y3 = round(y2 + hall2, 3)
    rects = [Rect(0.0, y0, length, y1), Rect(0.0, y2, length, y3)]
    for j, depth in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y0 - depth, 3), xs_bottom[j + 1], y0))
    for i in range(m):
        rects.append(Rect(xs_mid[i], y1, xs_mid[i + 1], y2))
    for k, depth in enumerate(sizes(rng, t)):
        rects.append(Rect(xs_top[k], y3, xs_top[k + 1], round(y3 + depth, 3)))
    return FloorPlan(tuple(rects), 0, adjacency(rects))


def lattice_plan(rng: np.random.Generator, n: int) -> FloorPlan:
    """Rooms in 2 to 4 rows of up to two more columns; up to half of the last row left
    out to make ``n``; turned a quarter at random."""
    shapes = [(r, c) for r in range(2, 5) for c in range(r, r + 3) if 0 <= r * c - n <= c // 2]
    if not shapes:
        raise RetryDraw
    rows, cols = shapes[int(rng.integers(len(shapes)))]
    xs, ys = cumulative(sizes(rng, cols)), cumulative(sizes(rng, rows))
    cells = [(r, c) for r in range(rows) for c in range(cols)][:n]
    rects = [Rect(xs[c], ys[r], xs[c + 1], ys[r + 1]) for r, c in cells]
    if rng.random() < 0.5:
        rects = sorted((Rect(q.y0, q.x0, q.y1, q.x1) for q in rects), key=lambda q: (q.y0, q.x0))
    return FloorPlan(tuple(rects), None, adjacency(rects))
