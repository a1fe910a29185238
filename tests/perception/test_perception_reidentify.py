"""Recognising a place mapped before, frames folded while a behavior runs, and the
laser's extent of long narrow places.

The house of these tests (metres): room A = [0, 4] x [0, 4], room B = [4, 8] x [0, 4],
room C = [0, 8] x [4, 8]. Door d1 at (4, 2) joins A and B, d2 at (2, 4) joins A and C,
d3 at (6, 4) joins B and C. A marker's face points into the room it is seen from.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from perception_stubs import TableKB, result

from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Outcome,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.place_inference import PlaceInference
from wrra.perception.placement import PlaceExtent
from wrra.perception.pose_estimate import FrameLog, PoseEstimator
from wrra.perception.semantic_map import MapBuilder
from wrra.perception.situation_inference import SituationInference
from wrra.relational.logic import Atom

DOORS = {"d1": (4.0, 2.0), "d2": (2.0, 4.0), "d3": (6.0, 4.0)}
# The direction of each door's face as seen from each of its rooms.
FACES = {
    ("d1", "A"): math.pi,
    ("d1", "B"): 0.0,
    ("d2", "A"): -math.pi / 2,
    ("d2", "C"): math.pi / 2,
    ("d3", "B"): -math.pi / 2,
    ("d3", "C"): math.pi / 2,
}


def door(door_id: str, room: str, pose: Pose) -> DoorDetection:
    x, y = DOORS[door_id]
    bearing = math.atan2(y - pose.y, x - pose.x) - pose.theta
    facing = FACES[(door_id, room)] - pose.theta
    return DoorDetection(door_id, bearing, math.hypot(x - pose.x, y - pose.y), facing, 0.9, pose)


def thing(oid: str, cls: str, x: float, y: float, pose: Pose) -> ObjectDetection:
    bearing = math.atan2(y - pose.y, x - pose.x) - pose.theta
    return ObjectDetection(oid, cls, bearing, math.hypot(x - pose.x, y - pose.y), origin=pose)


def frame(pose: Pose, room: str | None = None, doors=(), objects=()) -> SensorFrame:
    return SensorFrame(pose, tuple(objects), tuple(door(d, room, pose) for d in doors))


def room_a_scan(pose: Pose) -> SensorFrame:
    """A full laser turn in room A (its walls, no gap)."""
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    ranges = []
    for a in angles:
        c, s = math.cos(a), math.sin(a)
        t = min(
            v
            for v in (
                (4 - pose.x) / c if c > 1e-9 else 99,
                -pose.x / c if c < -1e-9 else 99,
                (4 - pose.y) / s if s > 1e-9 else 99,
                -pose.y / s if s < -1e-9 else 99,
            )
            if v > 0
        )
        ranges.append(t)
    return SensorFrame(pose, laser=np.array(ranges), laser_angles=angles, laser_range=8.0)


def _result(last: SensorFrame, at_door: str | None, crossed: str | None) -> BehaviorResult:
    percept = Percept(last.objects or (), last.doors or (), last.origin, at_door=at_door)
    return BehaviorResult(Outcome.SUCCEEDED, 1, 0.05, 1.0, (), percept, crossed_door=crossed)


def cross(inference: SituationInference, door_id: str, frames: list[SensorFrame]):
    """Pass ``door_id``; ``frames`` run from this side of it to the other."""
    step = _result(frames[-1], None, door_id)
    return inference.update(Atom("goToNextPlace", ("px",)), step, frames)


def look(inference: SituationInference, frames: list[SensorFrame], at_door: str | None = None):
    return inference.update(Atom("findDoor"), _result(frames[-1], at_door, None), frames)


def start_in_a(doors_in_a=("d1", "d2")) -> SituationInference:
    """Start in A (a sofa, its walls scanned, the doors ``doors_in_a`` seen)."""
    inference = SituationInference(TableKB(), "Kitchen")
    start = Pose(2.0, 2.0, 0.0)
    first = [
        room_a_scan(start),
        frame(start, "A", doors_in_a, [thing("sofa1", "Sofa", 1.0, 1.0, start)]),
    ]
    inference.reset(Percept(first[-1].objects, first[-1].doors, start), first)
    return inference


def tour_to_c(doors_in_a=("d1", "d2")) -> SituationInference:
    """Start in A, pass d1 into B (a bed there) and d3 into C."""
    inference = start_in_a(doors_in_a)
    cross(inference, "d1", [frame(Pose(3.4, 2.0, 0.0), "A", ["d1"]), frame(Pose(5.0, 2.0, 0.0))])
    in_b = Pose(6.0, 3.0, math.pi / 2)
    look(inference, [frame(in_b, "B", ["d3"], [thing("bed1", "Bed", 7.0, 1.0, in_b)])])
    in_c = Pose(6.0, 5.0, 0.0)
    to_c = [frame(Pose(6.0, 3.4, math.pi / 2), "B", ["d3"]), frame(in_c)]
    cross(inference, "d3", to_c)
    look(inference, [frame(in_c, None, (), [thing("chair1", "Armchair", 7.0, 7.0, in_c)])])
    assert inference.current_place == "p3"
    return inference


def test_a_door_seen_from_both_sides_leads_back_to_the_place_mapped_first():
    inference = tour_to_c()
    at_d2 = Pose(2.0, 4.7, -math.pi / 2)
    situation = look(inference, [frame(at_d2, "C", ["d2"])], at_door="d2")
    # d2 was seen from A with the opposite face: the place beyond it is p1, not new.
    assert Atom("seeNextPlace", ("p1",)) in situation.atoms
    cross(inference, "d2", [frame(at_d2, "C", ["d2"]), frame(Pose(2.0, 3.0, -math.pi / 2))])
    assert inference.current_place == "p1"
    assert inference.objects() == (("sofa1", "Sofa"),)
    assert Atom("inRoom", ("livingroom",)) in inference.situation.atoms
    assert [p for p in inference.places()] == ["p1", "p2", "p3"]


def test_a_room_entered_by_a_door_never_seen_from_it_is_recognised_by_another_door():
    inference = tour_to_c(doors_in_a=("d1",))
    at_d2 = Pose(2.0, 4.7, -math.pi / 2)
    cross(inference, "d2", [frame(at_d2, "C", ["d2"]), frame(Pose(2.0, 3.0, -math.pi / 2))])
    assert inference.current_place == "p4"  # d2 was never seen from A
    in_a = Pose(2.5, 2.5, 0.0)
    situation = look(inference, [frame(in_a, "A", ["d1"])])
    # d1's face, as p1 saw it: this is p1.
    assert inference.current_place == "p1"
    assert "p4" not in inference.places()
    assert Atom("seeVisitedDoor", ("d1",)) in situation.atoms
    assert Atom("inRoom", ("livingroom",)) in situation.atoms
    snap = inference.semantic_map
    assert {(c.a, c.b, c.door) for c in snap.connections} >= {
        ("p1", "p2", "d1"),
        ("p1", "p3", "d2"),
    }
    assert snap.door("d2").places == ("p1", "p3")


def test_an_object_seen_again_inside_the_mapped_extent_recognises_the_place():
    inference = tour_to_c(doors_in_a=("d1",))
    at_d2 = Pose(2.0, 4.7, -math.pi / 2)
    cross(inference, "d2", [frame(at_d2, "C", ["d2"]), frame(Pose(2.0, 3.0, -math.pi / 2))])
    in_a = Pose(2.0, 2.5, -math.pi / 2)
    look(inference, [frame(in_a, None, (), [thing("sofa1", "Sofa", 1.0, 1.0, in_a)])])
    assert inference.current_place == "p1"
    assert inference.objects() == (("sofa1", "Sofa"),)


def test_an_object_seen_again_from_outside_the_mapped_extent_does_not_merge():
    inference = tour_to_c(doors_in_a=("d1",))
    # In C, far from A's extent, the sofa is seen again (say, misplaced there).
    in_c = Pose(2.0, 6.5, -math.pi / 2)
    look(inference, [frame(in_c, None, (), [thing("sofa1", "Sofa", 1.0, 5.0, in_c)])])
    assert inference.current_place == "p3"
    assert set(inference.places()) == {"p1", "p2", "p3"}


def test_merging_places_moves_objects_doors_and_links_and_never_reuses_an_id():
    m = MapBuilder(PlaceInference(TableKB()))
    p1, p2, p3 = m.new_place(), m.new_place(), m.new_place()
    m.enter(p1)
    m.enter(p3)
    m.add_object(p1, ObjectDetection("sofa1", "Sofa", 0.0, 1.0))
    m.add_object(p3, ObjectDetection("chair1", "Armchair", 0.0, 1.0))
    m.see_door(p3, "d4")
    m.link("d1", p1, p2)
    p4 = m.new_place()
    m.link("d4", p3, p4)
    m.merge(p1, p3)
    assert m.places == ("p1", "p2", "p4")
    assert m.resolve("p3") == "p1"
    assert m.objects("p1") == (("sofa1", "Sofa"), ("chair1", "Armchair"))
    assert m.place_of("chair1") == "p1"
    assert m.beyond("d4", "p1") == "p4" and m.beyond("d4", "p4") == "p1"
    assert "d4" in m.known_doors("p1")
    assert m.is_visited("p1")
    assert m.new_place() == "p5"
    assert m.belief("p1").room == "LivingRoom"


def test_merging_two_places_reached_by_one_door_merges_their_far_sides_too():
    m = MapBuilder(PlaceInference(TableKB()))
    a, b, c, d = (m.new_place() for _ in range(4))
    m.link("d1", a, b)
    m.link("d1", c, d)  # the same door from a place not yet known to be a
    m.merge(a, c)
    assert m.places == ("p1", "p2")
    assert m.resolve(d) == "p2"
    assert m.beyond("d1", "p1") == "p2"
    assert len(m.snapshot("p1").connections) == 1


# -- frames folded while the behavior runs ------------------------------------------


def _drifting_frames(n: int = 40) -> list[SensorFrame]:
    """The robot turns on the spot at (0, 0) while the odometer over-counts the turn;
    door d1 at (3, 0) is in view at every tenth frame."""
    frames = []
    for k in range(n):
        true = 2 * math.pi * k / n
        odo = Pose(0.0, 0.0, true * 1.05)
        doors = ()
        if k % 10 == 0:
            bearing = math.atan2(0.0, 3.0) - true
            doors = (DoorDetection("d1", bearing, 3.0, math.pi - true, 0.9, odo),)
        frames.append(SensorFrame(odo, (), doors))
    return frames


def test_a_frame_log_corrects_the_estimate_as_each_frame_comes_in():
    est = PoseEstimator(odometer_turn_noise_rad=0.05, bearing_noise_rad=0.005)
    est.reset(Pose(0.0, 0.0, 0.0))
    log = FrameLog(est)
    frames = _drifting_frames()

    def error(k: int) -> float:
        return abs(math.remainder(est.pose.theta - 2 * math.pi * k / 40, 2 * math.pi))

    for k, f in enumerate(frames):
        log.append(f)
        if k == 29:
            assert error(k) > 0.05  # the odometer's over-count, uncorrected so far
        if k == 30:
            assert error(k) < 0.01  # d1 seen again: corrected at once, mid-behavior
    assert list(log) == frames
    assert est.observe_frame(frames[30]) == est.observe_frame(frames[30])  # folded once


@settings(max_examples=25, deadline=None)
@given(n=st.integers(12, 60), tracked=st.integers(0, 60))
def test_perception_reads_the_same_poses_whether_frames_were_folded_live_or_not(n, tracked):
    def run(live: int) -> tuple:
        est = PoseEstimator(odometer_turn_noise_rad=0.05, bearing_noise_rad=0.005)
        inference = SituationInference(TableKB(), "Kitchen", pose_estimator=est)
        start = Pose(0.0, 0.0, 0.0)
        first = [SensorFrame(start, (), (DoorDetection("d1", 0.0, 3.0, math.pi, 0.9, start),))]
        inference.reset(Percept((), first[0].doors, start), first)
        frames = _drifting_frames(n)
        sofa = ObjectDetection("sofa1", "Sofa", 0.3, 1.0, origin=frames[-1].origin)
        frames[-1] = SensorFrame(frames[-1].origin, (sofa,), frames[-1].doors)
        log = FrameLog(est)
        for f in frames[: min(live, n)]:
            log.append(f)
        inference.update(Atom("exploration"), result(), frames)
        return est.pose, inference.situation, inference.map_builder.objects("p1")

    assert run(tracked) == run(0)


# -- the laser's extent of long, narrow places ------------------------------------


def test_place_extent_of_a_long_corridor_reaches_its_short_end_walls():
    # A corridor [0, 1] x [0, 10] scanned from near one end: its side walls take
    # almost every beam, its far end wall a handful.
    pose = Pose(0.5, 8.5, -math.pi / 2)
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    pts = []
    for a in angles:
        c, s = math.cos(pose.theta + a), math.sin(pose.theta + a)
        t = min(
            v
            for v in (
                (1 - pose.x) / c if c > 1e-9 else 99,
                -pose.x / c if c < -1e-9 else 99,
                (10 - pose.y) / s if s > 1e-9 else 99,
                -pose.y / s if s < -1e-9 else 99,
            )
            if v > 0
        )
        if t < 12.0:
            pts.append((pose.x + t * c, pose.y + t * s))
    ext = PlaceExtent()
    ext.add_points(np.array(pts), (pose.x, pose.y))
    x0, y0, x1, y1 = ext.box
    assert (x0, x1) == pytest.approx((0.0, 1.0), abs=1e-6)
    assert y0 < 0.5  # its far end, though few beams reach it
    assert ext.contains((0.5, 0.3))  # an object at the far end is in the corridor
    assert not ext.contains((2.0, 5.0))


def test_an_object_seen_through_two_doors_is_not_given_to_the_room_between():
    inference = start_in_a(("d1",))
    cross(inference, "d1", [frame(Pose(3.4, 2.0, 0.0), "A", ["d1"]), frame(Pose(5.0, 2.0, 0.0))])
    # From B, looking back through d1 and across A: an object at x = -2 lies beyond
    # A's far wall, which the laser measured.
    at_d1 = Pose(4.6, 2.0, math.pi)
    oven = thing("oven1", "Oven", -2.0, 2.1, at_d1)
    look(inference, [frame(at_d1, "B", ["d1"], [oven])])
    assert inference.current_place == "p2"
    assert inference.map_builder.place_of("oven1") is None
    assert "oven1" in inference.unplaced_objects


def test_doors_seen_while_crossing_the_door_line_do_not_merge_the_two_places():
    inference = start_in_a(("d1", "d2"))
    # The estimate passes d1's wall line a little before the robot does: in that
    # frame the robot, still in A, reads d2's marker with A's face.
    frames = [
        frame(Pose(3.4, 2.0, 0.0), "A", ["d1"]),
        frame(Pose(4.2, 2.0, 0.0), "A", ["d2"]),
        frame(Pose(5.0, 2.0, 0.0)),
    ]
    cross(inference, "d1", frames)
    assert inference.current_place == "p2"
    assert set(inference.places()) == {"p1", "p2"}


@settings(max_examples=200, deadline=None)
@given(
    points=st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=1, max_size=60),
    origins=st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=1),
)
def test_place_extent_of_any_scan_is_a_box_holding_its_origins(points, origins):
    pts = np.array(points, dtype=float)
    org = np.array([origins[k % len(origins)] for k in range(len(pts))], dtype=float)
    ext = PlaceExtent()
    ext._origins.append(org)  # each point seen from its own origin
    ext._points.append(pts)
    ext._dirty = True
    x0, y0, x1, y1 = ext.box
    assert x0 <= x1 and y0 <= y1
    assert (org[:, 0] >= x0 - 1e-9).all() and (org[:, 0] <= x1 + 1e-9).all()
    assert (org[:, 1] >= y0 - 1e-9).all() and (org[:, 1] <= y1 + 1e-9).all()


def test_place_extent_of_scattered_points_far_from_the_robot():
    # No wall anywhere, and nothing near the robot on the far side: the side
    # ends at its points' contiguous run, wherever that starts.
    xs = 3.0 + 0.1 * np.arange(10)
    pts = np.stack([xs, np.linspace(-9.0, 9.0, 10)], axis=1)
    ext = PlaceExtent()
    ext.add_points(pts, (0.0, 0.0))
    x0, _, x1, _ = ext.box
    assert x0 == 0.0 and x1 == pytest.approx(3.9)
