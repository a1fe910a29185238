"""The per-method summary of benchmark rows and its markdown table.

Seeds are the independent replicates: every interval is over seeds, and a seed's
value is the mean over its target houses. Transfer metrics follow Taylor & Stone
(2009) on a non-negative performance measure (success, or SPL):

- *first-episode success*: the absolute performance of each run's first episode(s);
- *jumpstart*: that first-episode performance minus the same learner's without
  transfer, paired by seed (only for a method with a no-transfer baseline);
- *target steps to threshold*: behavior steps on the target house until the moving
  performance reaches the threshold;
- *total steps to threshold*: target steps plus the method's source cost amortized
  over the target houses. Every target run of a seed starts from the same source
  training, so each of the ``H`` target houses is charged ``source steps / H``;
- *time-to-threshold ratio*: the baseline's target steps over the method's (means
  over seeds; > 1 means transfer needs fewer);
- *total-reward ratio*: performance summed over the episodes both runs of a
  (seed, house) pair have, transfer over baseline (> 1 means transfer gained more);
- *asymptotic*: mean performance of the last ``window`` episodes.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wrra.bench.metrics import (
    Estimate,
    asymptotic_performance,
    mean_ci,
    time_to_threshold,
    time_to_threshold_ratio,
    total_reward_ratio,
)
from wrra.bench.schema import EpisodeRow, ResultsFormatError
from wrra.files import atomic_write_text
from wrra.markdown import markdown_table

__all__ = [
    "MEASURES",
    "MethodSummary",
    "per_seed_means",
    "summarize",
    "summary_markdown",
    "write_summary_md",
]


@dataclass(frozen=True)
class MethodSummary:
    """Per-method results over the target phase; estimates are over seeds.

    Attributes:
        method: the method's name.
        seeds: the seeds the method ran with, sorted.
        houses: the target houses it ran on.
        episodes: target-phase episodes over all seeds and houses.
        success_rate: fraction of target episodes that succeeded.
        behaviors: behaviors per target episode.
        path_length: metres travelled per target episode (all episodes).
        spl: SPL per target episode.
        first_success: mean performance of the first ``first`` episodes of each run.
        jumpstart: ``first_success`` minus the baseline's on the same seed, or None.
        baseline: the same learner without transfer, or None.
        target_steps: behavior steps on the target until the threshold (∞ if some
            seed never reached it on every house).
        total_steps: ``target_steps`` plus the source steps amortized per target house.
        threshold_reached: how many seeds reached the threshold on every house.
        time_to_threshold_ratio: the baseline's mean target steps over this one's.
        total_reward_ratio: the performance summed over common episodes over the
            baseline's.
        asymptotic: mean performance of the last ``window`` episodes.
        source_behavior_steps: behaviors spent in the source phase per seed.
        source_ticks: physics ticks spent in the source phase per seed.
        measure, threshold, window, first: the settings the metrics used.
    """

    method: str
    seeds: tuple[int, ...]
    houses: int
    episodes: int
    success_rate: Estimate
    behaviors: Estimate
    path_length: Estimate
    spl: Estimate
    first_success: Estimate
    jumpstart: Estimate | None
    baseline: str | None
    target_steps: Estimate
    total_steps: Estimate
    threshold_reached: int
    time_to_threshold_ratio: float | None
    total_reward_ratio: float | None
    asymptotic: Estimate
    source_behavior_steps: Estimate
    source_ticks: Estimate
    measure: str = "success"
    threshold: float = 0.9
    window: int = 10
    first: int = 1


MEASURES: dict[str, Callable[[EpisodeRow], float]] = {
    "success": lambda r: float(r.success),
    "spl": lambda r: float(r.spl),
}

_RunKey = tuple[int, str]  # (seed, house)
_Runs = dict[_RunKey, list[EpisodeRow]]


def _runs(rows: Iterable[EpisodeRow]) -> _Runs:
    runs: _Runs = {}
    for row in rows:
        runs.setdefault((row.seed, row.house), []).append(row)
    for key, run in runs.items():
        run.sort(key=lambda r: r.episode)
        episodes = [r.episode for r in run]
        if len(set(episodes)) != len(episodes):
            raise ResultsFormatError(
                f"method {run[0].method!r}, seed {key[0]}, house {key[1]!r}, phase "
                f"{run[0].phase!r}: episode numbers repeat"
            )
    return runs


def per_seed_means(values: Mapping[tuple[int, str], float]) -> dict[int, float]:
    """Each seed's mean over its houses, from one value per (seed, house) run
    (infinite if any house is)."""
    grouped: dict[int, list[float]] = {}
    for (seed, _house), value in values.items():
        grouped.setdefault(seed, []).append(value)
    return {seed: float(np.mean(vs)) for seed, vs in sorted(grouped.items())}


@dataclass(frozen=True)
class _Method:
    """One method's runs and the per-seed values the comparisons need."""

    target: _Runs
    source: list[EpisodeRow]
    firsts: dict[int, float]
    target_steps: dict[int, float]


