"""Learning-curve plots: methods compared over seeds, and a single training run.

matplotlib is imported inside the drawing functions and used through its Agg canvas
(no pyplot, so a caller's interactive backend is left alone); computing the curves
(:func:`curve_bands`) needs only numpy.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wrra.bench.metrics import moving_average, student_t_quantile
from wrra.bench.results import EpisodeRow, _atomic_write_bytes
from wrra.errors import ConfigError

__all__ = ["CurveBand", "curve_bands", "plot_curves", "plot_learning_curve"]

_NUMERIC = ("success", "behaviors", "ticks", "path_length", "spl", "return", "wall_time")
_X_AXES = {"behavior_steps": "behavior steps", "episode": "episode"}
_LABELS = {
    "success": "success rate",
    "spl": "SPL",
    "behaviors": "behaviors per episode",
    "ticks": "physics ticks per episode",
    "path_length": "path length (m)",
    "return": "return",
    "wall_time": "wall time per episode (s)",
}


@dataclass(frozen=True)
class CurveBand:
    """One method's mean curve over seeds on a common grid, with its confidence band.

    Attributes:
        method: the method's name.
        x: the grid (cumulative behavior steps or episodes).
        mean: mean over the seeds that have data at each grid point (``nan`` where none).
        low: lower edge of the band (``nan`` where fewer than two seeds have data).
        high: upper edge of the band.
        n: how many seeds have data at each grid point.
    """

    method: str
    x: np.ndarray
    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    n: np.ndarray


def _value(row: EpisodeRow, metric: str) -> float:
    return float(row.to_dict()[metric])


def curve_bands(
    rows: Iterable[EpisodeRow],
    x: str = "behavior_steps",
    metric: str = "success",
    window: int = 1,
    points: int = 200,
    phase: str = "target",
    confidence: float = 0.95,
    spacing: str = "linear",
) -> list[CurveBand]:
    """Mean learning curves with t-confidence bands over seeds, one per method.

    Each run (a seed on a house) is smoothed with a trailing moving average of
    ``window`` episodes and interpolated linearly on the method's grid of ``points``
    values spanning all its runs. A run has no value beyond its own first and last x
    (nothing is extrapolated), so near the right end the mean is over the seeds that
    got that far. A seed's value is the mean over its houses. ``spacing="log"`` spaces
    the grid geometrically (for a log x axis; needs x > 0).

    Raises:
        ConfigError: an unknown x axis or metric, or ``points`` < 2.
    """
    if x not in _X_AXES:
        raise ConfigError(f"curve_bands: x must be one of {', '.join(_X_AXES)}, got {x!r}")
    if metric not in _NUMERIC:
        raise ConfigError(
            f"curve_bands: metric must be one of {', '.join(_NUMERIC)}, got {metric!r}"
        )
    if points < 2:
        raise ConfigError(f"curve_bands: points must be >= 2, got {points!r}")
    if spacing not in ("linear", "log"):
        raise ConfigError(f"curve_bands: spacing must be linear or log, got {spacing!r}")
    runs: dict[str, dict[tuple[int, str], list[EpisodeRow]]] = {}
    for row in rows:
        if row.phase == phase:
            runs.setdefault(row.method, {}).setdefault((row.seed, row.house), []).append(row)
    bands = []
    for method, method_runs in runs.items():
        curves = {}
        for key, run in method_runs.items():
            run.sort(key=lambda r: r.episode)
            xs = np.array([getattr(r, x) for r in run], dtype=float)
            ys = moving_average([_value(r, metric) for r in run], window)
            curves[key] = (xs, ys)
        lo = min(xs[0] for xs, _ in curves.values())
        hi = max(xs[-1] for xs, _ in curves.values())
        if hi <= lo:
            grid = np.array([lo])
        elif spacing == "log":
            if lo <= 0:
                raise ConfigError(f"curve_bands: a log grid needs x > 0, but {method!r} has {lo}")
            grid = np.geomspace(lo, hi, points)
        else:
            grid = np.linspace(lo, hi, points)
        per_seed: dict[int, list[np.ndarray]] = {}
        for (seed, _house), (xs, ys) in curves.items():
            values = np.interp(grid, xs, ys)
            values[(grid < xs[0]) | (grid > xs[-1])] = np.nan
            per_seed.setdefault(seed, []).append(values)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-nan columns are expected
            seeds = np.array([np.nanmean(v, axis=0) for _, v in sorted(per_seed.items())])
            n = np.sum(~np.isnan(seeds), axis=0)
            mean = np.nanmean(seeds, axis=0)
            sd = np.nanstd(seeds, axis=0, ddof=1)
        half = np.full(grid.shape, np.nan)
        for count in np.unique(n[n >= 2]):
            sel = n == count
            q = student_t_quantile(0.5 + confidence / 2.0, int(count) - 1)
            half[sel] = q * sd[sel] / math.sqrt(count)
        bands.append(CurveBand(method, grid, mean, mean - half, mean + half, n))
    return bands


def _save(fig: Any, path: str | os.PathLike[str]) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    path = Path(path)
    _atomic_write_bytes(path, buf.getvalue())
    return path


def plot_curves(
    rows: Iterable[EpisodeRow],
    path: str | os.PathLike[str],
    x: str = "behavior_steps",
    metrics: Sequence[str] = ("success", "spl"),
    window: int = 1,
    points: int = 200,
    phase: str = "target",
    title: str | None = None,
    xscale: str = "linear",
) -> Path:
    """Plot each metric against x, one line per method with a 95% band, to a PNG.

    One subplot per metric. See :func:`curve_bands` for how seeds and houses are
    combined. ``xscale="log"`` helps when methods differ in sample cost by orders of
    magnitude. The PNG is written atomically.

    Raises:
        ConfigError: no rows of ``phase``, or an unknown x axis or metric.
    """
    from matplotlib.figure import Figure

    rows = list(rows)
    if not any(r.phase == phase for r in rows):
        raise ConfigError(f"plot_curves: no rows of phase {phase!r} to plot")
    metrics = tuple(metrics)
    if not metrics:
        raise ConfigError("plot_curves: metrics is empty")
    if xscale not in ("linear", "log"):
        raise ConfigError(f"plot_curves: xscale must be linear or log, got {xscale!r}")
    all_bands = [curve_bands(rows, x, m, window, points, phase, spacing=xscale) for m in metrics]
    fig = Figure(figsize=(6.0 * len(metrics), 4.2), layout="constrained")
    axes = fig.subplots(1, len(metrics), squeeze=False)[0]
    for ax, metric, bands in zip(axes, metrics, all_bands, strict=True):
        for i, band in enumerate(bands):
            color = f"C{i % 10}"
            ax.plot(band.x, band.mean, color=color, label=band.method, linewidth=1.6)
            ax.fill_between(band.x, band.low, band.high, color=color, alpha=0.2, linewidth=0)
        ax.set_xscale(xscale)
        ax.set_xlabel(_X_AXES[x])
        ax.set_ylabel(_LABELS[metric])
        if metric in ("success", "spl"):
            ax.set_ylim(-0.02, 1.02)
        ax.grid(True, alpha=0.3)
        smooth = f", moving average of {window}" if window > 1 else ""
        ax.set_title(f"{_LABELS[metric]} ({phase}{smooth})", fontsize=10)
    axes[0].legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def _field(record: Any, name: str, index: int) -> float:
    try:
        value = record[name] if isinstance(record, Mapping) else getattr(record, name)
    except (KeyError, AttributeError):
        raise ConfigError(f"plot_learning_curve: record {index} has no {name!r}") from None
    return float(value)


def plot_learning_curve(
    records: Sequence[Any],
    path: str | os.PathLike[str],
    window: int = 10,
    title: str | None = None,
) -> Path:
    """Plot one training run: success and behaviors per episode with a moving average.

    Args:
        records: one per episode, in order; objects or mappings with ``success`` and
            ``behaviors`` (e.g. :class:`~wrra.bench.results.EpisodeRow`).
        path: the PNG to write (atomically).
        window: the moving-average window in episodes.
        title: an optional figure title.
    """
    from matplotlib.figure import Figure

    if len(records) == 0:
        raise ConfigError("plot_learning_curve: no records")
    success = np.array([_field(r, "success", i) for i, r in enumerate(records)])
    behaviors = np.array([_field(r, "behaviors", i) for i, r in enumerate(records)])
    episodes = np.arange(1, len(records) + 1)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for ax, values, label in ((top, success, "success"), (bottom, behaviors, "behaviors")):
        ax.plot(episodes, values, ".", color="0.6", markersize=3, label="per episode")
        ax.plot(episodes, moving_average(values, window), color="C0", label=f"mean of {window}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    top.set_ylim(-0.05, 1.05)
    top.legend(fontsize=8, loc="lower right")
    bottom.set_xlabel("episode")
    if title:
        fig.suptitle(title)
    return _save(fig, path)
