"""Write random houses made by recursive subdivision, a shape our generator does not draw.

    python benchmarks/subdivided_houses.py --houses 200 --out houses/subdivided
    wrra bench solvability --layout houses/subdivided/*.json --episodes 2

The generator families (:mod:`wrra.envs.generator`) place rooms along hallways and in
grids. These houses come from elsewhere, so that "every house that validates is
solved" is tried on layouts nobody tuned the behaviors for: a rectangle of 6–22 m by
5–16 m is split recursively into rooms (some only 1 m wide), every pair of rooms that
share enough wall may get a door (a spanning tree of doors, and a quarter of the other
pairs) of a random width from 0.6 m to 1.2 m at a random place along the wall; room
classes are random, each room gets up to five objects of classes typical of it
(against a wall or anywhere, at any angle), and the robot starts anywhere in a random
room. A draw that fails validation is written nowhere: the script prints its faults,
which name the blocking place (furniture that leaves no passage between two doors is
the common one). A house's draw depends only on its seed.
"""

from __future__ import annotations

import argparse
import math
import random
from pathlib import Path

from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.layout_json import save_layout
from wrra.envs.layout_validation import validate_layout
from wrra.errors import LayoutError
from wrra.kb import OmicsKB
from wrra.perception.place_inference import most_likely_room

Box = tuple[float, float, float, float]

#: Doors are drawn between these widths (the narrowest the robot passes, and wide).
DOOR_WIDTHS = (0.6, 1.2)
#: Wall kept each side of a door gap, with a little slack over the validator's 0.15 m.
DOOR_MARGIN = 0.16


def _split(box: Box, rng: random.Random, rooms: list[Box], depth: int = 0) -> None:
    """Split ``box`` across its longer side until its parts are rooms."""
    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    longest = max(w, h)
    if longest < 3.0 or (longest < 7.0 and rng.random() < 0.3 + 0.1 * depth):
        rooms.append(box)
        return
    across_y = h > w if abs(h - w) > 1.0 else rng.random() < 0.5
    length = h if across_y else w
    smallest = 1.0 if rng.random() < 0.2 else 2.0  # now and then a 1 m corridor
    if length < 2 * smallest:
        rooms.append(box)
        return
    cut = round(rng.uniform(smallest, length - smallest), 1)
    if across_y:
        parts = ((x0, y0, x1, y0 + cut), (x0, y0 + cut, x1, y1))
    else:
        parts = ((x0, y0, x0 + cut, y1), (x0 + cut, y0, x1, y1))
    for part in parts:
        _split(part, rng, rooms, depth + 1)


def _shared_wall(a: Box, b: Box) -> tuple[str, float, float, float] | None:
    """The wall ``a`` and ``b`` share: its axis (``"x"``: at x = c), c, and its span."""
    for c_a, c_b, axis in (
        (a[2], b[0], "x"),
        (a[0], b[2], "x"),
        (a[3], b[1], "y"),
        (a[1], b[3], "y"),
    ):
        if abs(c_a - c_b) > 1e-9:
            continue
        lo, hi = (
            (max(a[1], b[1]), min(a[3], b[3]))
            if axis == "x"
            else (max(a[0], b[0]), min(a[2], b[2]))
        )
        if hi > lo:
            return axis, c_a, lo, hi
    return None


def _doors(boxes: list[Box], ids: list[str], rng: random.Random) -> list[Door] | None:
    """A spanning tree of doors and a quarter of the other walls; ``None`` if the rooms
    cannot all be joined."""
    walls = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            wall = _shared_wall(boxes[i], boxes[j])
            if wall and wall[3] - wall[2] >= DOOR_WIDTHS[0] + 2 * DOOR_MARGIN:
                walls.append((i, j, wall))
    rng.shuffle(walls)
    parent = list(range(len(boxes)))

    def root(k: int) -> int:
        while parent[k] != k:
            k = parent[k]
        return k

    chosen = []
    for i, j, wall in walls:
        a, b = root(i), root(j)
        if a != b:
            parent[a] = b
            chosen.append((i, j, wall))
        elif rng.random() < 0.25:
            chosen.append((i, j, wall))
    if len({root(k) for k in range(len(boxes))}) > 1:
        return None
    doors = []
    for k, (i, j, (axis, c, lo, hi)) in enumerate(chosen):
        width = round(
            rng.uniform(DOOR_WIDTHS[0], min(DOOR_WIDTHS[1], hi - lo - 2 * DOOR_MARGIN)), 2
        )
        half = width / 2 + DOOR_MARGIN
        along = round(rng.uniform(lo + half, hi - half), 2)
        doors.append(
            Door(f"d{k}", (ids[i], ids[j]), (c, along) if axis == "x" else (along, c), width)
        )
    return doors


