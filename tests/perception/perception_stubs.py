"""Hand-made knowledge base and sensor records for the perception tests."""

from __future__ import annotations

from collections.abc import Sequence

from wrra.errors import UnknownConceptError
from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Outcome,
    Percept,
    Pose,
)

# P(room | object) for a few classes: rows are object classes, columns rooms.
TABLE: dict[str, dict[str, float]] = {
    "Sofa": {"Bedroom": 0.2, "Kitchen": 0.1, "LivingRoom": 0.7},
    "Armchair": {"Bedroom": 0.3, "Kitchen": 0.1, "LivingRoom": 0.6},
    "Oven": {"Bedroom": 0.1, "Kitchen": 0.8, "LivingRoom": 0.1},
    "Freezer": {"Bedroom": 0.1, "Kitchen": 0.7, "LivingRoom": 0.2},
    "Bed": {"Bedroom": 0.8, "Kitchen": 0.05, "LivingRoom": 0.15},
}


class TableKB:
    """A stand-in knowledge base: the product rule over :data:`TABLE`, normalized.

    It records every ``room_posterior`` call so tests can see when perception asks.
    """

    rooms = ("Bedroom", "Kitchen", "LivingRoom")

    def __init__(self) -> None:
        self.calls: list[tuple[str, ...]] = []

    def room_posterior(self, objects: Sequence[str], prior: str = "uniform") -> dict[str, float]:
        assert prior == "uniform"
        self.calls.append(tuple(objects))
        scores = dict.fromkeys(self.rooms, 1.0)
        for cls in objects:
            if cls not in TABLE:
                raise UnknownConceptError(f"unknown object class {cls!r}")
            for room in self.rooms:
                scores[room] *= TABLE[cls][room]
        total = sum(scores.values())
        return {room: s / total for room, s in scores.items()}


POSE = Pose(0.0, 0.0, 0.0)


def obj(object_id: str, object_class: str) -> ObjectDetection:
    return ObjectDetection(object_id, object_class, bearing=0.0, range=1.5)


def percept(
    objects: Sequence[ObjectDetection] = (),
    doors: Sequence[str] = (),
    at_door: str | None = None,
) -> Percept:
    return Percept(
        tuple(objects),
        tuple(DoorDetection(d, bearing=0.0, range=2.0) for d in doors),
        POSE,
        at_door=at_door,
    )


def result(
    seen: Sequence[ObjectDetection] = (),
    doors: Sequence[str] = (),
    at_door: str | None = None,
    crossed: str | None = None,
    before: Sequence[ObjectDetection] = (),
    final_objects: Sequence[ObjectDetection] = (),
    outcome: Outcome = Outcome.SUCCEEDED,
    doors_during: Sequence[str] = (),
) -> BehaviorResult:
    return BehaviorResult(
        outcome,
        ticks=10,
        seconds=1.0,
        path_length=0.5,
        objects_seen=tuple(seen),
        percept=percept(final_objects, doors, at_door),
        crossed_door=crossed,
        objects_seen_before_crossing=tuple(before),
        doors_seen=tuple(sorted(doors_during)),
    )
