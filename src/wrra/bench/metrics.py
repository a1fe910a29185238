"""Transfer-learning metrics on learning curves (Taylor & Stone 2009) and SPL.

A learning curve is a pair of equally long arrays: ``x``, the cumulative cost at the
end of each episode (behavior steps, physics ticks or the episode number) and ``y``,
a non-negative performance measure of that episode (success as 0/1, or SPL). The
metrics compare a learner that starts from transferred knowledge with one that
learns from scratch on the same target task:

- jumpstart: initial performance, transfer minus scratch;
- time to threshold: the cost spent until the (smoothed) performance is good enough;
- area under the curve: total performance accumulated over the cost axis;
- asymptotic performance: the performance at the end of learning;
- time-to-threshold ratio: cost to threshold without transfer over cost with it;
- total-reward ratio: area transfer / area scratch (the total performance gained).

Confidence intervals over seeds are Student-t intervals from :mod:`scipy.stats`
(:func:`mean_ci`).

>>> jumpstart([1, 1, 0], [0, 1, 1], first=2)
0.5
>>> time_to_threshold([2, 5, 9, 12], [0, 1, 1, 1], threshold=1.0, window=2)
9.0
>>> area_under_curve([0, 2, 4], [0, 1, 1])
3.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from wrra.baselines.agents import spl  # defined beside the oracle whose path is its ℓ
from wrra.errors import WrraError

__all__ = [
    "Estimate",
    "MetricInputError",
    "area_under_curve",
    "asymptotic_performance",
    "jumpstart",
    "mean_ci",
    "moving_average",
    "normalized_area_under_curve",
    "spl",
    "t_half_width",
    "time_to_threshold",
    "time_to_threshold_ratio",
    "total_reward_ratio",
]


class MetricInputError(WrraError, ValueError):
    """A metric got a curve or value it cannot be computed on (the message says which)."""


ArrayLike = Sequence[float] | np.ndarray


def _curve(x: ArrayLike, y: ArrayLike, where: str) -> tuple[np.ndarray, np.ndarray]:
    xs = np.asarray(x, dtype=float)
    ys = _performance(y, where)
    if xs.ndim != 1 or xs.shape != ys.shape:
        raise MetricInputError(
            f"{where}: x and y must be 1-d and equally long, got shapes {xs.shape} and {ys.shape}"
        )
    if not np.all(np.isfinite(xs)):
        raise MetricInputError(f"{where}: x holds a value that is not finite")
    if xs.size > 1 and np.any(np.diff(xs) < 0):
        i = int(np.flatnonzero(np.diff(xs) < 0)[0]) + 1
        raise MetricInputError(
            f"{where}: x must be non-decreasing, but x[{i}] = {xs[i]} < x[{i - 1}] = {xs[i - 1]}"
        )
    return xs, ys


def _performance(y: ArrayLike, where: str) -> np.ndarray:
    ys = np.asarray(y, dtype=float)
    if ys.ndim != 1:
        raise MetricInputError(f"{where}: y must be 1-d, got shape {ys.shape}")
    if not np.all(np.isfinite(ys)):
        raise MetricInputError(f"{where}: y holds a value that is not finite")
    if np.any(ys < 0):
        i = int(np.flatnonzero(ys < 0)[0])
        raise MetricInputError(
            f"{where}: y is a non-negative performance measure, but y[{i}] = {ys[i]}"
        )
    return ys


def _count(k: int, name: str, where: str) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise MetricInputError(f"{where}: {name} must be an integer >= 1, got {k!r}")
    return int(k)


def moving_average(y: ArrayLike, window: int) -> np.ndarray:
    """Trailing moving average, as long as ``y``.

    Entry i is the mean of ``y[max(0, i - window + 1) : i + 1]``: the first
    ``window - 1`` entries average over the episodes seen so far, so the result can be
    plotted against the same x. ``window=1`` returns ``y`` unchanged. Any finite
    values may be smoothed (returns and costs too, not only performance).

    >>> moving_average([0, 1, 1, 0], 2).tolist()
    [0.0, 0.5, 1.0, 0.5]
    """
    window = _count(window, "window", "moving_average")
    ys = np.asarray(y, dtype=float)
    if ys.ndim != 1 or not np.all(np.isfinite(ys)):
        raise MetricInputError("moving_average: y must be 1-d and finite")
    sums = np.concatenate(([0.0], np.cumsum(ys)))
    idx = np.arange(1, ys.size + 1)
    lo = np.maximum(0, idx - window)
    return (sums[idx] - sums[lo]) / (idx - lo)


def jumpstart(y_transfer: ArrayLike, y_scratch: ArrayLike, first: int = 1) -> float:
    """Mean performance of the first ``first`` episodes, transfer minus scratch.

    Raises:
        MetricInputError: a curve is shorter than ``first``.
    """
    first = _count(first, "first", "jumpstart")
    values = []
    for name, y in (("y_transfer", y_transfer), ("y_scratch", y_scratch)):
        ys = _performance(y, f"jumpstart: {name}")
        if ys.size < first:
            raise MetricInputError(
                f"jumpstart: {name} has {ys.size} episodes, fewer than first={first}"
            )
        values.append(float(ys[:first].mean()))
    return values[0] - values[1]


def time_to_threshold(x: ArrayLike, y: ArrayLike, threshold: float, window: int = 1) -> float:
    """The first x at which the mean of the last ``window`` episodes reaches ``threshold``.

    Only full windows count (episode i with i >= window - 1), so one lucky first
    episode does not count as having learned.

    Returns:
        ``x[i]`` for the first such episode i, or ``math.inf`` when the threshold is
        never reached (also when the curve has fewer than ``window`` episodes). An
        infinite value keeps averages and comparisons honest: a seed that never
        learns makes the mean infinite instead of silently dropping out.
    """
    xs, ys = _curve(x, y, "time_to_threshold")
    window = _count(window, "window", "time_to_threshold")
    if not math.isfinite(threshold):
        raise MetricInputError(f"time_to_threshold: threshold must be finite, got {threshold!r}")
    if ys.size < window:
        return math.inf
    sums = np.concatenate(([0.0], np.cumsum(ys)))
    means = (sums[window:] - sums[:-window]) / window
    # A tolerance so that e.g. 9 successes in 10 meet 0.9 despite rounding.
    hits = np.flatnonzero(means >= threshold - 1e-12)
    if hits.size == 0:
        return math.inf
    return float(xs[hits[0] + window - 1])


def area_under_curve(x: ArrayLike, y: ArrayLike) -> float:
    """Trapezoid area under y over x (0 for a curve of one point).

    Curves of different methods are comparable only over the same x range; compare
    over episodes, or use :func:`normalized_area_under_curve`.
    """
    xs, ys = _curve(x, y, "area_under_curve")
    if xs.size == 0:
        raise MetricInputError("area_under_curve: the curve is empty")
    return float(np.sum(np.diff(xs) * (ys[1:] + ys[:-1]) / 2.0))


def normalized_area_under_curve(x: ArrayLike, y: ArrayLike) -> float:
    """Area under the curve divided by the x span: the average performance over x.

    When the span is 0 (one point, or all x equal) the result is the mean of y, the
    limit of the normalised area as the span shrinks.
    """
    xs, ys = _curve(x, y, "normalized_area_under_curve")
    if xs.size == 0:
        raise MetricInputError("normalized_area_under_curve: the curve is empty")
    span = float(xs[-1] - xs[0])
    if span == 0.0:
        return float(ys.mean())
    return area_under_curve(xs, ys) / span


def asymptotic_performance(y: ArrayLike, last: int = 10) -> float:
    """Mean performance of the last ``last`` episodes (all of them if there are fewer)."""
    last = _count(last, "last", "asymptotic_performance")
    ys = _performance(y, "asymptotic_performance")
    if ys.size == 0:
        raise MetricInputError("asymptotic_performance: the curve is empty")
    return float(ys[-last:].mean())


def time_to_threshold_ratio(cost_scratch: float, cost_transfer: float) -> float:
    """How many times less cost transfer needs to reach the threshold: scratch / transfer.

    Costs come from :func:`time_to_threshold` and may be infinite (never reached):
    scratch never and transfer did gives ``math.inf``; transfer never gives 0 when
    scratch did; neither gives ``nan`` (no comparison).

    >>> time_to_threshold_ratio(400.0, 100.0), time_to_threshold_ratio(math.inf, 50.0)
    (4.0, inf)
    """
    for name, value in (("cost_scratch", cost_scratch), ("cost_transfer", cost_transfer)):
        if math.isnan(value) or value < 0:
            raise MetricInputError(
                f"time_to_threshold_ratio: {name} must be a cost >= 0, got {value!r}"
            )
    if math.isinf(cost_scratch) and math.isinf(cost_transfer):
        return math.nan
    if math.isinf(cost_transfer):
        return 0.0
    if cost_transfer == 0.0:
        return math.inf if cost_scratch > 0 else 1.0
    return float(cost_scratch / cost_transfer)


def total_reward_ratio(total_transfer: float, total_scratch: float) -> float:
    """Taylor & Stone's total-reward ratio: the area under the transfer learner's curve
    over the area under the same learner's curve without transfer.

    1 means no gain, 2 twice the performance accumulated. With a scratch total of 0
    the ratio is ``math.inf`` if the transfer total is positive and ``nan`` if it is 0.

    >>> total_reward_ratio(3.0, 2.0)
    1.5
    """
    for name, value in (("total_transfer", total_transfer), ("total_scratch", total_scratch)):
        if not math.isfinite(value) or value < 0:
            raise MetricInputError(
                f"total_reward_ratio: {name} must be a finite total >= 0, got {value!r}"
            )
    if total_scratch == 0.0:
        return math.inf if total_transfer > 0 else math.nan
    return float(total_transfer / total_scratch)


@dataclass(frozen=True)
class Estimate:
    """A mean over independent runs (seeds) with the half-width of its confidence interval.

    Attributes:
        mean: the sample mean (``math.inf`` if any value is infinite).
        half_width: half the width of the interval; ``nan`` when it is undefined
            (a single value, or an infinite mean).
        n: how many values the mean is over.
        confidence: the interval's confidence level.
    """

    mean: float
    half_width: float
    n: int
    confidence: float = 0.95

    @property
    def low(self) -> float:
        return self.mean - self.half_width

    @property
    def high(self) -> float:
        return self.mean + self.half_width

    def format(self, digits: int = 2) -> str:
        """``"0.93 ± 0.04"``; only the mean when the interval is undefined."""
        if math.isinf(self.mean):
            return "∞" if self.mean > 0 else "-∞"
        if math.isnan(self.mean):
            return "n/a"
        if math.isnan(self.half_width):
            return f"{self.mean:.{digits}f}"
        return f"{self.mean:.{digits}f} ± {self.half_width:.{digits}f}"


def t_half_width(sd: ArrayLike, n: ArrayLike, confidence: float = 0.95) -> np.ndarray:
    """Half-widths ``t(n-1) · sd / sqrt(n)`` of Student-t intervals (``nan`` where n < 2).

    ``sd`` is the sample standard deviation (ddof=1) of ``n`` values; both broadcast.

    >>> round(float(t_half_width(1.0, 2)), 4)
    8.9846
    """
    sd = np.asarray(sd, dtype=float)
    n = np.asarray(n, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = stats.t.ppf(0.5 + confidence / 2.0, np.where(n >= 2, n - 1, np.nan))
        return np.where(n >= 2, q * sd / np.sqrt(n), np.nan)


def mean_ci(values: ArrayLike, confidence: float = 0.95) -> Estimate:
    """Mean and Student-t confidence interval, ``t(n-1) · s / sqrt(n)`` (scipy.stats).

    With one value the half-width is ``nan`` (one seed says nothing about the spread);
    with all values equal it is 0. If any value is infinite (e.g. a seed that never
    reached the threshold) the mean is infinite and the half-width ``nan``.

    Raises:
        MetricInputError: no values, a ``nan``, or a confidence outside (0, 1).
    """
    if not 0.0 < confidence < 1.0:
        raise MetricInputError(f"mean_ci: confidence must be in (0, 1), got {confidence!r}")
    vs = np.asarray(values, dtype=float).ravel()
    if vs.size == 0:
        raise MetricInputError("mean_ci: no values")
    if np.any(np.isnan(vs)):
        raise MetricInputError("mean_ci: a value is nan")
    n = int(vs.size)
    if np.any(np.isinf(vs)):
        return Estimate(float(np.sum(vs)) / n, math.nan, n, confidence)
    mean = float(vs.mean())
    if n == 1:
        return Estimate(mean, math.nan, 1, confidence)
    half = float(t_half_width(float(vs.std(ddof=1)), n, confidence))
    return Estimate(mean, half, n, confidence)
