"""Placing detections: through a door into the place beyond, inside the laser's extent,
the pose estimate and its correction at door markers, thresholded beliefs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from perception_stubs import TableKB, result

from wrra.perception.detections import (
    DoorDetection,
    ObjectDetection,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.place_inference import most_likely_room
from wrra.perception.placement import PlaceExtent, crosses_door
from wrra.perception.pose_estimate import DoorLandmark, PoseEstimator
from wrra.perception.situation_inference import BELIEF_THRESHOLD, SituationInference
from wrra.relational.logic import Atom

# Room a = [0, 4] x [0, 4]; door d1 in the wall x = 4 at y = 2, 0.9 m wide; the robot
# at (2, 2) facing +x.
ROBOT = Pose(2.0, 2.0, 0.0)
D1 = DoorDetection("d1", bearing=0.0, range=2.0, facing=math.pi, width=0.9, origin=ROBOT)


def seen_at(oid: str, cls: str, x: float, y: float, pose: Pose = ROBOT) -> ObjectDetection:
    dx, dy = x - pose.x, y - pose.y
    return ObjectDetection(
        oid, cls, math.atan2(dy, dx) - pose.theta, math.hypot(dx, dy), origin=pose
    )


def scan_of_room(pose: Pose = ROBOT) -> SensorFrame:
    """A laser scan of room a's walls (the beams through the door gap read farther)."""
    angles = np.linspace(-math.pi / 2, math.pi / 2, 45)
    ranges = []
    for a in angles:
        c, s = math.cos(a), math.sin(a)
        t = min(
            t
            for t in (
                (4 - pose.x) / c if c > 1e-9 else 99,
                (4 - pose.y) / s if s > 1e-9 else 99,
                -pose.y / s if s < -1e-9 else 99,
            )
            if t > 0
        )
        hit_y = pose.y + t * s
        if c > 1e-9 and abs(hit_y - 2.0) < 0.45 and abs(t * c - (4 - pose.x)) < 1e-6:
            t = 5.0  # through the gap: nothing within range
        ranges.append(min(t, 5.0))
    return SensorFrame(pose, laser=np.array(ranges), laser_angles=angles, laser_range=5.0)


def start(frames: list[SensorFrame], target: str = "Kitchen") -> SituationInference:
    inference = SituationInference(TableKB(), target)
    last = frames[-1]
    percept = Percept(last.objects or (), last.doors or (), ROBOT)
    inference.reset(percept, frames)
    return inference


def test_an_object_seen_through_a_door_lands_in_the_place_beyond():
    oven = seen_at("oven1", "Oven", 6.0, 2.1)
    sofa = seen_at("sofa1", "Sofa", 3.0, 3.0)
    inference = start([scan_of_room(), SensorFrame(ROBOT, (oven, sofa), (D1,))])
    assert inference.objects() == (("sofa1", "Sofa"),)
    beyond = inference.map_builder.beyond("d1", "p1")
    assert beyond == "p2"
    assert inference.objects("p2") == (("oven1", "Oven"),)
    places = inference.places()
    assert places["p2"]["room"] == "Kitchen" and not places["p2"]["visited"]
    # The glimpse says what is behind d1, not where the robot is.
    situation = inference.situation
    assert Atom("targetLikelyBehind", ("d1",)) in situation.atoms
    assert Atom("inRoom", ("livingroom",)) in situation.atoms
    p = inference.atom_probabilities[Atom("targetLikelyBehind", ("d1",))]
    assert p == pytest.approx(places["p2"]["posterior"]["Kitchen"])


def test_a_bed_behind_the_door_makes_the_target_unlikely_there():
    bed = seen_at("bed1", "Bed", 6.0, 2.0)
    sofa = seen_at("sofa1", "Sofa", 3.0, 3.0)
    inference = start([SensorFrame(ROBOT, (bed, sofa), (D1,))])
    assert Atom("targetUnlikelyBehind", ("d1",)) in inference.situation.atoms
    assert Atom("targetLikelyBehind", ("d1",)) not in inference.situation.atoms


def test_an_object_beside_the_door_inside_the_room_stays_here():
    # Close to the door's wall line but on the robot's side of it.
    chair = seen_at("oven1", "Oven", 3.7, 2.6)
    inference = start([SensorFrame(ROBOT, (chair,), (D1,))])
    assert inference.objects() == (("oven1", "Oven"),)
    assert inference.map_builder.beyond("d1", "p1") is None


