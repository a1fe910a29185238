"""A door stays seen now through frames that miss its marker, while it is in view; a
door seen from inside another door's gap is given to no place."""

from __future__ import annotations

import math

import pytest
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
from wrra.perception.pose_estimate import PoseEstimator
from wrra.perception.situation_inference import DOOR_TRACK_FRAMES, GAP_ZONE_M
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


# Door d1, 0.6 m wide, in the wall x = 2 ahead of the start; its marker faces back
# into the robot's room (-x).
GAP_D1 = (2.0, 0.0)


def d1_gap_from(pose: Pose) -> DoorDetection:
    dx, dy = GAP_D1[0] - pose.x, GAP_D1[1] - pose.y
    facing = math.pi - pose.theta
    return DoorDetection("d1", math.atan2(dy, dx) - pose.theta, math.hypot(dx, dy), facing, 0.6)


def d9_from(pose: Pose) -> DoorDetection:
    """A door of the room beyond d1, at (3, 1.5)."""
    dx, dy = 3.0 - pose.x, 1.5 - pose.y
    return DoorDetection("d9", math.atan2(dy, dx) - pose.theta, math.hypot(dx, dy), None, 0.8)


def doors_known_after_seeing_d9_from(
    x: float, y: float, crossed: str | None = None, noise: float = 0.0
):
    """The current place's doors after a pass that ends at ``(x, y)``, where the
    door camera shows d1 and d9 (``crossed``: the crossing the pass reports)."""
    estimator = PoseEstimator(odometer_noise_m=noise, range_noise_m=noise)
    inference = SituationInference(TableKB(), "Kitchen", pose_estimator=estimator)
    frame = SensorFrame(START, (SOFA,), (d1_gap_from(START),))
    inference.reset(Percept((SOFA,), frame.doors, START), [frame])
    pose = Pose(x, y, 0.0)
    frames = [SensorFrame(pose, (SOFA,), (d1_gap_from(pose), d9_from(pose)))]
    result = BehaviorResult(
        Outcome.TIMED_OUT,
        ticks=300,
        seconds=1.0,
        path_length=x,
        failure="timeout",
        objects_seen=(SOFA,),
        percept=Percept((SOFA,), frames[-1].doors, pose),
        crossed_door=crossed,
    )
    inference.update(Atom("goToNextPlace", ("p2",)), result, frames)
    return inference.known_doors()


@pytest.mark.parametrize(
    ("x", "y"), [(2.0 + 0.5 * GAP_ZONE_M, 0.0), (2.0 + 0.9 * GAP_ZONE_M, 0.25)]
)
def test_a_door_seen_across_the_line_of_a_door_not_crossed_is_not_this_places(x, y):
    # The cameras show the doors of the room the robot's centre is in: with the
    # estimate past d1's wall line, in its gap, and no crossing counted (the pass
    # backed out), that may be the room beyond. d9 is not taken for this room's,
    # while d1, whose gap it is, still is.
    assert doors_known_after_seeing_d9_from(x, y) == {"d1"}


@pytest.mark.parametrize(
    ("x", "y"), [(1.0, 0.0), (1.9, 0.0), (2.0 + 1.1 * GAP_ZONE_M, 0.0), (2.1, 0.6)]
)
def test_a_door_seen_on_this_side_or_outside_the_gap_is_this_places(x, y):
    assert doors_known_after_seeing_d9_from(x, y) == {"d1", "d9"}


def test_a_door_seen_past_the_line_of_the_door_crossed_is_the_next_places():
    assert "d9" in doors_known_after_seeing_d9_from(2.1, 0.0, crossed="d1")


def test_a_door_seen_near_the_line_of_a_door_not_crossed_is_this_places_only_when_sure():
    # Odometry and markers noisy by 5 cm: an estimate 5 cm short of d1's line may be
    # past it. One a metre short is not.
    assert doors_known_after_seeing_d9_from(1.95, 0.0, noise=0.05) == {"d1"}
    assert doors_known_after_seeing_d9_from(1.0, 0.0, noise=0.05) == {"d1", "d9"}