def _prepare(
    target: list[EpisodeRow], source: list[EpisodeRow], score, threshold, window, first
) -> _Method:
    runs = _runs(target)
    firsts = per_seed_means(
        {k: float(np.mean([score(r) for r in run[:first]])) for k, run in runs.items()}
    )
    steps = per_seed_means(
        {
            k: time_to_threshold(
                [r.behavior_steps for r in run], [score(r) for r in run], threshold, window
            )
            for k, run in runs.items()
        }
    )
    return _Method(runs, source, firsts, steps)


def summarize(
    rows: Iterable[EpisodeRow],
    threshold: float = 0.9,
    window: int = 10,
    first: int = 1,
    baselines: Mapping[str, str] | None = None,
    measure: str = "success",
    confidence: float = 0.95,
    source_of: Mapping[str, str] | None = None,
) -> list[MethodSummary]:
    """Summarise each method over its target-phase rows, in order of first appearance.

    Args:
        rows: result rows of any methods, seeds, houses and phases.
        threshold: the performance the moving average must reach.
        window: the moving-average window (episodes) of the threshold test, and the
            number of final episodes of the asymptotic performance.
        first: episodes at the start of each run averaged for the first-episode
            performance and the jumpstart.
        baselines: for each transfer method, the same learner without transfer (its
            jumpstart and ratios are against it). A baseline without rows gives None.
        measure: the performance measure, ``"success"`` or ``"spl"``.
        confidence: the level of every interval over seeds.
        source_of: for a method whose source run another method's rows hold (a
            zero-shot method on its transfer method's training), that method: its
            source steps count for both.

    Raises:
        ResultsFormatError: a run repeats an episode number.
        ValueError: an unknown measure.
    """
    if measure not in MEASURES:
        raise ValueError(f"summarize: unknown measure {measure!r} (expected success or spl)")
    score = MEASURES[measure]
    by_method: dict[str, dict[str, list[EpisodeRow]]] = {}
    for row in rows:
        if not isinstance(row, EpisodeRow):
            raise TypeError(f"summarize: got a {type(row).__name__}, not an EpisodeRow")
        by_method.setdefault(row.method, {"source": [], "target": []})[row.phase].append(row)
    source_of = dict(source_of or {})

    def source_rows(method: str) -> list[EpisodeRow]:
        owner = by_method.get(source_of.get(method, method))
        return owner["source"] if owner else []

    prepared = {
        m: _prepare(p["target"], source_rows(m), score, threshold, window, first)
        for m, p in by_method.items()
        if p["target"]
    }
    baselines = dict(baselines or {})
    settings = dict(measure=measure, threshold=threshold, window=window, first=first)
    out = []
    for method, data in prepared.items():
        base_name = baselines.get(method)
        base = prepared.get(base_name) if base_name else None
        out.append(
            _summarize_method(
                method, data, base_name if base else None, base, score, confidence, settings
            )
        )
    return out


def _total_reward(data: _Method, base: _Method, score) -> float:
    totals = [0.0, 0.0]
    for key, run in data.target.items():
        other = base.target.get(key)
        if other is None:
            continue
        n = min(len(run), len(other))
        totals[0] += sum(score(r) for r in run[:n])
        totals[1] += sum(score(r) for r in other[:n])
    return total_reward_ratio(*totals)


def _summarize_method(
    method: str,
    data: _Method,
    base_name: str | None,
    base: _Method | None,
    score,
    confidence: float,
    settings: dict,
) -> MethodSummary:
    target = [r for run in data.target.values() for r in run]
    seeds = tuple(sorted(data.firsts))
    houses = len({house for _, house in data.target})

    def over_seeds(per_seed: Mapping[int, float]) -> Estimate:
        return mean_ci([per_seed[s] for s in seeds], confidence)

    def episode_mean(attr: str) -> Estimate:
        means = {
            k: float(np.mean([getattr(r, attr) for r in run])) for k, run in data.target.items()
        }
        return over_seeds(per_seed_means(means))

    source_steps = {s: 0.0 for s in seeds}
    source_ticks = {s: 0.0 for s in seeds}
    for row in data.source:
        if row.seed in source_steps:
            source_steps[row.seed] += row.behaviors
            source_ticks[row.seed] += row.ticks
    total_steps = {s: data.target_steps[s] + source_steps[s] / houses for s in seeds}
    jump = ttt = reward = None
    if base is not None:
        shared = [s for s in seeds if s in base.firsts]
        if shared:
            jump = mean_ci([data.firsts[s] - base.firsts[s] for s in shared], confidence)
        ttt = time_to_threshold_ratio(
            float(np.mean(list(base.target_steps.values()))),
            float(np.mean(list(data.target_steps.values()))),
        )
        reward = _total_reward(data, base, score)
    asymptote = per_seed_means(
        {
            k: asymptotic_performance([score(r) for r in run], settings["window"])
            for k, run in data.target.items()
        }
    )
    return MethodSummary(
        method=method,
        seeds=seeds,
        houses=houses,
        episodes=len(target),
        success_rate=episode_mean("success"),
        behaviors=episode_mean("behaviors"),
        path_length=episode_mean("path_length"),
        spl=episode_mean("spl"),
        first_success=over_seeds(data.firsts),
        jumpstart=jump,
        baseline=base_name,
        target_steps=over_seeds(data.target_steps),
        total_steps=over_seeds(total_steps),
        threshold_reached=sum(math.isfinite(v) for v in data.target_steps.values()),
        time_to_threshold_ratio=ttt,
        total_reward_ratio=reward,
        asymptotic=over_seeds(asymptote),
        source_behavior_steps=over_seeds(source_steps),
        source_ticks=over_seeds(source_ticks),
        **settings,
    )


