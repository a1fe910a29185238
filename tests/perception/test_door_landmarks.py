"""Door markers as landmarks: placed with their sighting's noise, refined by later
sightings, and never used when they disagree beyond the noise."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.perception.detections import DoorDetection, Pose
from wrra.perception.pose_estimate import GATE_CHI2, PoseEstimator

NOISY = {"odometer_noise_m": 0.05, "range_noise_m": 0.1, "bearing_noise_rad": 0.05}


def _sighting(door_id: str, pose: Pose, door_xy: tuple[float, float]) -> DoorDetection:
    """What a noise-free camera at ``pose`` reports of a door centred at ``door_xy``."""
    dx, dy = door_xy[0] - pose.x, door_xy[1] - pose.y
    return DoorDetection(door_id, math.atan2(dy, dx) - pose.theta, math.hypot(dx, dy), None, 0.9)


def _drive(est: PoseEstimator, start: float, end: float, steps: int = 20) -> None:
    """Odometry along the x axis from ``start`` to ``end`` (the true path too)."""
    for k in range(1, steps + 1):
        est.predict(Pose(start + (end - start) * k / steps, 0.0, 0.0))


def test_a_door_placed_from_afar_carries_its_sightings_noise():
    est = PoseEstimator(**NOISY)
    est.reset(Pose(0.0, 0.0, 0.0))
    est.observe_door(_sighting("d1", est.pose, (4.0, 0.0)))
    mark = est.landmark("d1")
    assert mark.variance == pytest.approx(0.1**2 + (4.0 * 0.05) ** 2)


def test_a_close_sighting_moves_a_door_glimpsed_from_afar_more_than_the_estimate():
    est = PoseEstimator(**NOISY)
    est.reset(Pose(0.0, 0.0, 0.0))
    door = (4.0, 0.0)
    # From 4 m the camera put the door 0.4 m aside (a 0.1 rad bearing error).
    est.observe_door(DoorDetection("d1", 0.1, 4.0, None, 0.9))
    placed = est.landmark("d1").position
    _drive(est, 0.0, 3.4)
    before = est.pose
    est.observe_door(_sighting("d1", Pose(3.4, 0.0, 0.0), door))
    after, mark = est.pose, est.landmark("d1")
    # The odometry is exact here, so any pull of the estimate is an error.
    assert math.hypot(after.x - before.x, after.y - before.y) < 0.1
    assert math.dist(mark.position, door) < 0.5 * math.dist(placed, door)
    assert mark.variance < 0.5 * (0.1**2 + (4.0 * 0.05) ** 2)


def test_a_sighting_far_beyond_the_noise_changes_neither_the_estimate_nor_the_door():
    est = PoseEstimator(**NOISY)
    est.reset(Pose(0.0, 0.0, 0.0))
    est.observe_door(_sighting("d1", est.pose, (2.0, 0.0)))
    _drive(est, 0.0, 1.0)
    before, mark = est.pose, est.landmark("d1")
    # The marker is reported 3 m from where the map has it.
    est.observe_door(_sighting("d1", Pose(1.0, 0.0, 0.0), (2.0, 3.0)))
    assert est.pose == before
    assert est.landmark("d1") == mark


@settings(max_examples=60, deadline=None)
@given(
    miss=st.floats(-1.0, 1.0).filter(lambda m: abs(m) > 1e-6),
    driven=st.floats(0.5, 6.0),
    noise=st.floats(0.01, 0.2),
)
def test_a_sighting_is_used_exactly_when_its_disagreement_is_within_the_gate(miss, driven, noise):
    est = PoseEstimator(odometer_noise_m=noise, range_noise_m=noise, bearing_noise_rad=0.0)
    est.reset(Pose(0.0, 0.0, 0.0))
    est.observe_door(_sighting("d1", est.pose, (8.0, 0.0)))
    _drive(est, 0.0, driven)
    mark, var_xy = est.landmark("d1"), est.variance[0]
    before = est.pose
    est.observe_door(_sighting("d1", Pose(driven, 0.0, 0.0), (8.0, miss)))
    total = var_xy + mark.variance + noise**2
    used = miss * miss <= GATE_CHI2 * total
    moved = est.pose != before or est.landmark("d1").position != mark.position
    assert moved == used
    if used:
        # The disagreement is split by the variances: the estimate takes its share.
        assert est.pose.y - before.y == pytest.approx(-miss * var_xy / total, abs=1e-9)
        assert est.landmark("d1").position[1] == pytest.approx(miss * mark.variance / total)


def test_with_exact_odometry_a_noisy_camera_refines_the_door_and_not_the_pose():
    est = PoseEstimator(range_noise_m=0.1, bearing_noise_rad=0.05)
    est.reset(Pose(0.0, 0.0, 0.0))
    est.observe_door(DoorDetection("d1", 0.1, 4.0, None, 0.9))
    odo = Pose(3.4, 0.0, 0.0)
    est.predict(odo)
    assert est.observe_door(_sighting("d1", odo, (4.0, 0.0))) == odo
    assert abs(est.landmark("d1").position[1]) < 0.2


def test_a_face_seen_again_refines_the_stored_face_by_its_variance():
    est = PoseEstimator(odometer_turn_noise_rad=0.05, bearing_noise_rad=0.05)
    est.reset(Pose(0.0, 0.0, 0.0))
    # The first sighting's face is 0.1 rad off (the camera's error).
    est.observe_door(DoorDetection("d1", 0.0, 2.0, math.pi + 0.1, 0.9))
    first = est.landmark("d1")
    assert first.face_variances == pytest.approx((0.05**2,))
    est.observe_door(DoorDetection("d1", 0.0, 2.0, math.pi, 0.9))
    again = est.landmark("d1")
    # The heading is exact (no turn yet): only the stored face moves, halfway.
    assert est.pose.theta == 0.0
    assert again.normals[0] == pytest.approx(first.normals[0] - 0.05)
    assert again.face_variances[0] == pytest.approx(0.05**2 / 2)
