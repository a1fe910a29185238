"""Seeded procedural houses in disjoint families: ``train`` (the only source of
training houses) and the held-out ``eval``, ``stress``, ``large`` and ``grid``.

>>> layout = generate_layout(7, family="eval")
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

- ``stress`` (4 to 14 rooms): a corridor 1 to 2 m deep with rooms 1 to 3 m wide and 2
  to 12 m long on its sides (the corridor runs on 1.6 to 3 m past the rooms at one
  end), every door :data:`~wrra.envs.dimensions.MIN_DOOR_WIDTH` wide, and furniture
  along the walls up to the clearance limits (a passage of ``MIN_DOOR_WIDTH`` kept
  across each room, door fronts kept :data:`~wrra.envs.dimensions.DOOR_CLEARANCE`
  clear). Every room, the corridor too, holds at least one object typical of its
  class, so that it can be recognised (a room shorter than 2 m could hold none:
  all of it would lie within ``DOOR_CLEARANCE`` of its door). Some draws may fail
  validation; :func:`draw_layout` returns a draw as it is, and
  :func:`generate_layout` draws again until one validates.
- ``large`` (9 to 14 rooms): two parallel hallways with a row of rooms between them and
  one outside each; every room between them opens onto both, so each hallway has 6 or
  more doors and the house has loops.
- ``grid`` (6 to 14 rooms): a grid of rooms with most neighbouring pairs joined by a
  door, so many loops.

The shapes are :mod:`wrra.envs.floor_plans`, the furniture :mod:`wrra.envs.furnishing`;
this module puts doors and room classes on a plan. Each family draws from
``numpy.random.SeedSequence([family_key, seed])`` with a
distinct key per family, and names its houses ``"<family>-<seed>"``, so no two
families ever share a house.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator

import networkx as nx
import numpy as np

from wrra.envs.dimensions import (
    DOOR_WALL_MARGIN,
    MIN_DOOR_WIDTH,
)
from wrra.envs.floor_plans import (
    FloorPlan,
    RetryDraw,
    corridor_plan,
    hub_plan,
    lattice_plan,
    merged_grid_plan,
    two_hallway_plan,
)
from wrra.envs.furnishing import furnish, furnish_to_the_limits
from wrra.envs.layout_types import (
    ConceptSource,
    Door,
    HouseLayout,
    HouseObject,
    Room,
    Start,
)
from wrra.envs.layout_validation import default_kb
from wrra.envs.planar import shared_wall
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
_DOOR_WIDTHS = (0.8, 0.9, 1.0)
_ATTEMPTS = 200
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
    if kb is None and isinstance(seed, int) and isinstance(family, str):
        # Envs over a family draw a house every reset; the shipped KB gives the same
        # house for the same arguments, so it is drawn and validated once.
        return _generate_with_shipped_kb(seed, family, rooms)
    return _generate(seed, family, rooms, default_kb() if kb is None else kb)


@functools.lru_cache(maxsize=256)
def _generate_with_shipped_kb(seed: int, family: str, rooms: int | None) -> HouseLayout:
    return _generate(seed, family, rooms, default_kb())


def _generate(seed: int, family: str, rooms: int | None, kb: ConceptSource) -> HouseLayout:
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
        except RetryDraw:
            continue


def family_layouts(
    family: str, n: int, start: int = 0, kb: ConceptSource | None = None
) -> tuple[HouseLayout, ...]:
    """The houses of seeds ``start, start + 1, ..., start + n - 1`` of a family."""
    kb = default_kb() if kb is None else kb
    return tuple(generate_layout(s, family=family, kb=kb) for s in range(start, start + n))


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
    plan: FloorPlan,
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
        raise RetryDraw
    # Random weights make the minimum spanning tree a random spanning tree.
    tree = {tuple(sorted(e)) for e in nx.minimum_spanning_edges(graph, data=False)}
    chosen = [e for e in plan.edges if e in tree]
    rest = sorted(e for e in plan.edges if e not in tree)
    return sorted(chosen + loops(rng, rest))


def _room_classes(rng: np.random.Generator, plan: FloorPlan, halls: frozenset[int]) -> list[str]:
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
    plan: FloorPlan,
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
        # On a wall under 2 m both bounds are its middle, up to rounding: keep them ordered.
        low = lo + margin
        along = round(float(rng.uniform(low, max(low, hi - margin))) / 0.05) * 0.05
        along = round(min(max(along, lo + margin), hi - margin), 3)
        position = (c, along) if axis == "x" else (along, c)
        doors.append(Door(f"d{k + 1}", (ids[a], ids[b]), position, width))
    return doors


def _draw(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    """A ``train`` or ``eval`` house: a hallway hub or a merged grid."""
    use_hub = rng.random() < 0.5
    plan = hub_plan(rng, n) if use_hub else merged_grid_plan(rng, n)
    if len(plan.rects) != n:
        raise RetryDraw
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
    plan: FloorPlan,
    halls: frozenset[int],
    kb: ConceptSource,
    name: str,
    door_edges: Callable[[], list[tuple[int, int]]],
    door_widths: tuple[float, ...] = _DOOR_WIDTHS,
    furnisher: Callable[..., list[HouseObject]] = furnish,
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
        objects += furnisher(rng, room, doors, kb)
    present = [t for t in _TARGETS if t in classes]
    weights = np.array([_TARGET_WEIGHTS[_TARGETS.index(t)] for t in present])
    target = str(present[int(rng.choice(len(present), p=weights / weights.sum()))])
    starts = [r for r in rooms if r.room_class != target]
    start_room = starts[int(rng.integers(len(starts)))]
    theta = round(float(rng.uniform(-math.pi, math.pi)), 4)
    cx, cy = start_room.rect.center
    start = Start(start_room.id, (round(cx, 3), round(cy, 3), theta))
    return HouseLayout(name, tuple(rooms), tuple(doors), tuple(objects), start, target)


def _draw_stress(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = corridor_plan(rng, n)
    return _house(
        rng,
        plan,
        frozenset({0}),
        kb,
        name,
        lambda: _door_edges(rng, plan, 0),
        door_widths=(MIN_DOOR_WIDTH,),
        furnisher=furnish_to_the_limits,
    )


def _draw_large(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = two_hallway_plan(rng, n)

    def edges() -> list[tuple[int, int]]:
        # Every room opens onto each hallway it borders; a few rooms onto a neighbour.
        onto_halls = [e for e in plan.edges if e[0] in (0, 1)]
        between = [e for e in plan.edges if e[0] not in (0, 1)]
        return sorted(onto_halls + _few_loops(rng, between))

    return _house(rng, plan, frozenset({0, 1}), kb, name, edges)


def _draw_grid(rng: np.random.Generator, n: int, kb: ConceptSource, name: str) -> HouseLayout:
    plan = lattice_plan(rng, n)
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