# --- markdown -----------------------------------------------------------------------


def _ratio(value: float | None) -> str:
    if value is None or math.isnan(value):
        return "n/a" if value is not None else ""
    return "∞" if math.isinf(value) else f"{value:.2f}"


def _steps(estimate: Estimate, summary: MethodSummary) -> str:
    text = estimate.format(0)
    if summary.threshold_reached < len(summary.seeds):
        text += f" ({summary.threshold_reached}/{len(summary.seeds)} reached)"
    return text


def summary_markdown(summaries: Sequence[MethodSummary]) -> str:
    """The table (one row per method) and its legend, as markdown."""
    s0 = summaries[0] if summaries else None
    measure = s0.measure if s0 else "success"
    threshold = s0.threshold if s0 else 0.9
    window = s0.window if s0 else 10
    first = s0.first if s0 else 1
    level = f"{s0.success_rate.confidence:.0%}" if s0 else "95%"
    start = f"first-episode {measure}" if first == 1 else f"mean {measure} of the first {first}"
    header = [
        "method",
        "seeds",
        "success",
        "SPL",
        "behaviors",
        "path (m)",
        start,
        "jumpstart",
        f"target steps to {threshold:g}",
        f"total steps to {threshold:g}",
        "time-to-threshold ratio",
        "total-reward ratio",
        "asymptotic",
        "source steps",
    ]
    body = [
        [
            s.method,
            len(s.seeds),
            s.success_rate.format(),
            s.spl.format(),
            s.behaviors.format(1),
            s.path_length.format(1),
            s.first_success.format(),
            "" if s.jumpstart is None else s.jumpstart.format(),
            _steps(s.target_steps, s),
            _steps(s.total_steps, s),
            _ratio(s.time_to_threshold_ratio),
            _ratio(s.total_reward_ratio),
            s.asymptotic.format(),
            s.source_behavior_steps.format(0) if s.source_behavior_steps.mean else "",
        ]
        for s in summaries
    ]
    pairs = ", ".join(f"`{s.method}` − `{s.baseline}`" for s in summaries if s.baseline)
    legend = [
        f"Values are means over seeds ± the half-width of a {level} Student-t interval "
        "(no ± with one seed). Target-phase episodes only, except the source column.",
        "",
        "- success, SPL, behaviors, path: per target episode; SPL = S·ℓ/max(p, ℓ) with ℓ "
        "the oracle's path length.",
        f"- {start}: absolute, averaged over each run's start.",
        f"- jumpstart: the {start} of a transfer method minus that of the same learner "
        f"without transfer on the same seed ({pairs or 'no transfer method ran'}).",
        f"- target steps to {threshold:g}: behavior steps on the target house until the "
        f"mean {measure} of the last {window} episodes reached {threshold:g}; ∞ when a seed "
        "never did on some house.",
        "- total steps: target steps plus the method's source steps divided by the number "
        "of target houses (every target run of a seed starts from the same source "
        "training, so each house carries an equal share of its cost).",
        "- time-to-threshold ratio: target steps of the learner without transfer over "
        "those with it (> 1: transfer is faster; ∞: only transfer got there).",
        f"- total-reward ratio: {measure} summed over the episodes both runs of a seed and "
        "house have, with transfer over without (> 1: transfer gained more).",
        f"- asymptotic: mean {measure} of the last {window} episodes.",
        "- source steps: behavior steps spent on source houses per seed.",
    ]
    return markdown_table(header, body) + "\n\n" + "\n".join(legend) + "\n"


def write_summary_md(
    summaries: Sequence[MethodSummary],
    path: str | os.PathLike[str],
    title: str = "Transfer benchmark",
    extra: str = "",
) -> Path:
    """Write the summary table, its legend and ``extra`` markdown, atomically."""
    text = f"# {title}\n\n{summary_markdown(summaries)}"
    if extra:
        text += "\n" + extra.rstrip("\n") + "\n"
    return atomic_write_text(path, text)