def test_an_object_outside_the_lasers_extent_is_left_unplaced():
    # Seen through a door whose marker was never read: not here, and not guessed.
    far = seen_at("oven1", "Oven", 2.0, 6.5)
    inference = start([scan_of_room(), SensorFrame(ROBOT, (far,), ())])
    assert inference.objects() == ()
    assert inference.unplaced_objects == {"oven1"}


def test_entering_the_glimpsed_place_keeps_its_objects_and_judges_it_from_inside():
    oven = seen_at("oven1", "Oven", 6.0, 2.1)
    inference = start([SensorFrame(ROBOT, (oven,), (D1,))])
    inference.update(Atom("goToNextPlace", ("p2",)), result(crossed="d1"))
    assert inference.current_place == "p2"
    assert inference.situation == inference.situation.parse("inUnknownRoom()")
    inference.update(Atom("exploration"), result(seen=[ObjectDetection("oven1", "Oven", 0, 1)]))
    assert inference.is_terminal


def test_crosses_door_needs_the_gap_and_the_far_side():
    door = DoorLandmark("d1", (4.0, 2.0), (math.pi,), 0.9, 0.0)
    assert crosses_door((2.0, 2.0), (6.0, 2.0), door)
    assert not crosses_door((2.0, 2.0), (6.0, 5.5), door)  # crosses the wall, not the gap
    assert not crosses_door((2.0, 2.0), (4.05, 2.0), door)  # within the margin
    # Without a face, the wall is taken as square to the line of sight.
    faceless = DoorLandmark("d1", (4.0, 2.0), (), 0.9, 0.0)
    assert crosses_door((2.0, 2.0), (6.0, 2.0), faceless)


def test_place_extent_leaves_out_beams_through_known_doors():
    door = DoorLandmark("d1", (4.0, 2.0), (math.pi,), 0.9, 0.0)
    ext = PlaceExtent()
    ranges = np.array([3.0, 2.0])  # along +x: 3 m (through the gap), +y: 2 m
    ext.add_scan(Pose(2.0, 2.0, 0.0), ranges, np.array([0.0, math.pi / 2]), 5.0)
    assert ext.box == pytest.approx((2.0, 2.0, 5.0, 4.0))
    ext.set_doors([door])
    # The beam through the gap no longer counts; the box keeps the robot's spot.
    assert ext.box == pytest.approx((2.0, 2.0, 2.0, 4.0))


# -- the pose estimate ------------------------------------------------------------


def test_without_odometry_noise_the_estimate_is_the_odometry():
    est = PoseEstimator()
    est.reset(Pose(1.0, 1.0, 0.0))
    est.observe_door(DoorDetection("d1", 0.0, 2.0, math.pi, 0.9))
    odo = Pose(2.5, 1.2, 0.3)
    assert est.predict(odo) == odo
    # A door seen elsewhere than mapped changes nothing: there is nothing to correct.
    assert est.observe_door(DoorDetection("d1", 0.5, 1.0, math.pi, 0.9)) == odo


def test_a_door_seen_again_pulls_a_drifted_estimate_back():
    est = PoseEstimator(odometer_noise_m=0.05, odometer_noise_rad=0.02, bearing_noise_rad=0.01)
    est.reset(Pose(0.0, 0.0, 0.0))
    door_xy = (3.0, 0.0)
    est.observe_door(DoorDetection("d1", 0.0, 3.0, math.pi, 0.9))
    # The robot drives 4 m out and back; the odometer believes it is 0.4 m off.
    for k in range(1, 41):
        est.predict(Pose(-0.1 * k, 0.0, 0.0))
    for k in range(1, 41):
        est.predict(Pose(-4.0 + 0.1 * k + 0.01 * k, 0.0, 0.0))
    true = Pose(0.0, 0.0, 0.0)
    before = math.hypot(est.pose.x - true.x, est.pose.y - true.y)
    bearing = math.atan2(door_xy[1] - true.y, door_xy[0] - true.x)
    est.observe_door(DoorDetection("d1", bearing, math.hypot(*door_xy), math.pi, 0.9))
    after = math.hypot(est.pose.x - true.x, est.pose.y - true.y)
    assert before == pytest.approx(0.4, abs=1e-9)
    assert after < 0.1 * before
    assert est.variance[0] < 0.05**2
    # Later odometry keeps the correction.
    moved = est.predict(Pose(0.5, 0.0, 0.0))
    assert moved.x == pytest.approx(est.pose.x) and moved.x < 0.5


