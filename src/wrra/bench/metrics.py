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
- transfer ratio: the relative gain in area, (area transfer − area scratch) / area scratch.

Confidence intervals over seeds use Student's t distribution (:func:`mean_ci`); the
quantile is computed here, so scipy is not needed.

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
    "student_t_quantile",
    "time_to_threshold",
    "transfer_ratio",
]


class MetricInputError(WrraError, ValueError):
    """A metric got a curve or value it cannot be computed on (the message says which)."""


ArrayLike = Sequence[float] | np.ndarray


def spl(success: bool, path_length: float, oracle_length: float) -> float:
    """Success weighted by path length, S·ℓ/max(p, ℓ) (Anderson et al. 2018).

    Args:
        success: whether the episode reached the target (ground truth).
        path_length: p, the length in metres the robot travelled.
        oracle_length: ℓ, the shortest path length in metres (the oracle's).

    Returns:
        0 for a failure. For a success, ℓ/max(p, ℓ), which is 1 when the robot was
        no longer than the oracle. Edge cases: with ℓ = 0 and p = 0 (started in a
        target room and did not move) the value is 1; with ℓ = 0 and p > 0 it is 0,
        as the formula gives (every metre travelled was unnecessary).

    Raises:
        MetricInputError: a length is negative or not finite.

    >>> spl(True, 12.0, 9.0)
    0.75
    >>> spl(True, 0.0, 0.0), spl(True, 3.0, 0.0), spl(False, 5.0, 5.0)
    (1.0, 0.0, 0.0)
    """
    for name, value in (("path_length", path_length), ("oracle_length", oracle_length)):
        if not math.isfinite(value) or value < 0:
            raise MetricInputError(f"spl: {name} must be a finite length >= 0, got {value!r}")
    if not success:
        return 0.0
    longest = max(path_length, oracle_length)
    if longest == 0.0:
        return 1.0
    return float(oracle_length / longest)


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


def transfer_ratio(auc_transfer: float, auc_scratch: float) -> float:
    """Taylor & Stone's transfer ratio (area transfer − area scratch) / area scratch.

    0 means no gain, 1 means twice the area. With a scratch area of 0 the ratio is
    ``math.inf`` if the transfer area is positive and 0 if it is 0 too.

    >>> transfer_ratio(3.0, 2.0)
    0.5
    """
    for name, value in (("auc_transfer", auc_transfer), ("auc_scratch", auc_scratch)):
        if not math.isfinite(value) or value < 0:
            raise MetricInputError(
                f"transfer_ratio: {name} must be a finite area >= 0, got {value!r}"
            )
    if auc_scratch == 0.0:
        return math.inf if auc_transfer > 0 else 0.0
    return (auc_transfer - auc_scratch) / auc_scratch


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


def mean_ci(values: ArrayLike, confidence: float = 0.95) -> Estimate:
    """Mean and t-distribution confidence interval, ``t(n-1) · s / sqrt(n)``.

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
    sd = float(vs.std(ddof=1))
    q = student_t_quantile(0.5 + confidence / 2.0, n - 1)
    return Estimate(mean, q * sd / math.sqrt(n), n, confidence)


def student_t_quantile(p: float, df: int) -> float:
    """The p-quantile of Student's t distribution with ``df`` degrees of freedom.

    Solved by bisection on the exact distribution function (through the regularised
    incomplete beta function) to about 1e-12.

    >>> round(student_t_quantile(0.975, 1), 3)
    12.706
    """
    if not 0.0 < p < 1.0:
        raise MetricInputError(f"student_t_quantile: p must be in (0, 1), got {p!r}")
    if df < 1:
        raise MetricInputError(f"student_t_quantile: df must be >= 1, got {df!r}")
    if p == 0.5:
        return 0.0
    if p < 0.5:
        return -student_t_quantile(1.0 - p, df)
    hi = 1.0
    while _student_t_cdf(hi, df) < p:
        hi *= 2.0
    lo = 0.0
    for _ in range(200):
        mid = (lo + hi) / 2.0
        if _student_t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * max(1.0, hi):
            break
    return (lo + hi) / 2.0


def _student_t_cdf(t: float, df: int) -> float:
    """P(T <= t) for t >= 0: 1 − I_{df/(df+t²)}(df/2, 1/2) / 2."""
    x = df / (df + t * t)
    return 1.0 - 0.5 * _regularized_beta(x, df / 2.0, 0.5)


def _regularized_beta(x: float, a: float, b: float) -> float:
    """I_x(a, b) by its continued fraction, using the symmetry where it converges slowly."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = (
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    front = math.exp(log_front)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _beta_fraction(x, a, b) / a
    return 1.0 - front * _beta_fraction(1.0 - x, b, a) / b


def _beta_fraction(x: float, a: float, b: float) -> float:
    """The incomplete beta continued fraction, evaluated by the modified Lentz method."""
    tiny = 1e-300
    c = 1.0
    d = 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    result = d
    for m in range(1, 500):
        # Even step, then odd step, of the fraction's coefficients.
        num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        d = 1.0 + num * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + num / c
        c = c if abs(c) > tiny else tiny
        result *= d * c
        num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
        d = 1.0 + num * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + num / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        result *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return result
