"""A door stays seen now through frames that miss its marker, while it is in view."""

from __future__ import annotations

import math

from perception_stubs import TableKB, obj

from wrra.perception import SituationInference
from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    Outcome,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.situation_inference import DOOR_TRACK_FRAMES
from wrra.relational.logic import Atom

SOFA = obj("sofa1", "Sofa")
START = Pose(0.0, 0.0, 0.0)
# Door d1's marker at (2, 0.5): in front of the robot at the start, a little left.
D1 = (2.0, 0.5)


def seen_from(pose: Pose) -> DoorDetection:
    """d1 as the door camera reports it from ``pose``."""
    dx, dy = D1[0] - pose.x, D1[1] - pose.y
    return DoorDetection("d1", math.atan2(dy, dx) - pose.theta, math.hypot(dx, dy))


def step(frames: list[SensorFrame], at_door: str | None = None) -> BehaviorResult:
    last = frames[-1]
    return BehaviorResult(
        Outcome.SUCCEEDED,
        ticks=10,
        seconds=1.0,
        path_length=0.5,
        objects_seen=(SOFA,),
        percept=Percept((SOFA,), last.doors or (), last.origin, at_door=at_door),
    )


def started() -> SituationInference:
    inference = SituationInference(TableKB(), "Kitchen")
    inference.reset(Percept((SOFA,), (), START), [SensorFrame(START, (SOFA,), ())])
    return inference


def run(inference: SituationInference, poses: list[Pose], seen: list[bool], at_door=None):
    pairs = zip(poses, seen, strict=True)
    frames = [SensorFrame(p, (SOFA,), (seen_from(p),) if s else ()) for p, s in pairs]
    return inference.update(Atom("goToDoor", ("d1",)), step(frames, at_door), frames)


def test_a_final_frame_that_misses_the_door_in_front_keeps_it_seen() -> None:
    inference = started()
    near = Pose(1.0, 0.3, 0.2)
    situation = run(inference, [START, near, near], [True, True, False], at_door="d1")
    assert Atom("seeNonVisitedDoor", ("d1",)) in situation.atoms
    assert Atom("seeDoors") in situation.atoms
    assert Atom("goToDoor", ("d1",)) in inference.valid_behaviors()
    # At the door and seeing it: the place beyond is one behavior away.
    assert any(a.predicate == "seeNextPlace" for a in situation.atoms)


def test_a_door_left_behind_by_a_turn_is_not_seen() -> None:
    inference = started()
    turned = Pose(1.0, 0.3, math.pi)  # facing away from the door
    situation = run(inference, [START, START, turned], [True, True, False])
    assert Atom("seeNoDoors") in situation.atoms
    assert Atom("goToDoor", ("d1",)) not in inference.valid_behaviors()


def test_a_door_further_away_than_when_detected_is_not_seen() -> None:
    inference = started()
    back = Pose(-1.0, 0.0, 0.0)  # straight back: the same axis, a metre further
    situation = run(inference, [START, back], [True, False])
    assert Atom("seeNoDoors") in situation.atoms


def test_the_track_ends_after_its_frames_and_with_the_behavior() -> None:
    inference = started()
    misses = [True] + [False] * DOOR_TRACK_FRAMES
    situation = run(inference, [START] * len(misses), misses)
    assert Atom("seeNoDoors") in situation.atoms
    one_short = [True] + [False] * (DOOR_TRACK_FRAMES - 1)
    situation = run(inference, [START] * len(one_short), one_short)
    assert Atom("seeNonVisitedDoor", ("d1",)) in situation.atoms
    # The next behavior's frames never detect it: what it shows is judged on them.
    situation = run(inference, [START], [False])
    assert Atom("seeNoDoors") in situation.atoms