def test_a_door_seen_again_corrects_the_heading_from_its_face():
    est = PoseEstimator(odometer_turn_noise_rad=0.05, bearing_noise_rad=0.005)
    est.reset(Pose(0.0, 0.0, 0.0))
    est.observe_door(DoorDetection("d1", 0.0, 3.0, math.pi, 0.9))
    # Turning 2 pi in place, the odometer counts 0.1 rad too much.
    for k in range(1, 21):
        est.predict(Pose(0.0, 0.0, (2 * math.pi + 0.1) * k / 20))
    assert est.pose.theta == pytest.approx(0.1)
    est.observe_door(DoorDetection("d1", 0.0, 3.0, math.pi, 0.9))
    assert abs(est.pose.theta) < 0.01


def test_estimator_rejects_negative_noise():
    with pytest.raises(ValueError, match="odometer_noise_m"):
        PoseEstimator(odometer_noise_m=-1.0)


# -- thresholded predicates -------------------------------------------------------


class PosteriorKB:
    """A knowledge base whose posterior for one object is given directly."""

    rooms = ("Bedroom", "Kitchen", "LivingRoom")

    def __init__(self, posterior: dict[str, float]) -> None:
        self.posterior = posterior

    def room_posterior(self, objects, prior="uniform"):
        return dict(self.posterior)


@settings(max_examples=200, deadline=None)
@given(
    weights=st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3).filter(lambda w: sum(w) > 0),
    target=st.sampled_from(PosteriorKB.rooms),
    behaved=st.booleans(),
)
def test_in_room_and_uncertain_room_never_hold_together(weights, target, behaved):
    total = sum(weights)
    posterior = {r: w / total for r, w in zip(PosteriorKB.rooms, weights, strict=True)}
    inference = SituationInference(PosteriorKB(posterior), target)
    frame = SensorFrame(ROBOT, (ObjectDetection("x1", "Thing", 0.0, 1.0),), ())
    situation = inference.reset(Percept(frame.objects, (), ROBOT), [frame])
    if behaved:
        situation = inference.update(Atom("exploration"), result())
    names = {a.predicate for a in situation.atoms}
    assert not ({"inRoom", "inTargetRoom"} & names and "uncertainRoom" in names)
    best = max(posterior.values())
    if best >= BELIEF_THRESHOLD and (behaved or most_likely_room(posterior) != target):
        assert "inRoom" in names
    if best < BELIEF_THRESHOLD and not behaved:
        assert "uncertainRoom" in names and "inRoom" not in names
    if behaved:  # explored: nothing more to see here, so the most likely room is taken
        assert "uncertainRoom" not in names and "inRoom" in names
    if not behaved:
        assert "inTargetRoom" not in names  # never terminal at reset
    probs = inference.atom_probabilities
    for atom in situation.atoms:
        assert 0.0 <= probs[atom] <= 1.0


def test_an_object_seen_before_its_door_was_known_moves_beyond_it():
    # The oven is seen through d1 while d1's marker is out of view; the laser's
    # extent does not rule it out (no scan yet). Once d1 is seen, it moves.
    oven = seen_at("oven1", "Oven", 6.0, 2.1)
    sofa = seen_at("sofa1", "Sofa", 3.0, 3.0)
    inference = start([SensorFrame(ROBOT, (oven, sofa), ())])
    assert inference.objects() == (("oven1", "Oven"), ("sofa1", "Sofa"))
    frames = [SensorFrame(ROBOT, (), (D1,))]
    inference.update(Atom("findDoor"), result(doors=["d1"]), frames)
    assert inference.objects() == (("sofa1", "Sofa"),)
    assert inference.objects("p2") == (("oven1", "Oven"),)
    assert Atom("targetLikelyBehind", ("d1",)) in inference.situation.atoms


def test_place_extent_ends_at_the_walls_not_at_scattered_hits_through_a_gap():
    rng = np.random.default_rng(0)
    # Walls of [0, 4] x [0, 4] seen from inside, plus a few hits 1-3 m past x = 4.
    walls = np.concatenate(
        [
            np.stack([np.full(30, 4.0), rng.uniform(0, 4, 30)], axis=1),
            np.stack([np.full(30, 0.0), rng.uniform(0, 4, 30)], axis=1),
            np.stack([rng.uniform(0, 4, 30), np.full(30, 0.0)], axis=1),
            np.stack([rng.uniform(0, 4, 30), np.full(30, 4.0)], axis=1),
        ]
    )
    beyond = np.stack([rng.uniform(5.0, 7.0, 5), rng.uniform(1.8, 2.2, 5)], axis=1)
    ext = PlaceExtent()
    ext.add_points(np.concatenate([walls, beyond]), (2.0, 2.0))
    assert ext.box == pytest.approx((0.0, 0.0, 4.0, 4.0), abs=1e-9)
    assert ext.contains((3.8, 2.0)) and not ext.contains((5.5, 2.0))


