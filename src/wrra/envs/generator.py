"""Seeded procedural houses in disjoint families: ``train`` (the only source of
training houses) and the held-out ``eval``, ``stress``, ``large`` and ``grid``.

>>> layout = generate_layout(7, family="eval")  # doctest: +SKIP
>>> layout.name
'eval-7'

``train`` and ``eval`` houses have 4 to 12 rooms of at least 3 m x 3 m. Half of the
plans are a hallway hub with a row of rooms on one or both sides; the others are a grid
of columns and rows whose cells are merged into rooms of varied sizes (and whose
corners are sometimes left out, giving L-shaped outlines). Doors join rooms that share
a wall: first a random spanning tree of the room adjacency, so every room is reachable,
then sometimes a few more doors, which make loops. Room classes are plausible (exactly
one kitchen, at least one living room, bedroom and bathroom where there is room, bigger
classes in bigger rooms) and each room holds 1 to 4 objects drawn from the KB's typical
objects for its class, placed against the walls, clear of door fronts and of the
room's centre. The robot starts at the centre of a room not of the target class.

The held-out families test what ``train`` does not show:

- ``stress`` (4 to 14 rooms): a corridor 1 to 2 m deep with rooms 1 to 3 m wide and up
  to 12 m long on its sides, every door :data:`~wrra.envs.dimensions.MIN_DOOR_WIDTH`
  wide, and furniture along the walls up to the clearance limits (a passage of
  ``MIN_DOOR_WIDTH`` kept across each room, door fronts kept
  :data:`~wrra.envs.dimensions.DOOR_CLEARANCE` clear). Some draws fail validation (the
  furniture closes a passage); :func:`draw_layout` returns a draw as it is, and
  :func:`generate_layout` draws again until one validates.
- ``large`` (9 to 14 rooms): two parallel hallways with a row of rooms between them and
  one outside each; every room between them opens onto both, so each hallway has 6 or
  more doors and the house has loops.
- ``grid`` (6 to 14 rooms): a grid of rooms with most neighbouring pairs joined by a
  door, so many loops.

Each family draws from ``numpy.random.SeedSequence([family_key, seed])`` with a
distinct key per family, and names its houses ``"<family>-<seed>"``, so no two
families ever share a house.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import networkx as nx
import numpy as np

from wrra.envs.dimensions import (
    DOOR_CLEARANCE,
    DOOR_WALL_MARGIN,
    MIN_DOOR_WIDTH,
    PASSAGE_CLEARANCE,
    ROBOT_RADIUS,
    WALL_THICKNESS,
)
from wrra.envs.layout_types import (
    ConceptSource,
    Door,
    HouseLayout,
    HouseObject,
    Rect,
    Room,
    Start,
)
from wrra.envs.layout_validation import default_kb
from wrra.envs.planar import point_polygon_distance, polygons_overlap, shared_wall
from wrra.errors import LayoutError

__all__ = [
    "FAMILIES",
    "FAMILY_ROOMS",
    "HELD_OUT_FAMILIES",
    "MAX_ROOMS",
    "MIN_ROOMS",
    "SOURCE_FAMILY",
    "draw_layout",
    "family_layouts",
    "generate_layout",
]

#: The seed families; no two ever share a house.
FAMILIES: tuple[str, ...] = ("train", "eval", "stress", "large", "grid")
#: The only family that training draws from.
SOURCE_FAMILY = "train"
#: The families that evaluation draws from, never used in training.
HELD_OUT_FAMILIES: tuple[str, ...] = tuple(f for f in FAMILIES if f != SOURCE_FAMILY)
#: Fewest and most rooms of a ``train`` or ``eval`` house.
MIN_ROOMS, MAX_ROOMS = 4, 12
#: Fewest and most rooms of a house, per family.
FAMILY_ROOMS: dict[str, tuple[int, int]] = {
    "train": (MIN_ROOMS, MAX_ROOMS),
    "eval": (MIN_ROOMS, MAX_ROOMS),
    "stress": (4, 14),
    "large": (9, 14),
    "grid": (6, 14),
}

# Distinct entropy words per family (the first four letters in ASCII).
_FAMILY_KEYS = {
    "train": 0x74726169,
    "eval": 0x6576616C,
    "stress": 0x73747265,
    "large": 0x6C617267,
    "grid": 0x67726964,
}
_MIN_SIDE, _MAX_SIDE = 3.0, 5.0
_HALL_DEPTH = (3.0, 3.6)
_DOOR_WIDTHS = (0.8, 0.9, 1.0)
# Keep a disc around each room's centre free: behaviors drive there to look around.
_CENTRE_CLEARANCE = 0.6
_GAP = 0.03  # between an object and its wall, and between objects
_CANDIDATES = 6  # typical objects considered per room, most probable first
_ATTEMPTS = 200

# Width along the wall and depth into the room, metres; others get _DEFAULT_FOOTPRINT.
_FOOTPRINTS: dict[str, tuple[float, float]] = {
    "Armchair": (0.8, 0.8),
    "Bathtub": (1.7, 0.8),
    "Bed": (2.0, 1.0),
    "BedsideTable": (0.5, 0.4),
    "Bench": (1.2, 0.45),
    "Bookshelf": (1.0, 0.35),
    "Candle": (0.2, 0.2),
    "Chair": (0.45, 0.45),
    "ChinaCabinet": (1.2, 0.5),
    "CoatRack": (0.4, 0.4),
    "CoffeeTable": (1.0, 0.5),
    "Cupboard": (1.0, 0.5),
    "Desk": (1.2, 0.6),
    "DiningTable": (1.6, 0.9),
    "Dishwasher": (0.6, 0.6),
    "Dresser": (1.0, 0.5),
    "Fireplace": (1.5, 0.5),
    "Freezer": (0.7, 0.7),
    "Kettle": (0.3, 0.3),
    "Lamp": (0.4, 0.4),
    "Microwave": (0.5, 0.4),
    "Oven": (0.6, 0.6),
    "Painting": (0.8, 0.1),
    "Piano": (1.5, 0.6),
    "Pillow": (0.5, 0.4),
    "PottedPlant": (0.4, 0.4),
    "Refrigerator": (0.7, 0.7),
    "ShoeRack": (0.8, 0.35),
    "Shower": (0.9, 0.9),
    "Sideboard": (1.4, 0.45),
    "Sink": (0.6, 0.45),
    "Sofa": (2.0, 0.9),
    "Stove": (0.6, 0.6),
    "Table": (1.2, 0.8),
    "Telephone": (0.3, 0.3),
    "Television": (1.2, 0.4),
    "Toaster": (0.3, 0.3),
    "Toilet": (0.4, 0.7),
    "Toothbrush": (0.2, 0.2),
    "Towel": (0.5, 0.2),
    "TrashCan": (0.4, 0.4),
    "UmbrellaStand": (0.3, 0.3),
    "Vase": (0.3, 0.3),
    "Wardrobe": (1.2, 0.6),
    "WashingMachine": (0.6, 0.6),
}
_DEFAULT_FOOTPRINT = (0.5, 0.5)

# Room classes beyond the first few, with weights and caps on how many a house has.
_BASE_CLASSES = ("Kitchen", "LivingRoom", "BedRoom", "BathRoom")
_EXTRA_CLASSES = ("BedRoom", "BathRoom", "DiningRoom", "LivingRoom", "Hallway")
_EXTRA_WEIGHTS = (0.4, 0.25, 0.2, 0.1, 0.05)
_CAPS = {"Kitchen": 1, "DiningRoom": 1, "LivingRoom": 2, "Hallway": 2, "BathRoom": 3}
# Bigger classes go to bigger rooms (a noisy ranking).
_SIZE_RANK = {
    "LivingRoom": 3.0,
    "DiningRoom": 2.5,
    "Kitchen": 2.0,
    "BedRoom": 1.5,
    "Hallway": 1.0,
    "BathRoom": 0.5,
}
_TARGETS = ("Kitchen", "BathRoom", "BedRoom", "DiningRoom", "LivingRoom")
_TARGET_WEIGHTS = (0.4, 0.15, 0.15, 0.15, 0.15)


class _Retry(Exception):
    """This draw cannot be completed; draw again from the same generator."""


@dataclass(frozen=True, slots=True)
class _Plan:
    rects: tuple[Rect, ...]
    hub: int | None  # index of the hallway hub, if any
    edges: tuple[tuple[int, int], ...]  # adjacent pairs (i < j), sorted


def generate_layout(
    seed: int, family: str = "train", rooms: int | None = None, kb: ConceptSource | None = None
) -> HouseLayout:
    """A valid procedural house, the same for the same arguments.

    Args:
        seed: a non-negative integer.
        family: one of :data:`FAMILIES`; the families never share a house.
        rooms: the number of rooms, within the family's :data:`FAMILY_ROOMS`; ``None``
            draws it from the seed.
        kb: the knowledge base for room furnishing and validation; ``None`` loads
            :class:`wrra.kb.OmicsKB`.

    Returns:
        A validated layout named ``"<family>-<seed>"`` (``"-r<rooms>"`` appended when
        ``rooms`` is given): the first draw of the seed that validates.

    Raises:
        LayoutError: an unknown family, a negative seed or a room count out of range.
    """
    kb = default_kb() if kb is None else kb
    name = ""
    for layout in _draws(seed, family, rooms, kb):
        name = layout.name
        try:
            return layout.validate(kb)
        except LayoutError:
            continue  # a draw that a family's limits let through but the rules reject
    raise LayoutError(f"{name}: no valid house found in {_ATTEMPTS} draws")  # pragma: no cover


def draw_layout(
    seed: int, family: str = "train", rooms: int | None = None, kb: ConceptSource | None = None
) -> HouseLayout:
    """The first complete draw of a seed, not validated: what :func:`generate_layout`
    returns when that draw is valid. Use it to measure how often a family's draws are
    valid (:func:`wrra.envs.layout_validation.validate_layout`).

    Raises:
        LayoutError: as :func:`generate_layout`.
    """
    kb = default_kb() if kb is None else kb
    return next(_draws(seed, family, rooms, kb))


def _draws(seed: int, family: str, rooms: int | None, kb: ConceptSource) -> Iterator[HouseLayout]:
    """Up to ``_ATTEMPTS`` complete draws of one seed's generator, in order."""
    if family not in FAMILIES:
        raise LayoutError(f"family: unknown family {family!r} (families: {', '.join(FAMILIES)})")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise LayoutError(f"seed: expected a non-negative integer, got {seed!r}")
    low, high = FAMILY_ROOMS[family]
    if rooms is not None and (
        isinstance(rooms, bool)
        or not isinstance(rooms, int | np.integer)
        or not low <= rooms <= high
    ):
        raise LayoutError(f"rooms: expected an integer from {low} to {high}, got {rooms!r}")
    rng = np.random.default_rng(np.random.SeedSequence([_FAMILY_KEYS[family], int(seed)]))
    n = int(rng.integers(low, high + 1)) if rooms is None else int(rooms)
    name = f"{family}-{int(seed)}" + ("" if rooms is None else f"-r{int(rooms)}")
    draw = _DRAWS[family]
    for _ in range(_ATTEMPTS):
        try:
            yield draw(rng, n, kb, name)
        except _Retry:
            continue


