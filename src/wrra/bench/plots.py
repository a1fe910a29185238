"""Learning-curve plots: methods compared over seeds, and a single training run.

matplotlib is imported inside the drawing functions and used through its Agg canvas
(no pyplot, so a caller's interactive backend is left alone); computing the curves
(:func:`curve_bands`) needs only numpy.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wrra.bench.metrics import moving_average, t_half_width
from wrra.bench.schema import EpisodeRow
from wrra.errors import ConfigError
from wrra.files import atomic_write_bytes

__all__ = ["CurveBand", "choose_xscale", "curve_bands", "plot_curves", "plot_learning_curve"]

_NUMERIC = ("success", "behaviors", "ticks", "path_length", "spl", "return", "wall_time")
_X_AXES = {
    "behavior_steps": "target behavior steps",
    "total_steps": "total behavior steps (source share included)",
    "episode": "episode",
}
_LABELS = {
    "success": "success rate",
    "spl": "SPL",
    "behaviors": "behaviors per episode",
    "ticks": "physics ticks per episode",
    "path_length": "path length (m)",
    "return": "return",
    "wall_time": "wall time per episode (s)",
}
#: Orders of magnitude between the shortest and the longest curve that switch to log x.
LOG_X_SPREAD = 20.0


@dataclass(frozen=True)
class CurveBand:
    """One method's mean curve over seeds, per episode index, with its confidence band.

    Attributes:
        method: the method's name.
        x: mean over seeds of the x value at each episode index.
        mean: mean over seeds of the (smoothed) metric at each episode index.
        low: lower edge of the band (``nan`` with fewer than two seeds).
        high: upper edge of the band.
        n: seeds behind each point (the same at every point).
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
    phase: str = "target",
    confidence: float = 0.95,
    offsets: Mapping[tuple[str, int], float] | None = None,
) -> list[CurveBand]:
    """Mean learning curves with Student-t bands over seeds, one per method.

    Runs are aligned by episode index, not by step: point ``i`` is every run's
    episode ``i`` (a seed's value is the mean over its houses), and a method's curve
    stops at its shortest run. Every point is therefore over the same runs, so runs
    that end early or run long bias no point, and a fixed policy plots flat. Its x is
    the mean over seeds of the cumulative cost at that episode. Each run is first
    smoothed with a trailing moving average of ``window`` episodes.

    Args:
        x: ``"behavior_steps"`` (target steps), ``"total_steps"`` (target steps plus
            ``offsets[(method, seed)]``, the seed's amortized source cost) or
            ``"episode"``.
        offsets: the source cost per (method, seed) added for ``"total_steps"``.

    Raises:
        ConfigError: an unknown x axis or metric.
    """
    if x not in _X_AXES:
        raise ConfigError(f"curve_bands: x must be one of {', '.join(_X_AXES)}, got {x!r}")
    if metric not in _NUMERIC:
        raise ConfigError(
            f"curve_bands: metric must be one of {', '.join(_NUMERIC)}, got {metric!r}"
        )
    offsets = dict(offsets or {})
    runs: dict[str, dict[tuple[int, str], list[EpisodeRow]]] = {}
    for row in rows:
        if row.phase == phase:
            runs.setdefault(row.method, {}).setdefault((row.seed, row.house), []).append(row)
    bands = []
    for method, method_runs in runs.items():
        length = min(len(run) for run in method_runs.values())
        per_seed: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
        for (seed, _house), run in method_runs.items():
            run.sort(key=lambda r: r.episode)
            if x == "episode":
                xs = np.arange(1, length + 1, dtype=float)
            else:
                xs = np.array([r.behavior_steps for r in run[:length]], dtype=float)
                if x == "total_steps":
                    xs = xs + offsets.get((method, seed), 0.0)
            ys = moving_average([_value(r, metric) for r in run], window)[:length]
            per_seed.setdefault(seed, []).append((xs, ys))
        seed_x = np.array(
            [np.mean([c[0] for c in cs], axis=0) for _, cs in sorted(per_seed.items())]
        )
        seed_y = np.array(
            [np.mean([c[1] for c in cs], axis=0) for _, cs in sorted(per_seed.items())]
        )
        n = np.full(length, seed_y.shape[0])
        mean = seed_y.mean(axis=0)
        sd = seed_y.std(axis=0, ddof=1) if seed_y.shape[0] > 1 else np.full(length, np.nan)
        half = t_half_width(sd, n, confidence)
        bands.append(CurveBand(method, seed_x.mean(axis=0), mean, mean - half, mean + half, n))
    return bands


def _save(fig: Any, path: str | os.PathLike[str]) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_bytes(path, buf.getvalue())


