"""The walls' direction in a laser scan and the heading correction it gives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from wrra.perception.detections import Pose, SensorFrame
from wrra.perception.pose_estimate import PoseEstimator
from wrra.perception.wall_heading import fold, wall_direction

ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 45)
MAX_RANGE = 5.0


def scan(x, y, heading, width, height, noise=0.0, seed=0):
    """Ranges from ``(x, y)`` inside the room ``[0, width] x [0, height]``."""
    rng = np.random.default_rng(seed)
    out = []
    for b in ANGLES:
        c, s = math.cos(heading + b), math.sin(heading + b)
        ts = [t for t in ((width - x) / c if c > 1e-12 else math.inf,
                          -x / c if c < -1e-12 else math.inf,
                          (height - y) / s if s > 1e-12 else math.inf,
                          -y / s if s < -1e-12 else math.inf)]  # fmt: skip
        out.append(min(min(ts), MAX_RANGE))
    r = np.array(out)
    return np.clip(r + rng.normal(0.0, noise, len(r)), 0.0, MAX_RANGE) if noise else r


def test_fold_is_modulo_a_quarter_turn():
    assert fold(0.1) == pytest.approx(0.1)
    assert fold(math.pi / 2 + 0.1) == pytest.approx(0.1)
    assert fold(-math.pi + 0.2) == pytest.approx(0.2)
    assert abs(fold(0.8)) <= math.pi / 4


@settings(max_examples=80, deadline=None)
@given(
    st.floats(2.0, 6.0),
    st.floats(2.0, 6.0),
    st.floats(0.2, 0.8),
    st.floats(0.2, 0.8),
    st.floats(-math.pi, math.pi),
    st.floats(-0.3, 0.3),
)
def test_walls_drawn_at_a_wrong_heading_look_turned_by_its_error(w, h, fx, fy, heading, error):
    ranges = scan(fx * w, fy * h, heading, w, h)
    seen = wall_direction(ANGLES, ranges, MAX_RANGE, heading + error, 0.0)
    # Close to a corner of a small room, few runs are long enough to count.
    assume(seen is not None)
    assert seen.runs >= 6
    # Within a sixth of a degree: a run may end just round a corner.
    assert abs(fold(seen.offset - error)) < 3e-3


def test_a_scan_from_inside_a_room_gives_a_direction():
    for x, y, heading in ((1.4, 1.1, 0.3), (2.0, 1.5, 2.0), (0.8, 2.2, -1.0)):
        seen = wall_direction(ANGLES, scan(x, y, heading, 4.0, 3.0), MAX_RANGE, heading, 0.01)
        assert seen is not None and seen.runs >= 10, (x, y, heading)


def test_a_noisy_scan_gives_the_direction_within_its_variance():
    errors, sds = [], []
    for seed in range(40):
        ranges = scan(1.4, 1.1, 0.3, 4.0, 3.0, noise=0.03, seed=seed)
        seen = wall_direction(ANGLES, ranges, MAX_RANGE, 0.3, 0.03)
        assert seen is not None
        errors.append(fold(seen.offset))
        sds.append(math.sqrt(seen.variance))
    assert abs(np.mean(errors)) < 0.01
    # The variance it reports covers the spread it shows.
    assert np.std(errors) < 1.5 * np.mean(sds)


def test_a_scan_without_straight_walls_gives_no_direction():
    assert wall_direction(ANGLES, np.full(45, MAX_RANGE), MAX_RANGE, 0.0, 0.01) is None
    jagged = np.random.default_rng(0).uniform(0.5, 4.5, 45)
    assert wall_direction(ANGLES, jagged, MAX_RANGE, 0.0, 0.01) is None


def _estimator(**kw):
    est = PoseEstimator(odometer_noise_m=0.05, odometer_turn_noise_rad=0.05, **kw)
    est.reset(Pose(1.4, 1.1, 0.0))
    return est


def test_the_pose_estimate_takes_its_heading_back_from_the_walls():
    # The odometer reads a turn 0.1 rad too large; the walls show the true heading.
    drifted, plain = _estimator(laser_noise_m=0.01), _estimator(wall_heading=False)
    for est in (drifted, plain):
        est.observe_frame(SensorFrame(Pose(1.4, 1.1, 0.0), laser=scan(1.4, 1.1, 0.0, 4, 3),
                                      laser_angles=ANGLES, laser_range=MAX_RANGE))  # fmt: skip
        for k in range(1, 6):
            odom = Pose(1.4, 1.1, 0.6 * k + 0.1 * k / 5)
            ranges = scan(1.4, 1.1, 0.6 * k, 4, 3, noise=0.01, seed=k)
            est.observe_frame(
                SensorFrame(odom, laser=ranges, laser_angles=ANGLES, laser_range=MAX_RANGE)
            )
    truth = 3.0
    assert abs(plain.pose.theta - truth) == pytest.approx(0.1)
    assert abs(drifted.pose.theta - truth) < 0.03
    # The position stays where the odometry put it; the heading's variance shrank.
    assert (drifted.pose.x, drifted.pose.y) == pytest.approx((1.4, 1.1))
    assert drifted.variance[1] < plain.variance[1]


def test_without_odometry_noise_the_walls_change_nothing():
    est = PoseEstimator(laser_noise_m=0.03)
    est.reset(Pose(1.4, 1.1, 0.0))
    ranges = scan(1.4, 1.1, 0.2, 4, 3)
    pose = est.observe_frame(
        SensorFrame(Pose(1.4, 1.1, 0.25), laser=ranges, laser_angles=ANGLES, laser_range=5.0)
    )
    assert pose == Pose(1.4, 1.1, 0.25)


def _numpy_direction(angles, ranges, max_range, heading, noise_m):
    """The scan statistics written with numpy arrays, as a reference for the compiled
    loops: (offset, variance, runs) or ``None``."""
    from wrra.perception import wall_heading as wh

    a, r = np.asarray(angles) + heading, np.asarray(ranges)
    hit = (r < 0.98 * max_range) & (r > 0.05)
    px, py = r * np.cos(a), r * np.sin(a)
    i = np.arange(len(r) - wh.SPAN)
    j = i + wh.SPAN
    dx, dy = px[j] - px[i], py[j] - py[i]
    chord = np.hypot(dx, dy)
    ok = hit[i] & hit[j] & (chord >= wh.MIN_CHORD_M)
    for k in range(1, wh.SPAN):
        m = i + k
        off = np.abs(dx * (py[m] - py[i]) - dy * (px[m] - px[i])) / np.maximum(chord, 1e-9)
        ok &= hit[m] & (off <= 3.0 * noise_m + wh.STRAIGHT_M)
    if ok.sum() < wh.MIN_RUNS:
        return None
    phi, length = np.arctan2(dy[ok], dx[ok]), chord[ok]
    mean = math.atan2(np.sum(length * np.sin(4 * phi)), np.sum(length * np.cos(4 * phi)))
    dev = ((4 * phi - mean + math.pi) % (2 * math.pi) - math.pi) / 4
    near = np.abs(dev) <= wh.INLIER_RAD
    if near.sum() < wh.MIN_RUNS:
        return None
    w = length[near] ** 2
    shift = np.sum(w * dev[near]) / np.sum(w)
    run_var = 2.0 * noise_m**2 / w + wh.RUN_FLOOR_RAD**2
    model = 2.0 / np.sum(1.0 / run_var)
    spread = np.sum(w * (dev[near] - shift) ** 2) / np.sum(w) / (near.sum() / 2.0)
    return fold(mean / 4 + shift), max(model, spread), int(near.sum())


@settings(max_examples=150, deadline=None)
@given(
    st.floats(0.5, 5.5),
    st.floats(0.5, 3.5),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 0.05),
    st.integers(0, 2**31),
    st.floats(0.0, 0.5),
)
def test_the_compiled_scan_statistics_equal_the_array_formulation(x, y, heading, noise, seed, drop):
    ranges = scan(x, y, heading, 6.0, 4.0, noise, seed)
    # Beams without a return and a chair leg or two break the runs in places.
    rng = np.random.default_rng(seed + 1)
    ranges = np.where(rng.random(len(ranges)) < drop, MAX_RANGE, ranges)
    ranges = np.where(rng.random(len(ranges)) < drop / 4, ranges * 0.6, ranges)
    seen = wall_direction(ANGLES, ranges, MAX_RANGE, heading, noise)
    want = _numpy_direction(ANGLES, ranges, MAX_RANGE, heading, noise)
    if want is None:
        assert seen is None
    else:
        assert seen is not None
        assert seen.runs == want[2]
        assert seen.offset == pytest.approx(want[0], abs=1e-9)
        assert seen.variance == pytest.approx(want[1], rel=1e-9)
