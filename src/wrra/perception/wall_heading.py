"""The direction of the walls a laser scan sees, modulo a quarter turn.

Every room of a house is a rectangle and every wall runs along one of two
perpendicular directions, so the straight runs of a scan, drawn from the estimated
pose, point along those directions up to the estimate's heading error. Folding each
run's direction modulo a quarter turn (``4 * phi`` on the circle) makes both
directions one, whose drift from scan to scan is the heading drift. Nothing here
knows which way the walls run in the world: the pose estimate takes the direction
from its first scans (when the heading is still exact, the map frame being the
odometry frame of the episode's start) and corrects later headings against it.

A run is a chord between two hits :data:`SPAN` beams apart whose hits between lie
on it (within the laser's noise), so that a chord across a door gap or round a corner is
not taken; runs far from the scan's main direction (rotated furniture) are dropped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wrra.angles import wrap_angle

__all__ = ["WallDirection", "fold", "wall_direction"]

#: Beams between the two ends of a run.
SPAN = 6
#: A run shorter than this (metres) says little about a direction.
MIN_CHORD_M = 0.3
#: Runs a scan needs to give a direction.
MIN_RUNS = 6
#: Runs further than this (radians, folded) from the scan's direction are not walls.
INLIER_RAD = 0.15
#: Walls are not perfectly straight and beams not perfectly aimed: the least
#: standard deviation (radians) of one run's direction.
RUN_FLOOR_RAD = 0.01
#: How far (metres) a middle hit may lie off its chord, besides the laser's noise.
STRAIGHT_M = 0.005


@dataclass(frozen=True, slots=True)
class WallDirection:
    """The walls' direction in one scan.

    Attributes:
        offset: Radians in ``[-pi/4, pi/4]``: the direction modulo a quarter turn.
        variance: Its variance (rad²).
        runs: The straight runs it was taken from.
    """

    offset: float
    variance: float
    runs: int


def fold(angle: float) -> float:
    """``angle`` modulo a quarter turn, in ``[-pi/4, pi/4]``."""
    return math.remainder(angle, math.pi / 2)


def wall_direction(
    angles: np.ndarray,
    ranges: np.ndarray,
    max_range: float,
    heading: float,
    noise_m: float,
) -> WallDirection | None:
    """The folded direction of the straight runs of one scan, drawn at ``heading``.

    Args:
        angles: Each beam's bearing in the robot frame (radians, increasing).
        ranges: Each beam's range (metres); ``max_range`` means no hit.
        max_range: The scanner's range.
        heading: The robot's heading in the frame the direction is wanted in.
        noise_m: The laser's range noise (standard deviation, metres).

    Returns:
        The direction, or ``None`` when the scan holds fewer than
        :data:`MIN_RUNS` straight runs.
    """
    n = len(ranges)
    if n <= SPAN:
        return None
    a = np.asarray(angles, dtype=float) + heading
    r = np.asarray(ranges, dtype=float)
    hit = (r < 0.98 * max_range) & (r > 0.05)
    px, py = r * np.cos(a), r * np.sin(a)
    i = np.arange(n - SPAN)
    j = i + SPAN
    dx, dy = px[j] - px[i], py[j] - py[i]
    chord = np.hypot(dx, dy)
    ok = hit[i] & hit[j] & (chord >= MIN_CHORD_M)
    # Every hit between the ends lies on the chord: a corner or a gap puts one off.
    tol = 3.0 * noise_m + STRAIGHT_M
    for k in range(1, SPAN):
        m = i + k
        off = np.abs(dx * (py[m] - py[i]) - dy * (px[m] - px[i])) / np.maximum(chord, 1e-9)
        ok &= hit[m] & (off <= tol)
    if ok.sum() < MIN_RUNS:
        return None
    phi = np.arctan2(dy[ok], dx[ok])
    length = chord[ok]
    # Circular mean of 4 * phi, weighted by length, then the runs near it.
    mean = math.atan2(
        float(np.sum(length * np.sin(4 * phi))), float(np.sum(length * np.cos(4 * phi)))
    )
    dev = wrap_angle(4 * phi - mean) / 4
    near = np.abs(dev) <= INLIER_RAD
    if near.sum() < MIN_RUNS:
        return None
    w = length[near] ** 2
    shift = float(np.sum(w * dev[near]) / np.sum(w))
    # One run's spread: its two ends' noise across its length, at least the floor.
    # Neighbouring runs share hits, so count half of them as independent.
    run_var = 2.0 * noise_m**2 / length[near] ** 2 + RUN_FLOOR_RAD**2
    model = 1.0 / float(np.sum(1.0 / run_var)) * 2.0
    spread = float(np.sum(w * (dev[near] - shift) ** 2) / np.sum(w)) / (near.sum() / 2.0)
    return WallDirection(fold(mean / 4 + shift), max(model, spread), int(near.sum()))
