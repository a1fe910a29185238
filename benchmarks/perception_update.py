"""How cheap is ``SituationInference.update`` (the env calls it after every behavior)?

Runs a long hand-made episode (the robot walks back and forth through a chain of
rooms, seeing objects and doors) and reports, per call, the time of ``update`` as a
ratio against references measured in the same run:

* ``Situation.parse`` of the situation's text: the cost of merely reading the
  resulting situation, a floor for producing it;
* the exports (``semantic_map`` snapshot, ``to_networkx``, ``to_turtle``), which
  are kept off the hot path.

Usage: ``python benchmarks/perception_update.py [--steps N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import timeit
from collections.abc import Callable, Sequence

from wrra.perception import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Outcome,
    Percept,
    Pose,
    SituationInference,
)
from wrra.relational.logic import Atom, Situation

ROOMS = ("Bathroom", "Bedroom", "Hallway", "Kitchen", "LivingRoom")
CLASSES = ("Sofa", "Bed", "Sink", "Toilet", "Chair", "Table", "Lamp", "Shelf")


class StandInKB:
    """A deterministic stand-in: a fixed P(room | class) table and the product rule."""

    rooms = ROOMS

    def room_posterior(self, objects: Sequence[str], prior: str = "uniform") -> dict[str, float]:
        scores = dict.fromkeys(ROOMS, 1.0)
        for cls in objects:
            k = CLASSES.index(cls)
            for i, room in enumerate(ROOMS):
                scores[room] *= 0.6 if i == k % len(ROOMS) else 0.1
        total = sum(scores.values())
        return {r: s / total for r, s in scores.items()}


POSE = Pose(0.0, 0.0, 0.0)


def episode(n_rooms: int, steps: int) -> tuple[Percept, list[tuple[Atom, BehaviorResult]]]:
    """A walk along rooms 0..n-1 joined by doors d1..d(n-1), back and forth."""

    def objects_of(room: int) -> tuple[ObjectDetection, ...]:
        return tuple(
            ObjectDetection(f"o{room}_{k}", CLASSES[(room + k) % len(CLASSES)], 0.0, 1.0)
            for k in range(3)
        )

    def doors_of(room: int) -> tuple[DoorDetection, ...]:
        ids = [f"d{room}"] if room > 0 else []
        ids += [f"d{room + 1}"] if room < n_rooms - 1 else []
        return tuple(DoorDetection(d, 0.0, 2.0) for d in ids)

    room, direction = 0, 1
    start = Percept(objects_of(0)[:1], (), POSE)
    steps_out: list[tuple[Atom, BehaviorResult]] = []
    for i in range(steps):
        phase = i % 3
        if phase == 0:  # explore, see objects and doors
            behavior = Atom("exploration")
            percept = Percept(objects_of(room), doors_of(room), POSE)
            res = BehaviorResult(Outcome.SUCCEEDED, 50, 1.0, 1.0, objects_of(room), percept)
        elif phase == 1:  # go to the next door
            if not 0 <= room + direction < n_rooms:
                direction = -direction
            door = f"d{room + 1}" if direction > 0 else f"d{room}"
            behavior = Atom("goToDoor", (door,))
            percept = Percept(objects_of(room)[:1], doors_of(room), POSE, at_door=door)
            res = BehaviorResult(Outcome.SUCCEEDED, 80, 1.5, 2.0, (), percept)
        else:  # pass it
            door = f"d{room + 1}" if direction > 0 else f"d{room}"
            room += direction
            behavior = Atom("goToNextPlace", ("p0",))  # the argument is not used here
            percept = Percept(objects_of(room)[:2], doors_of(room), POSE)
            res = BehaviorResult(
                Outcome.SUCCEEDED, 60, 1.2, 1.5, objects_of(room)[:2], percept, crossed_door=door
            )
        steps_out.append((behavior, res))
    return start, steps_out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="behaviors per episode")
    parser.add_argument("--rooms", type=int, default=6, help="rooms in the chain")
    parser.add_argument("--repeat", type=int, default=5, help="timing repetitions (best kept)")
    args = parser.parse_args()

    start, steps = episode(args.rooms, args.steps)
    inference = SituationInference(StandInKB(), "Kitchen")

    def run_episode() -> list[Situation]:
        out = [inference.reset(start)]
        out.extend(inference.update(b, r) for b, r in steps)
        return out

    situations = run_episode()  # also warms the posterior memo
    texts = [str(s) for s in situations]
    n = len(situations)

    def best(fn: Callable[[], object], number: int = 1) -> float:
        return min(timeit.repeat(fn, number=number, repeat=args.repeat)) / number

    per_update = best(run_episode) / n
    per_parse = best(lambda: [Situation.parse(t) for t in texts]) / n
    snap = best(lambda: inference.map_builder.snapshot(inference.current_place), 10)
    nx_time = best(lambda: inference.semantic_map.to_networkx(), 10)
    ttl_time = best(lambda: inference.semantic_map.to_turtle(), 3)
    m = inference.semantic_map

    print(
        f"episode: {n} calls, {len(m.places)} places, {len(m.doors)} doors, "
        f"{len(m.objects)} objects"
    )
    print(f"{'operation':<34}{'µs per call':>14}{'× update':>12}")
    rows = [
        ("update (reset + updates)", per_update),
        ("Situation.parse of its text", per_parse),
        ("semantic_map snapshot", snap),
        ("snapshot.to_networkx()", nx_time),
        ("snapshot.to_turtle()", ttl_time),
    ]
    for name, t in rows:
        print(f"{name:<34}{t * 1e6:>14.1f}{t / per_update:>12.2f}")


if __name__ == "__main__":
    main()
