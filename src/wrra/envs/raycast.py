"""Compiled ray casts against oriented boxes: the inner loops of a sensor frame.

A frame casts a few dozen rays against a few dozen boxes. In numpy that is cheap in
arithmetic but costs a microsecond per array made, and a frame made about forty;
these loops, compiled once with numba (and cached beside this module), do the same
slab test per ray and box without any array in between. Each one computes what
:func:`wrra.envs.geometry.hit_times` followed by a row reduction computes, and the
tests compare the two on random boxes and rays.

Boxes come as the tuple :attr:`wrra.envs.geometry.Boxes.cast`: ``to_local_t``
``(2, 2B)`` (box-local x rows then y rows, transposed), ``offset`` ``(2B,)`` and
``half_flat`` ``(2B,)``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["camera_groups", "far_cast", "laser_hits", "sight_clear"]

#: Keeps an axis-parallel ray off an exact 0 component, as ``hit_times`` does.
_TINY = 1e-12


@numba.njit(cache=True, nogil=True)
def _entry(tl: np.ndarray, off: np.ndarray, half: np.ndarray, b: int, j: int,
           ox: float, oy: float, rx: float, ry: float) -> float:  # fmt: skip
    """Where the ray ``o + t * r`` first enters box ``j`` (of ``b``), ``t`` in [0, 1];
    1 when it misses within its length."""
    k = b + j
    rxt, ryt = rx + _TINY, ry + _TINY
    lx = rxt * tl[0, j] + ryt * tl[1, j]
    ly = rxt * tl[0, k] + ryt * tl[1, k]
    nx = off[j] - (tl[0, j] * ox + tl[1, j] * oy)
    ny = off[k] - (tl[0, k] * ox + tl[1, k] * oy)
    ix, iy = 1.0 / lx, 1.0 / ly
    mx, my = nx * ix, ny * iy
    sx, sy = half[j] * abs(ix), half[k] * abs(iy)
    enter = max(mx - sx, my - sy, 0.0)
    leave = min(mx + sx, my + sy, 1.0)
    return enter if enter <= leave else 1.0


@numba.njit(cache=True, nogil=True)
def _first(boxes: tuple, ox: float, oy: float, rx: float, ry: float) -> tuple[float, int]:
    """The ray's first entry into any of the boxes (1 when it meets none) and the
    box it enters (the first of equal entries, as ``argmin`` takes it; 0 for none)."""
    tl, off, half = boxes
    b = half.shape[0] // 2
    best, arg = 1.0, 0
    for j in range(b):
        t = _entry(tl, off, half, b, j, ox, oy, rx, ry)
        if t < best:
            best, arg = t, j
    return best, arg


@numba.njit(cache=True, nogil=True)
def laser_hits(
    local: tuple,
    reach: tuple,
    ox: float,
    oy: float,
    beams: np.ndarray,
    center: np.ndarray,
    half_extent: np.ndarray,
) -> np.ndarray:
    """Each beam's first hit as a fraction of its length (1: nothing within range).

    A beam is cast against the room's own boxes first; it counts as stopped there
    only when it stopped inside the room's rectangle widened to ``center +-
    half_extent`` (a wall box of this room may run on past it, behind another room's
    box). Otherwise it is cast again against every box the room can reach.
    """
    n = beams.shape[0]
    out = np.empty(n)
    cx, cy, hx, hy = center[0], center[1], half_extent[0], half_extent[1]
    for i in range(n):
        rx, ry = beams[i, 0], beams[i, 1]
        t = _first(local, ox, oy, rx, ry)[0]
        if t >= 1.0 or abs(rx * t + ox - cx) > hx or abs(ry * t + oy - cy) > hy:
            t = _first(reach, ox, oy, rx, ry)[0]
        out[i] = t
    return out


@numba.njit(cache=True, nogil=True)
def _through_opening(openings: np.ndarray, ox: float, oy: float, dx: float, dy: float) -> bool:
    """Whether direction ``d`` from ``o`` lies within the angle of one of the openings
    (segments ``(ax, ay, bx, by)``)."""
    for k in range(openings.shape[0]):
        ux, uy = openings[k, 0] - ox, openings[k, 1] - oy
        wx, wy = openings[k, 2] - ox, openings[k, 3] - oy
        if ux * wy - uy * wx < 0:
            ux, uy, wx, wy = wx, wy, ux, uy
        # d lies in the cone from u counter-clockwise to w: u x d >= 0, d x w >= 0.
        if ux * dy - uy * dx >= 0.0 and dx * wy - dy * wx >= 0.0:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def far_cast(
    openings: np.ndarray,
    far_always: np.ndarray,
    rect: np.ndarray,
    ox: float,
    oy: float,
    targets: np.ndarray,
    far: np.ndarray,
) -> np.ndarray:
    """Which of another room's points (rows ``far`` of ``targets``) need a sight line
    cast from ``o``.

    From strictly inside the room (``rect``, ``(x0, y0, x1, y1)``), a line to a point
    outside crosses the rectangle once, and where a wall covers the crossing that
    wall is entered before the point's own box; so only the lines within the angle of
    one of the room's ``openings`` can see the point, and those to points whose box
    reaches into the room (``far_always``). From anywhere else every point is cast.
    """
    out = np.ones(far.shape[0], dtype=np.bool_)
    if not (rect[0] < ox < rect[2] and rect[1] < oy < rect[3]):
        return out
    for m in range(far.shape[0]):
        i = far[m]
        dx, dy = targets[i, 0] - ox, targets[i, 1] - oy
        out[m] = far_always[m] or _through_opening(openings, ox, oy, dx, dy)
    return out


@numba.njit(cache=True, nogil=True)
def sight_clear(
    local: tuple,
    local_walls: int,
    reach: tuple,
    ox: float,
    oy: float,
    targets: np.ndarray,
    near: np.ndarray,
    near_col: np.ndarray,
    n_points: int,
    far: np.ndarray,
    far_col: np.ndarray,
    far_always: np.ndarray,
    openings: np.ndarray,
    rect: np.ndarray,
) -> np.ndarray:
    """Which targets (rows of ``targets``) are in sight from ``o``.

    A footprint point lies inside its own box, so it is in sight when its own box
    (column ``near_col`` of the room's boxes, ``far_col`` of the reachable ones) is
    the first one its sight line enters (the first of equal entries counts, as
    ``argmin`` takes it). Rows from ``n_points`` on are door markers, hidden only by
    the room's walls (its first ``local_walls`` boxes). Another room's point
    (``far``) is cast only where :func:`far_cast` says its line can leave the room.
    """
    n = targets.shape[0]
    clear = np.zeros(n, dtype=np.bool_)
    for m in range(near.shape[0]):
        i = near[m]
        clear[i] = _first(local, ox, oy, targets[i, 0] - ox, targets[i, 1] - oy)[1] == near_col[m]
    tl, off, half = local
    b = half.shape[0] // 2
    for i in range(n_points, n):
        rx, ry = targets[i, 0] - ox, targets[i, 1] - oy
        seen = True
        for j in range(local_walls):
            if _entry(tl, off, half, b, j, ox, oy, rx, ry) < 1.0:
                seen = False
                break
        clear[i] = seen
    cast = far_cast(openings, far_always, rect, ox, oy, targets, far)
    for m in range(far.shape[0]):
        if cast[m]:
            i = far[m]
            clear[i] = (
                _first(reach, ox, oy, targets[i, 0] - ox, targets[i, 1] - oy)[1] == far_col[m]
            )
    return clear


@numba.njit(cache=True, nogil=True)
def camera_groups(
    targets: np.ndarray,
    ox: float,
    oy: float,
    ct: float,
    st: float,
    axes: np.ndarray,
    axis_cos: np.ndarray,
    axis_range: np.ndarray,
    clear: np.ndarray,
    starts: np.ndarray,
) -> np.ndarray:
    """Which cameras see each group of targets (an object's footprint points, a
    door's markers: consecutive rows from ``starts[g]``).

    A camera (column ``c`` of ``axes``, its axis in the robot frame, heading
    ``(ct, st)``) sees a target in sight (``clear``) within ``axis_range[c]`` whose
    direction makes at most the half field of view (cosine ``axis_cos[c]``) with its
    axis.
    """
    n, g, cams = targets.shape[0], starts.shape[0], axes.shape[1]
    out = np.zeros((g, cams), dtype=np.bool_)
    wx = np.empty(cams)
    wy = np.empty(cams)
    for c in range(cams):
        wx[c] = ct * axes[0, c] - st * axes[1, c]
        wy[c] = st * axes[0, c] + ct * axes[1, c]
    for k in range(g):
        end = starts[k + 1] if k + 1 < g else n
        for i in range(starts[k], end):
            if not clear[i]:
                continue
            rx, ry = targets[i, 0] - ox, targets[i, 1] - oy
            d = np.hypot(rx, ry)
            for c in range(cams):
                if d <= axis_range[c] and rx * wx[c] + ry * wy[c] >= d * axis_cos[c]:
                    out[k, c] = True
    return out