def family_layouts(
    family: str, n: int, start: int = 0, kb: ConceptSource | None = None
) -> tuple[HouseLayout, ...]:
    """The houses of seeds ``start, start + 1, ..., start + n - 1`` of a family."""
    kb = default_kb() if kb is None else kb
    return tuple(generate_layout(s, family=family, kb=kb) for s in range(start, start + n))


# -- plan ----------------------------------------------------------------------


def _sizes(rng: np.random.Generator, count: int) -> list[float]:
    return [round(float(v), 1) for v in rng.uniform(_MIN_SIDE, _MAX_SIDE, size=count)]


def _cumulative(widths: list[float], origin: float = 0.0) -> list[float]:
    edges = [origin]
    for w in widths:
        edges.append(round(edges[-1] + w, 3))
    return edges


def _split(rng: np.random.Generator, total: float, count: int) -> list[float]:
    """``count`` widths of at least ``_MIN_SIDE`` that sum to ``total``."""
    spare = total - _MIN_SIDE * count
    shares = rng.dirichlet(np.ones(count)) * spare
    widths = [round(_MIN_SIDE + float(s), 1) for s in shares[:-1]]
    widths.append(round(total - sum(widths), 3))
    if widths[-1] < _MIN_SIDE:
        raise _Retry
    return widths