def _ray_cast(origin: np.ndarray, angle: float, segments, max_range: float = 5.0) -> float:
    """Distance from ``origin`` along ``angle`` to the nearest segment (or the range)."""
    d = np.array([math.cos(angle), math.sin(angle)])
    best = max_range
    for p, q in segments:
        p, e = np.array(p), np.array(q) - np.array(p)
        den = -d[0] * e[1] + d[1] * e[0]
        if abs(den) < 1e-12:
            continue
        w = p - origin
        t = (-w[0] * e[1] + w[1] * e[0]) / den
        s = (d[0] * w[1] - d[1] * w[0]) / den
        if t > 1e-9 and 0.0 <= s <= 1.0:
            best = min(best, t)
    return best


def _extent_of(segments, xs) -> PlaceExtent:
    """The extent scanned from (x, 5.1) for each x, facing +x (beams over [-90°, 90°])."""
    ext = PlaceExtent()
    angles = np.linspace(-math.pi / 2, math.pi / 2, 45)
    for x in xs:
        o = np.array([x, 5.1])
        r = np.array([_ray_cast(o, a, segments) for a in angles])
        hit = r < 5.0
        pts = o + r[hit, None] * np.stack([np.cos(angles[hit]), np.sin(angles[hit])], axis=1)
        ext.add_points(pts, (float(o[0]), float(o[1])))
    return ext


# A room [0, 3] x [0, 7] whose side walls run on, past its end wall y = 7, as the side
# walls of the room beyond ([0, 3] x [7, 10.3]).
SIDE_WALLS = [((0.0, 0.0), (0.0, 10.3)), ((3.0, 0.0), (3.0, 10.3)), ((0.0, 0.0), (3.0, 0.0))]


def test_place_extent_ends_at_a_wall_with_a_gap_not_at_a_face_seen_through_it():
    # The end wall has a door gap (x in [1.05, 2.05]) not known yet; through it the
    # beams reach a shower's front face (y = 9.3) in the room beyond.
    segments = [
        *SIDE_WALLS,
        ((0.0, 7.0), (1.05, 7.0)),
        ((2.05, 7.0), (3.0, 7.0)),
        ((0.0, 10.3), (3.0, 10.3)),
        ((1.65, 9.3), (2.55, 9.3)),
    ]
    ext = _extent_of(segments, (0.3, 0.6, 0.9))
    assert ext.box[3] == pytest.approx(7.0)
    assert ext.contains((2.0, 6.7))
    assert not ext.contains((2.1, 9.77))  # the shower is in the room beyond


def test_place_extent_ends_at_the_wall_behind_a_piece_of_furniture():
    # A closed end wall with a wardrobe's front face (y = 6.4) before it: the beams
    # reach the wall beside the wardrobe, not through it.
    segments = [*SIDE_WALLS, ((0.0, 7.0), (3.0, 7.0)), ((1.0, 6.4), (2.2, 6.4))]
    for xs in ((0.3, 0.6, 0.9), (1.5, 2.5)):
        assert _extent_of(segments, xs).box[3] == pytest.approx(7.0)


def _scanned_extent(scans, doors) -> PlaceExtent:
    ext = PlaceExtent()
    for pose, ranges, angles in scans:
        ext.add_scan(pose, ranges, angles, 8.0)
    ext.set_doors(doors)
    return ext