def choose_xscale(bands: Iterable[CurveBand]) -> str:
    """``"log"`` when the curves' last x values differ by more than :data:`LOG_X_SPREAD`
    times (budgets of different orders of magnitude), else ``"linear"``."""
    ends = [float(b.x[-1]) for b in bands if b.x.size and b.x[-1] > 0]
    if ends and max(ends) / min(ends) > LOG_X_SPREAD:
        return "log"
    return "linear"


def plot_curves(
    rows: Iterable[EpisodeRow],
    path: str | os.PathLike[str],
    x: str = "behavior_steps",
    metrics: Sequence[str] = ("success", "spl"),
    window: int = 1,
    phase: str = "target",
    families: Mapping[str, Sequence[str]] | None = None,
    references: Sequence[str] = ("oracle", "paper-policy"),
    offsets: Mapping[tuple[str, int], float] | None = None,
    title: str | None = None,
    xscale: str = "auto",
) -> Path:
    """Small multiples: one column per method family, one row per metric, to a PNG.

    Each panel draws its family's methods with their 95% bands, and the
    ``references`` (the oracle and the paper's policy) as dashed horizontal lines at
    their mean, so every family is read against the same yardsticks. Methods in no
    family get a panel of their own (``"other"``). See :func:`curve_bands` for how runs
    are combined.
    ``xscale="auto"`` picks log x when budgets differ by orders of magnitude
    (:func:`choose_xscale`). The PNG is written atomically.

    Raises:
        ConfigError: no rows of ``phase``, an unknown x axis, metric or scale.
    """
    from matplotlib.figure import Figure

    rows = list(rows)
    if not any(r.phase == phase for r in rows):
        raise ConfigError(f"plot_curves: no rows of phase {phase!r} to plot")
    metrics = tuple(metrics)
    if not metrics:
        raise ConfigError("plot_curves: metrics is empty")
    if xscale not in ("auto", "linear", "log"):
        raise ConfigError(f"plot_curves: xscale must be auto, linear or log, got {xscale!r}")
    all_bands = {m: curve_bands(rows, x, m, window, phase, offsets=offsets) for m in metrics}
    present = [b.method for b in all_bands[metrics[0]]]
    panels = _panels(present, families, references)
    if xscale == "auto":
        xscale = choose_xscale(all_bands[metrics[0]])
    fig = Figure(figsize=(3.6 * len(panels), 3.0 * len(metrics) + 0.6), layout="constrained")
    grid = fig.subplots(len(metrics), len(panels), squeeze=False, sharey="row", sharex=True)
    # No grey (C7): grey is for the reference lines.
    palette = [f"C{i}" for i in range(10) if i != 7]
    colors = {m: palette[i % len(palette)] for i, m in enumerate(present)}
    for r, metric in enumerate(metrics):
        by_method = {b.method: b for b in all_bands[metric]}
        for c, (family, methods) in enumerate(panels):
            ax = grid[r][c]
            for ref in references:
                if ref in by_method and ref not in methods:
                    # A fixed policy's curve is flat: its mean spans the whole panel.
                    level = float(np.mean(by_method[ref].mean))
                    shade = "0.3" if ref == references[0] else "0.6"
                    ax.axhline(level, linestyle="--", color=shade, linewidth=1.0, label=ref)
            for method in methods:
                band = by_method[method]
                ax.plot(band.x, band.mean, color=colors[method], label=method, linewidth=1.6)
                ax.fill_between(
                    band.x, band.low, band.high, color=colors[method], alpha=0.2, linewidth=0
                )
            ax.set_xscale(xscale)
            if metric in ("success", "spl"):
                ax.set_ylim(-0.02, 1.02)
            ax.grid(True, alpha=0.3)
            if r == 0:
                ax.set_title(family, fontsize=10)
                ax.legend(fontsize=7, loc="lower right")
            if c == 0:
                ax.set_ylabel(_LABELS[metric])
            if r == len(metrics) - 1:
                ax.set_xlabel(_X_AXES[x], fontsize=8)
    smooth = f"; moving average of {window} episodes" if window > 1 else ""
    seeds = sorted({r.seed for r in rows if r.phase == phase})
    fig.suptitle(
        (title + "\n" if title else "")
        + f"{phase} phase, mean over {len(seeds)} seeds with 95% Student-t bands{smooth}",
        fontsize=9,
    )
    return _save(fig, path)


def _panels(
    present: Sequence[str],
    families: Mapping[str, Sequence[str]] | None,
    references: Sequence[str],
) -> list[tuple[str, tuple[str, ...]]]:
    panels = []
    placed = set()
    for family, methods in (families or {}).items():
        chosen = tuple(m for m in methods if m in present)
        if chosen:
            panels.append((family, chosen))
            placed.update(chosen)
    rest = tuple(m for m in present if m not in placed and m not in references)
    if rest or not panels:
        panels.append(("other", rest or tuple(present)))
    return panels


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
            ``behaviors`` (e.g. :class:`~wrra.bench.schema.EpisodeRow`).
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
