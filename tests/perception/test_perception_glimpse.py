"""What was glimpsed beyond a door stays known when the door leaves the view, and the
glimpse policy turns back to such a door."""

from __future__ import annotations

import math

from perception_stubs import TableKB

from wrra.navigation.glimpse_policy import glimpse_policy
from wrra.navigation.paper_policy import PaperPolicy
from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Outcome,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.situation_inference import SituationInference
from wrra.relational.logic import Atom, Situation

ROBOT = Pose(2.0, 2.0, 0.0)
D1 = DoorDetection("d1", bearing=0.0, range=2.0, facing=math.pi, width=0.9, origin=ROBOT)
LIKELY = Atom("targetLikelyBehind", ("d1",))


def _oven_through_d1() -> SituationInference:
    oven = ObjectDetection(
        "oven1", "Oven", math.atan2(0.1, 4.0), math.hypot(4.0, 0.1), origin=ROBOT
    )
    sofa = ObjectDetection(
        "sofa1", "Sofa", math.atan2(1.0, 1.0), math.hypot(1.0, 1.0), origin=ROBOT
    )
    inference = SituationInference(TableKB(), "Kitchen")
    frame = SensorFrame(ROBOT, (oven, sofa), (D1,))
    inference.reset(Percept(frame.objects, frame.doors, ROBOT), [frame])
    return inference


def test_a_door_out_of_view_keeps_what_was_glimpsed_beyond_it():
    inference = _oven_through_d1()
    assert LIKELY in inference.situation.atoms
    # The robot turns away: d1 is out of view, the oven is still behind it.
    away = Pose(2.0, 2.0, math.pi)
    percept = Percept((), (), away)
    step = BehaviorResult(Outcome.SUCCEEDED, 10, 0.5, 0.0, (), percept)
    situation = inference.update(Atom("findDoor"), step, [SensorFrame(away, (), ())])
    assert LIKELY in situation.atoms
    assert Atom("seeNonVisitedDoor", ("d1",)) not in situation.atoms
    assert situation.holds("seeNoDoors")
    assert 0.5 <= inference.atom_probabilities[LIKELY] <= 1.0


ROOM = "inRoom(bedroom) ∧ nonTargetRoom(bedroom) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "


def test_the_glimpse_policy_turns_to_a_door_with_the_target_behind_out_of_view():
    policy = glimpse_policy()
    valid = [Atom.parse(b) for b in ("exploration()", "findDoor()", "goToDoor(d2)")]
    s = Situation.parse(ROOM + "seeNonVisitedDoor(d2) ∧ targetLikelyBehind(d1)")
    probs = policy.probabilities(s, valid)
    assert probs[Atom.parse("findDoor()")] == 1.0
    # In view, it goes to that door; with no glimpse, it is the paper's policy.
    s = Situation.parse(
        ROOM + "seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2) ∧ targetLikelyBehind(d1)"
    )
    valid = [Atom.parse(b) for b in ("findDoor()", "goToDoor(d1)", "goToDoor(d2)")]
    assert policy.probabilities(s, valid)[Atom.parse("goToDoor(d1)")] == 1.0
    plain = Situation.parse(ROOM + "seeNonVisitedDoor(d2)")
    assert policy.probabilities(plain, valid) == PaperPolicy().probabilities(plain, valid)