def test_place_extent_box_is_kept_until_its_evidence_changes(monkeypatch):
    import wrra.perception.placement as placement

    rng = np.random.default_rng(7)
    angles = np.linspace(-math.pi, math.pi, 45, endpoint=False)
    scans = [
        (Pose(float(x), float(y), float(th)), rng.uniform(0.5, 4.0, 45), angles)
        for x, y, th in rng.uniform((1.0, 1.0, -3.0), (3.0, 3.0, 3.0), (3, 3))
    ]
    door = DoorLandmark("d1", (4.0, 2.0), (math.pi,), 0.9, 0.0)
    moved = DoorLandmark("d1", (4.0, 2.3), (math.pi,), 0.9, 0.0)
    # Computed from scratch, each from a new extent.
    growing = [_scanned_extent(scans[: k + 1], ()).box for k in range(len(scans))]
    with_door = _scanned_extent(scans, [door]).box
    with_moved = _scanned_extent(scans, [moved]).box
    computed = []
    walls_box = placement._walls_box
    monkeypatch.setattr(placement, "_walls_box", lambda *a: computed.append(1) or walls_box(*a))
    ext = PlaceExtent()
    for k, (pose, ranges, a) in enumerate(scans):
        ext.add_scan(pose, ranges, a, 8.0)
        assert ext.box == ext.box == growing[k]
    assert len(computed) == len(scans)  # once per new scan, however often it is read
    for _ in range(3):
        ext.set_doors([door])
        assert ext.box == with_door
    assert len(computed) == len(scans) + 1  # the same doors again keep the box
    ext.set_doors([moved])  # a door's estimate moved: computed again
    assert ext.box == with_moved
    assert len(computed) == len(scans) + 2


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.floats(allow_nan=False, allow_infinity=False, width=64, min_value=-1e6, max_value=1e6)
        | st.sampled_from([0.0, -0.0, 1.5, 2.0]),
        min_size=1,
        max_size=120,
    )
)
def test_the_extent_median_is_numpys_bit_for_bit(values):
    from wrra.perception.placement import _median

    a = np.array(values)
    assert np.float64(_median(a)).tobytes() == np.float64(np.median(a)).tobytes()


def test_an_object_is_its_own_face_only_close_behind_the_first_hit_on_its_sight_line():
    ext = PlaceExtent()
    # A face across y = 3 from x = 1 to 3, with a gap at x in (1.8, 2.2).
    face = np.array([[x, 3.0] for x in np.arange(1.0, 3.01, 0.1) if abs(x - 2.0) > 0.25])
    ext.add_points(face, (2.0, 1.0))
    assert ext.faces((2.0, 1.0), (1.0, 3.5))  # a bed's centre half its depth behind
    assert not ext.faces((2.0, 1.0), (1.3, 5.5))  # far behind the face: another room
    assert not ext.faces((2.0, 1.0), (2.0, 3.5))  # seen through the gap: no face met
    assert not PlaceExtent().faces((2.0, 1.0), (2.0, 3.5))


def test_a_face_met_beyond_the_places_extent_does_not_make_the_object_its_own():
    # A room [0, 4] x [0, 3] scanned from (3, 1); one beam through a gap of its wall
    # y = 3 (a door not known yet) met an object's face at y = 4, in the next room.
    ext = PlaceExtent()
    xs, ys = np.arange(0.0, 4.01, 0.1), np.arange(0.0, 3.01, 0.1)
    walls = [[x, 3.0] for x in xs if abs(x - 3.0) > 0.35] + [[x, 0.0] for x in xs]
    walls += [[0.0, y] for y in ys] + [[4.0, y] for y in ys]
    ext.add_points(np.array(walls), (3.0, 1.0))
    ext.add_points(np.array([[3.0, 4.0]]), (3.0, 1.0))
    assert ext.box == pytest.approx((0.0, 0.0, 4.0, 3.0))
    assert not ext.faces((3.0, 1.0), (3.0, 4.4))


def test_a_sighting_from_beside_a_wall_does_not_alone_put_an_object_beyond_it():
    # The sofa is first seen from (1, 3.8), by the north wall (the robot came in
    # there). Later, from the room's middle, the marker of a door in that wall is read,
    # its wall line estimated 0.3 m short of the wall (y = 3.7): the first sighting's
    # line of sight now crosses that wall line, the later ones do not. The sofa stays.
    by_wall = Pose(1.0, 3.8, 0.0)
    sofa = seen_at("sofa1", "Sofa", 1.0, 1.0, by_wall)
    inference = start([SensorFrame(by_wall, (sofa,), ())])
    assert inference.objects() == (("sofa1", "Sofa"),)
    d2 = DoorDetection(
        "d2", bearing=math.pi / 2, range=1.7, facing=-math.pi / 2, width=0.9, origin=ROBOT
    )
    frames = [SensorFrame(ROBOT, (seen_at("sofa1", "Sofa", 1.0, 1.0),), (d2,))]
    inference.update(Atom("exploration"), result(seen=[sofa], doors=["d2"]), frames)
    assert inference.objects() == (("sofa1", "Sofa"),)
