"""Angle arithmetic shared by the world, the sensors and the behaviors."""

from __future__ import annotations

import math

__all__ = ["TWO_PI", "wrap_angle"]

TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped into ``[-pi, pi)``.

    >>> wrap_angle(3 * math.pi / 2) == -math.pi / 2
    True
    >>> wrap_angle(-math.pi)
    -3.141592653589793
    """
    return (a + math.pi) % TWO_PI - math.pi