def _hub_plan(rng: np.random.Generator, n: int) -> _Plan:
    side = n - 1
    one_sided = side <= 4 and rng.random() < 0.4
    top = side if one_sided else math.ceil(side / 2)
    bottom = side - top
    top_widths = _sizes(rng, top)
    xs_top = _cumulative(top_widths)
    length = xs_top[-1]
    xs_bottom = _cumulative(_split(rng, length, bottom)) if bottom else []
    if xs_bottom:
        xs_bottom[-1] = length  # the same float, so the end walls line up exactly
    hall = round(float(rng.uniform(*_HALL_DEPTH)), 1)
    bottom_depths = _sizes(rng, bottom)
    base = max(bottom_depths, default=0.0)
    y_hall0, y_hall1 = base, round(base + hall, 3)
    rects = [Rect(0.0, y_hall0, length, y_hall1)]
    for i, d in enumerate(_sizes(rng, top)):
        rects.append(Rect(xs_top[i], y_hall1, xs_top[i + 1], round(y_hall1 + d, 3)))
    for j, d in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y_hall0 - d, 3), xs_bottom[j + 1], y_hall0))
    return _Plan(tuple(rects), 0, _adjacency(rects))


def _grid_plan(rng: np.random.Generator, n: int) -> _Plan:
    cells = n + int(rng.integers(0, n // 3 + 2))
    rows = int(rng.integers(1, 4))
    cols = math.ceil(cells / rows)
    while cols > 6:
        rows += 1
        cols = math.ceil(cells / rows)
    xs, ys = _cumulative(_sizes(rng, cols)), _cumulative(_sizes(rng, rows))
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
            raise _Retry
        i, j = pairs[int(rng.integers(len(pairs)))]
        a, b = rects[i], rects[j]
        merged = Rect(min(a.x0, b.x0), min(a.y0, b.y0), max(a.x1, b.x1), max(a.y1, b.y1))
        rects = [r for k, r in enumerate(rects) if k not in (i, j)] + [merged]
        rects.sort(key=lambda r: (r.y0, r.x0))
    return _Plan(tuple(rects), None, _adjacency(rects))


def _mergeable(a: Rect, b: Rect) -> bool:
    """True when the two rectangles share a whole edge, so their union is a rectangle."""
    wall = shared_wall(a, b)
    if wall is None:
        return False
    if wall[0] == "x":
        return a.y0 == b.y0 and a.y1 == b.y1
    return a.x0 == b.x0 and a.x1 == b.x1


def _adjacency(rects: list[Rect], min_shared: float = _MIN_SIDE) -> tuple[tuple[int, int], ...]:
    """The pairs of rooms whose shared wall is at least ``min_shared`` long."""
    out = []
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            wall = shared_wall(rects[i], rects[j])
            if wall is not None and wall[3] - wall[2] >= min_shared - 1e-9:
                out.append((i, j))
    return tuple(out)


# -- doors, classes, furniture ---------------------------------------------------


def _few_loops(rng: np.random.Generator, rest: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """None to three of the remaining adjacent pairs (most houses are trees)."""
    extra = min(len(rest), int(rng.choice([0, 0, 0, 1, 1, 2, 3])))
    if not extra:
        return []
    picks = rng.choice(len(rest), size=extra, replace=False)
    return [rest[int(k)] for k in sorted(picks)]


def _many_loops(rng: np.random.Generator, rest: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """Half to all of the remaining adjacent pairs."""
    count = int(rng.integers(math.ceil(len(rest) / 2), len(rest) + 1))
    picks = rng.choice(len(rest), size=count, replace=False)
    return [rest[int(k)] for k in sorted(picks)]


def _door_edges(
    rng: np.random.Generator,
    plan: _Plan,
    hub: int | None,
    loops: Callable[[np.random.Generator, list[tuple[int, int]]], list[tuple[int, int]]] = (
        _few_loops
    ),
) -> list[tuple[int, int]]:
    """A random spanning tree of the adjacency (hub edges preferred), plus loops."""
    weights = rng.uniform(0.0, 1.0, size=len(plan.edges))
    if hub is not None:
        weights += np.array([0.0 if hub in e else 0.6 for e in plan.edges])
    graph = nx.Graph()
    graph.add_nodes_from(range(len(plan.rects)))
    for (a, b), w in zip(plan.edges, weights.tolist(), strict=True):
        graph.add_edge(a, b, weight=w)
    if not nx.is_connected(graph):
        raise _Retry
    # Random weights make the minimum spanning tree a random spanning tree.
    tree = {tuple(sorted(e)) for e in nx.minimum_spanning_edges(graph, data=False)}
    chosen = [e for e in plan.edges if e in tree]
    rest = sorted(e for e in plan.edges if e not in tree)
    return sorted(chosen + loops(rng, rest))


def _room_classes(rng: np.random.Generator, plan: _Plan, halls: frozenset[int]) -> list[str]:
    """Room classes, ``halls`` being hallways; bigger classes go to bigger rooms."""
    free = [i for i in range(len(plan.rects)) if i not in halls]
    classes = list(_BASE_CLASSES[: len(free)])
    while len(classes) < len(free):
        cls = str(rng.choice(_EXTRA_CLASSES, p=_EXTRA_WEIGHTS))
        if classes.count(cls) + (cls == "Hallway") * len(halls) < _CAPS.get(cls, 99):
            classes.append(cls)
    area = {i: plan.rects[i].width * plan.rects[i].height for i in free}
    by_size = sorted(free, key=lambda i: area[i] * float(rng.uniform(0.8, 1.25)), reverse=True)
    ranked = sorted(
        classes, key=lambda c: _SIZE_RANK[c] + float(rng.uniform(0.0, 0.8)), reverse=True
    )
    out = ["Hallway"] * len(plan.rects)
    for i, cls in zip(by_size, ranked, strict=True):
        out[i] = cls
    return out


def _place_doors(
    rng: np.random.Generator,
    plan: _Plan,
    edges: list[tuple[int, int]],
    ids: list[str],
    widths: tuple[float, ...] = _DOOR_WIDTHS,
) -> list[Door]:
    doors = []
    for k, (a, b) in enumerate(edges):
        wall = shared_wall(plan.rects[a], plan.rects[b])
        assert wall is not None
        axis, c, lo, hi = wall
        width = float(rng.choice(widths))
        # Away from the wall's ends, which are the corners that furniture can use.
        margin = max(width / 2 + DOOR_WALL_MARGIN, min(1.0, (hi - lo) / 2))
        along = round(float(rng.uniform(lo + margin, hi - margin)) / 0.05) * 0.05
        along = round(min(max(along, lo + margin), hi - margin), 3)
        position = (c, along) if axis == "x" else (along, c)
        doors.append(Door(f"d{k + 1}", (ids[a], ids[b]), position, width))
    return doors


def _footprint_at(rect: Rect, side: int, along: float, size: tuple[float, float]):
    """Pose of an object of ``size`` against wall ``side`` (0 bottom, 1 right, 2 top,
    3 left) at ``along`` in [0, 1] of the free span of that wall."""
    w, d = size
    inset = WALL_THICKNESS / 2 + _GAP
    off = inset + d / 2
    if side in (0, 2):
        lo, hi = rect.x0 + inset + w / 2, rect.x1 - inset - w / 2
        x = lo + along * (hi - lo)
        y = rect.y0 + off if side == 0 else rect.y1 - off
        return (round(x, 3), round(y, 3), 0.0), (w, d), hi >= lo
    lo, hi = rect.y0 + inset + w / 2, rect.y1 - inset - w / 2
    y = lo + along * (hi - lo)
    x = rect.x1 - off if side == 1 else rect.x0 + off
    return (round(x, 3), round(y, 3), math.pi / 2), (w, d), hi >= lo


def _furnish(
    rng: np.random.Generator, room: Room, doors: list[Door], kb: ConceptSource
) -> list[HouseObject]:
    candidates = list(dict.fromkeys(kb.typical_objects(room.room_class)))[:_CANDIDATES]
    if not candidates:
        raise _Retry
    count = min(int(rng.integers(1, 5)), len(candidates))
    p = np.array([1.0 / (k + 1) for k in range(len(candidates))])
    picks = [
        candidates[int(k)]
        for k in rng.choice(len(candidates), size=count, replace=False, p=p / p.sum())
    ]
    # If none of the picks fits, the remaining candidates are tried in order.
    order = picks + [c for c in candidates if c not in picks]
    centre = room.rect.center
    centre_box = (centre, _CENTRE_CLEARANCE)
    door_points = [d.position for d in doors if room.id in d.rooms]
    placed: list[HouseObject] = []
    for cls in order:
        if len(placed) >= count:
            break
        if len(placed) and cls not in picks:
            break
        size = _FOOTPRINTS.get(cls, _DEFAULT_FOOTPRINT)
        for _ in range(12):
            side = int(rng.integers(4))
            pose, fp, fits = _footprint_at(room.rect, side, float(rng.random()), size)
            if not fits:
                continue
            obj = HouseObject(f"{room.id}_{len(placed) + 1}", cls, room.id, pose, fp)
            poly = obj.corners()
            if point_polygon_distance(*centre_box[0], poly) < centre_box[1]:
                continue
            if any(
                point_polygon_distance(x, y, poly) < DOOR_CLEARANCE + 0.05 for x, y in door_points
            ):
                continue
            grown = HouseObject(
                "", cls, room.id, pose, (fp[0] + 2 * _GAP, fp[1] + 2 * _GAP)
            ).corners()
            if any(polygons_overlap(grown, other.corners()) for other in placed):
                continue
            placed.append(obj)
            break
    if not placed:
        raise _Retry
    return placed


def _draw(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    """A ``train`` or ``eval`` house: a hallway hub or a merged grid."""
    use_hub = rng.random() < 0.5
    plan = _hub_plan(rng, n) if use_hub else _grid_plan(rng, n)
    if len(plan.rects) != n:
        raise _Retry
    hub = plan.hub
    if hub is None and n >= 5 and rng.random() < 0.35:
        degree = [sum(i in e for e in plan.edges) for i in range(n)]
        best = max(degree)
        tied = [i for i in range(n) if degree[i] == best]
        hub = tied[int(rng.integers(len(tied)))]
    halls = frozenset() if hub is None else frozenset({hub})
    return _house(rng, plan, halls, kb, name, lambda: _door_edges(rng, plan, hub))


def _house(
    rng: np.random.Generator,
    plan: _Plan,
    halls: frozenset[int],
    kb: ConceptSource,
    name: str,
    door_edges: Callable[[], list[tuple[int, int]]],
    door_widths: tuple[float, ...] = _DOOR_WIDTHS,
    furnish: Callable[..., list[HouseObject]] | None = None,
) -> HouseLayout:
    """Classes, doors, furniture, target and start for a plan, drawn in that order."""
    n = len(plan.rects)
    classes = _room_classes(rng, plan, halls)
    counts: dict[str, int] = {}
    ids = []
    for cls in classes:
        counts[cls] = counts.get(cls, 0) + 1
        ids.append(f"{cls.lower()}{counts[cls]}")
    edges = door_edges()
    doors = _place_doors(rng, plan, edges, ids, door_widths)
    rooms = [Room(ids[i], classes[i], plan.rects[i]) for i in range(n)]
    objects: list[HouseObject] = []
    for room in rooms:
        objects += (furnish or _furnish)(rng, room, doors, kb)
    present = [t for t in _TARGETS if t in classes]
    weights = np.array([_TARGET_WEIGHTS[_TARGETS.index(t)] for t in present])
    target = str(present[int(rng.choice(len(present), p=weights / weights.sum()))])
    starts = [r for r in rooms if r.room_class != target]
    start_room = starts[int(rng.integers(len(starts)))]
    theta = round(float(rng.uniform(-math.pi, math.pi)), 4)
    cx, cy = start_room.rect.center
    start = Start(start_room.id, (round(cx, 3), round(cy, 3), theta))
    return HouseLayout(name, tuple(rooms), tuple(doors), tuple(objects), start, target)


# -- the held-out families ------------------------------------------------------------

# Stress: rooms and corridors from 1 m wide, rooms up to 12 m long.
_STRESS_SIDE = 1.0
_STRESS_WIDTH = (1.0, 3.0)
_STRESS_LENGTH = (1.0, 12.0)
_STRESS_CORRIDOR = (1.0, 2.0)
# Space kept free across a room, wall face to wall face: a door's worth, and 2 cm.
_STRESS_PASSAGE = MIN_DOOR_WIDTH + 0.02
# Free disc around the start (a room's centre): the robot plus its clearance.
_STRESS_CENTRE = ROBOT_RADIUS + PASSAGE_CLEARANCE + 0.02
_STRESS_OBJECTS = 6
# Large: hallways narrower than the rooms.
_LARGE_HALL_DEPTH = (2.0, 3.0)


def _stress_side(rng: np.random.Generator, low: float, high: float, p_low: float) -> float:
    """``low`` with probability ``p_low``, else uniform in ``[low, high]`` (0.1 m steps)."""
    if rng.random() < p_low:
        return low
    return round(float(rng.uniform(low, high)), 1)


def _stress_split(rng: np.random.Generator, total: float, count: int) -> list[float]:
    """``count`` widths of at least 1 m that sum to ``total``."""
    spare = total - _STRESS_SIDE * count
    if spare < 0:
        raise _Retry
    shares = rng.dirichlet(np.ones(count)) * spare
    widths = [round(_STRESS_SIDE + float(v), 1) for v in shares[:-1]]
    widths.append(round(total - sum(widths), 3))
    if widths[-1] < _STRESS_SIDE:
        raise _Retry
    return widths


def _stress_plan(rng: np.random.Generator, n: int) -> _Plan:
    """A corridor (room 0) with narrow, long rooms on one or both sides."""
    side = n - 1
    top = side if side <= 5 and rng.random() < 0.3 else math.ceil(side / 2)
    bottom = side - top
    xs_top = _cumulative([_stress_side(rng, *_STRESS_WIDTH, 0.35) for _ in range(top)])
    length = xs_top[-1]
    xs_bottom = _cumulative(_stress_split(rng, length, bottom)) if bottom else []
    if xs_bottom:
        xs_bottom[-1] = length
    corridor = _stress_side(rng, *_STRESS_CORRIDOR, 0.5)
    bottom_depths = [_stress_side(rng, *_STRESS_LENGTH, 0.2) for _ in range(bottom)]
    base = max(bottom_depths, default=0.0)
    y0, y1 = base, round(base + corridor, 3)
    rects = [Rect(0.0, y0, length, y1)]
    for i in range(top):
        depth = _stress_side(rng, *_STRESS_LENGTH, 0.2)
        rects.append(Rect(xs_top[i], y1, xs_top[i + 1], round(y1 + depth, 3)))
    for j, depth in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y0 - depth, 3), xs_bottom[j + 1], y0))
    return _Plan(tuple(rects), 0, _adjacency(rects, min_shared=_STRESS_SIDE))


def _draw_stress(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = _stress_plan(rng, n)
    return _house(
        rng,
        plan,
        frozenset({0}),
        kb,
        name,
        lambda: _door_edges(rng, plan, 0),
        door_widths=(MIN_DOOR_WIDTH,),
        furnish=_furnish_to_the_limits,
    )


def _furnish_to_the_limits(
    rng: np.random.Generator, room: Room, doors: list[Door], kb: ConceptSource
) -> list[HouseObject]:
    """Objects along the walls, as deep as the passage across the room allows, as
    close to door centres and to the room's centre as the rules allow."""
    candidates = list(dict.fromkeys(kb.typical_objects(room.room_class)))[:_CANDIDATES]
    if not candidates:
        raise _Retry
    rect = room.rect
    count = min(_STRESS_OBJECTS, 1 + int(rng.integers(0, 2 + int(rect.width * rect.height // 4))))
    # Across each wall: the inner extent of the room perpendicular to it.
    across = {0: rect.height, 2: rect.height, 1: rect.width, 3: rect.width}
    depth_used = {0: 0.0, 1: 0.0, 2: 0.0, 3: 0.0}
    door_points = [d.position for d in doors if room.id in d.rooms]
    centre = rect.center
    placed: list[HouseObject] = []
    for _ in range(8 * count):
        if len(placed) >= count:
            break
        cls = candidates[int(rng.integers(len(candidates)))]
        side = int(rng.integers(4))
        w, d = _FOOTPRINTS.get(cls, _DEFAULT_FOOTPRINT)
        limit = across[side] - WALL_THICKNESS - 2 * _GAP - _STRESS_PASSAGE
        limit -= depth_used[(side + 2) % 4]
        d = min(d, round(limit, 2))
        if d < 0.1:
            continue
        pose, fp, fits = _footprint_at(rect, side, float(rng.random()), (w, d))
        if not fits:
            continue
        obj = HouseObject(f"{room.id}_{len(placed) + 1}", cls, room.id, pose, fp)
        poly = obj.corners()
        if point_polygon_distance(*centre, poly) < _STRESS_CENTRE:
            continue
        if any(point_polygon_distance(x, y, poly) < DOOR_CLEARANCE + 0.01 for x, y in door_points):
            continue
        grown = HouseObject("", cls, room.id, pose, (fp[0] + 2 * _GAP, fp[1] + 2 * _GAP))
        if any(polygons_overlap(grown.corners(), other.corners()) for other in placed):
            continue
        placed.append(obj)
        depth_used[side] = max(depth_used[side], d)
    return placed


def _large_plan(rng: np.random.Generator, n: int) -> _Plan:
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
        raise _Retry
    b, m, t = splits[int(rng.integers(len(splits)))]
    xs_mid = _cumulative(_sizes(rng, m))
    length = xs_mid[-1]
    xs_bottom, xs_top = _cumulative(_split(rng, length, b)), _cumulative(_split(rng, length, t))
    xs_bottom[-1] = xs_top[-1] = length
    hall1, hall2 = (round(float(rng.uniform(*_LARGE_HALL_DEPTH)), 1) for _ in range(2))
    bottom_depths = _sizes(rng, b)
    mid_depth = _sizes(rng, 1)[0]
    y0 = max(bottom_depths)
    y1 = round(y0 + hall1, 3)
    y2 = round(y1 + mid_depth, 3)
    y3 = round(y2 + hall2, 3)
    rects = [Rect(0.0, y0, length, y1), Rect(0.0, y2, length, y3)]
    for j, depth in enumerate(bottom_depths):
        rects.append(Rect(xs_bottom[j], round(y0 - depth, 3), xs_bottom[j + 1], y0))
    for i in range(m):
        rects.append(Rect(xs_mid[i], y1, xs_mid[i + 1], y2))
    for k, depth in enumerate(_sizes(rng, t)):
        rects.append(Rect(xs_top[k], y3, xs_top[k + 1], round(y3 + depth, 3)))
    return _Plan(tuple(rects), 0, _adjacency(rects))


def _draw_large(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = _large_plan(rng, n)

    def edges() -> list[tuple[int, int]]:
        # Every room opens onto each hallway it borders; a few rooms onto a neighbour.
        onto_halls = [e for e in plan.edges if e[0] in (0, 1)]
        between = [e for e in plan.edges if e[0] not in (0, 1)]
        return sorted(onto_halls + _few_loops(rng, between))

    return _house(rng, plan, frozenset({0, 1}), kb, name, edges)


def _lattice_plan(rng: np.random.Generator, n: int) -> _Plan:
    """Rooms in 2 to 4 rows of up to two more columns; up to half of the last row left
    out to make ``n``; turned a quarter at random."""
    shapes = [(r, c) for r in range(2, 5) for c in range(r, r + 3) if 0 <= r * c - n <= c // 2]
    if not shapes:
        raise _Retry
    rows, cols = shapes[int(rng.integers(len(shapes)))]
    xs, ys = _cumulative(_sizes(rng, cols)), _cumulative(_sizes(rng, rows))
    cells = [(r, c) for r in range(rows) for c in range(cols)][:n]
    rects = [Rect(xs[c], ys[r], xs[c + 1], ys[r + 1]) for r, c in cells]
    if rng.random() < 0.5:
        rects = sorted((Rect(q.y0, q.x0, q.y1, q.x1) for q in rects), key=lambda q: (q.y0, q.x0))
    return _Plan(tuple(rects), None, _adjacency(rects))


def _draw_grid(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = _lattice_plan(rng, n)
    return _house(
        rng, plan, frozenset(), kb, name, lambda: _door_edges(rng, plan, None, _many_loops)
    )


_DRAWS: dict[str, Callable[[np.random.Generator, int, ConceptSource, str], HouseLayout]] = {
    "train": _draw,
    "eval": _draw,
    "stress": _draw_stress,
    "large": _draw_large,
    "grid": _draw_grid,
}