def _object(rng: random.Random, oid: str, cls: str, room: str, box: Box) -> HouseObject:
    """An object of ``cls`` against one of ``box``'s walls or anywhere in it."""
    x0, y0, x1, y1 = box
    w, d = round(rng.uniform(0.3, 1.8), 2), round(rng.uniform(0.3, 1.0), 2)
    if rng.random() < 0.6:  # against a wall, its depth across it
        side = rng.randrange(4)
        inset = 0.06 + d / 2
        x, y = rng.uniform(x0 + 0.1, x1 - 0.1), rng.uniform(y0 + 0.1, y1 - 0.1)
        x, y, angle = (
            (x, y0 + inset, 0.0),
            (x, y1 - inset, 0.0),
            (x0 + inset, y, math.pi / 2),
            (x1 - inset, y, math.pi / 2),
        )[side]
    else:
        x, y = rng.uniform(x0 + 0.3, x1 - 0.3), rng.uniform(y0 + 0.3, y1 - 0.3)
        angle = rng.choice([0.0, math.pi / 2, rng.uniform(-math.pi, math.pi)])
    return HouseObject(oid, cls, room, (round(x, 2), round(y, 2), round(angle, 3)), (w, d))


def subdivided_house(seed: int, kb: OmicsKB) -> HouseLayout:
    """House ``seed``, validated.

    Raises:
        LayoutError: the draw does not validate (its faults name where), or it has
            fewer than two rooms, rooms that cannot all be joined, or one room class.
    """
    rng = random.Random(seed)
    name = f"subdivided{seed}"
    boxes: list[Box] = []
    _split((0.0, 0.0, round(rng.uniform(6, 22), 1), round(rng.uniform(5, 16), 1)), rng, boxes)
    ids = [f"r{i}" for i in range(len(boxes))]
    doors = _doors(boxes, ids, rng) if len(boxes) > 1 else None
    if doors is None:
        raise LayoutError(f"{name}: its {len(boxes)} rooms cannot all be joined by doors")
    room_classes = sorted(kb.rooms)
    typical: dict[str, list[str]] = {}
    for cls in sorted(kb.objects):
        typical.setdefault(most_likely_room(kb.room_posterior([cls])), []).append(cls)
    classes = [rng.choice(room_classes) for _ in boxes]
    start = rng.randrange(len(boxes))
    others = sorted({c for c in classes if c != classes[start]})
    if not others:
        raise LayoutError(f"{name}: every room is a {classes[start]}")
    target = rng.choice(others)
    rooms = tuple(Room(ids[i], classes[i], Rect(*boxes[i])) for i in range(len(boxes)))

    def layout(objects: list[HouseObject], pose: tuple[float, float, float]) -> HouseLayout:
        return HouseLayout(
            name, rooms, tuple(doors), tuple(objects), Start(ids[start], pose), target
        )

    objects: list[HouseObject] = []
    for i, box in enumerate(boxes):
        pool = typical.get(classes[i]) or sorted(kb.objects)
        for k in range(rng.randint(1, 5)):
            for _ in range(30):  # an object that overlaps or blocks is drawn again
                candidate = _object(rng, f"o{i}_{k}", rng.choice(pool), ids[i], box)
                try:
                    validate_layout(layout([*objects, candidate], (0.0, 0.0, 0.0)))
                except LayoutError as exc:
                    if any(f.startswith(f"objects[{len(objects)}]") for f in exc.faults):
                        continue
                objects.append(candidate)
                break
    x0, y0, x1, y1 = boxes[start]
    for _ in range(200):
        pose = (
            round(rng.uniform(x0 + 0.35, x1 - 0.35), 2),
            round(rng.uniform(y0 + 0.35, y1 - 0.35), 2),
            round(rng.uniform(-3, 3), 2),
        )
        try:
            return validate_layout(layout(objects, pose))
        except LayoutError as exc:
            if not all(f.startswith("start.pose") for f in exc.faults):
                raise
    raise LayoutError(f"{name}: no free start pose in room {ids[start]!r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--houses", type=int, default=200, help="seeds to draw (200)")
    parser.add_argument("--start", type=int, default=0, help="the first seed (0)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the layout files")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    kb = OmicsKB.load()
    written = 0
    for seed in range(args.start, args.start + args.houses):
        try:
            house = subdivided_house(seed, kb)
        except LayoutError as exc:
            print(f"seed {seed}: not written: {'; '.join(exc.faults)}")
            continue
        save_layout(house, args.out / f"{house.name}.json")
        written += 1
        sizes = f"{len(house.rooms)} rooms, {len(house.doors)} doors, {len(house.objects)} objects"
        print(f"seed {seed}: {sizes}")
    print(f"{written} of {args.houses} houses written to {args.out}")


if __name__ == "__main__":
    main()
