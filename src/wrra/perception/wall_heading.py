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

import numba
import numpy as np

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
    a = np.asarray(angles, dtype=np.float64)
    r = np.asarray(ranges, dtype=np.float64)
    if len(r) <= SPAN:
        return None
    direction, variance, runs = _direction(a, r, float(max_range), float(heading), float(noise_m))
    if runs == 0:
        return None
    return WallDirection(fold(direction), variance, runs)


# A scan is folded at every laser frame of a noisy run, and in numpy its few dozen
# beams cost more in array calls than in arithmetic: the loops below are compiled
# once with numba (and cached beside this module), as the ray casts are.


@numba.njit(cache=True, nogil=True)
def _direction(
    angles: np.ndarray, ranges: np.ndarray, max_range: float, heading: float, noise_m: float
) -> tuple[float, float, int]:
    """The unfolded direction of a scan's straight runs, its variance and how many
    runs it rests on; 0 runs where :func:`wall_direction` returns ``None``."""
    n = ranges.shape[0]
    px, py = np.empty(n), np.empty(n)
    hit = np.empty(n, dtype=np.bool_)
    for k in range(n):
        a = angles[k] + heading
        px[k], py[k] = ranges[k] * math.cos(a), ranges[k] * math.sin(a)
        hit[k] = 0.05 < ranges[k] < 0.98 * max_range
    # A run is a chord whose hits between lie on it: a corner or a gap puts one off.
    tol = 3.0 * noise_m + STRAIGHT_M
    phi, length = np.empty(n), np.empty(n)
    m = 0
    for i in range(n - SPAN):
        j = i + SPAN
        if not (hit[i] and hit[j]):
            continue
        dx, dy = px[j] - px[i], py[j] - py[i]
        chord = math.hypot(dx, dy)
        if chord < MIN_CHORD_M:
            continue
        straight = True
        for k in range(i + 1, j):
            off = abs(dx * (py[k] - py[i]) - dy * (px[k] - px[i])) / max(chord, 1e-9)
            if not hit[k] or off > tol:
                straight = False
                break
        if straight:
            phi[m], length[m] = math.atan2(dy, dx), chord
            m += 1
    if m < MIN_RUNS:
        return 0.0, 0.0, 0
    # Circular mean of 4 * phi, weighted by length, then the runs near it.
    s = c = 0.0
    for k in range(m):
        s += length[k] * math.sin(4.0 * phi[k])
        c += length[k] * math.cos(4.0 * phi[k])
    mean = math.atan2(s, c)
    dev = np.empty(m)
    near = 0
    w_sum = w_dev = inv_var = 0.0
    for k in range(m):
        # wrap_angle written out: the compiled loop cannot call the Python helper.
        d = ((4.0 * phi[k] - mean + math.pi) % (2.0 * math.pi) - math.pi) / 4.0
        if abs(d) <= INLIER_RAD:
            w = length[k] ** 2
            dev[near] = d
            length[near] = length[k]
            near += 1
            w_sum += w
            w_dev += w * d
            # One run's spread: its two ends' noise across its length, at least the
            # floor.
            inv_var += 1.0 / (2.0 * noise_m**2 / w + RUN_FLOOR_RAD**2)
    if near < MIN_RUNS:
        return 0.0, 0.0, 0
    shift = w_dev / w_sum
    spread = 0.0
    for k in range(near):
        spread += length[k] ** 2 * (dev[k] - shift) ** 2
    # Neighbouring runs share hits, so count half of them as independent.
    spread = spread / w_sum / (near / 2.0)
    model = 2.0 / inv_var
    return mean / 4.0 + shift, max(model, spread), near
