"""Per-family figures of a transfer benchmark: each method on each family of targets.

A benchmark over several target families (``--target-family eval stress large
grid``) pools them in its main table; this one splits them, with the figures the
transfer goals are stated in (DESIGN.md section 5):

- success and SPL over a run's first ``episodes`` episodes;
- first-episode success and SPL (zero-shot, for a method that learns on the target);
- success and SPL of the last ``late`` of those episodes (episodes 21–30 of 30);
- the worst success over consecutive, non-overlapping windows of ``window``
  episodes (1–5, 6–10, …): whether learning ever makes the robot worse than it
  started.

Every method is read over the same episodes 1..``episodes`` of each run: an SB3
agent learns for a budget of steps and runs more episodes, and its later ones do
not count here. Success, SPL, first-episode success and the late ones are means over
seeds of each seed's mean over houses, ± a Student-t half-width (scipy.stats); the
worst window is the minimum over windows of the mean over all runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from wrra.bench.metrics import Estimate, mean_ci
from wrra.bench.schema import EpisodeRow
from wrra.bench.summary import per_seed_means
from wrra.markdown import markdown_table

__all__ = ["FamilyFigures", "family_figures", "family_markdown", "family_of"]


def family_of(house: str, families: Sequence[str]) -> str:
    """The family of a generated house named ``"<family>-<index>"``; any other house
    (a user's own layout file) is a group of its own, under its name.

    >>> family_of("large-3", ("eval", "large")), family_of("ranch", ("eval",))
    ('large', 'ranch')
    """
    family, _, index = house.rpartition("-")
    return family if family in families and index.isdigit() else house


@dataclass(frozen=True)
class FamilyFigures:
    """One method on one family of target houses (see the module docstring)."""

    method: str
    family: str
    houses: int
    success: Estimate
    spl: Estimate
    first_success: Estimate
    first_spl: Estimate
    late_success: Estimate
    late_spl: Estimate
    worst_window_success: float
    late: tuple[int, int]
    """The late episodes, 1-based and inclusive."""


def _over_seeds(
    runs: dict[tuple[int, str], list[EpisodeRow]],
    value: Callable[[list[EpisodeRow]], float],
    confidence: float,
) -> Estimate:
    """Mean over seeds of each seed's mean over its houses; a run without the
    value (``nan``: e.g. no first episode) is left out."""
    values = {k: v for k, run in runs.items() if not math.isnan(v := value(run))}
    if not values:
        return Estimate(math.nan, math.nan, 0, confidence)
    return mean_ci(list(per_seed_means(values).values()), confidence)


def _mean(rows: Sequence[EpisodeRow], attr: str) -> float:
    return float(np.mean([float(getattr(r, attr)) for r in rows])) if rows else math.nan


def _first(attr: str) -> Callable[[Sequence[EpisodeRow]], float]:
    def first(run: Sequence[EpisodeRow]) -> float:
        return float(getattr(run[0], attr)) if run[0].episode == 0 else math.nan

    return first


def _worst_window(runs: Iterable[list[EpisodeRow]], episodes: int, window: int) -> float:
    runs = list(runs)
    means = []
    for start in range(0, episodes - window + 1, window):
        # By episode number, not position: a run missing an episode keeps its windows.
        values = [
            float(r.success) for run in runs for r in run if start <= r.episode < start + window
        ]
        if values:
            means.append(float(np.mean(values)))
    return min(means) if means else math.nan


def family_figures(
    rows: Iterable[EpisodeRow],
    group_of: Callable[[str], str],
    episodes: int,
    window: int = 5,
    late: int = 10,
    confidence: float = 0.95,
) -> list[FamilyFigures]:
    """The figures of each (method, family) over the target rows, in order of first
    appearance of the method, then of the family.

    Args:
        rows: result rows (source rows are left out).
        group_of: the family of a house name (e.g. :func:`family_of`).
        episodes: the episodes of each run read (the tabular methods' target episodes).
        window: the success windows' length.
        late: how many final episodes of the ``episodes`` the late success and SPL
            are over.
        confidence: the level of the intervals over seeds.

    Raises:
        ValueError: ``episodes``, ``window`` or ``late`` below 1.
    """
    for name, v in (("episodes", episodes), ("window", window), ("late", late)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"family_figures: {name} must be an int >= 1, got {v!r}")
    late = min(late, episodes)

    def _late(run: list[EpisodeRow]) -> list[EpisodeRow]:
        return [r for r in run if r.episode >= episodes - late]

    grouped: dict[tuple[str, str], dict[tuple[int, str], list[EpisodeRow]]] = {}
    for row in rows:
        if row.phase != "target" or not 0 <= row.episode < episodes:
            continue
        key = (row.method, group_of(row.house))
        grouped.setdefault(key, {}).setdefault((row.seed, row.house), []).append(row)
    methods = list(dict.fromkeys(m for m, _ in grouped))
    out = []
    for method in methods:
        for (m, family), runs in grouped.items():
            if m != method:
                continue
            for run in runs.values():
                run.sort(key=lambda r: r.episode)
            out.append(
                FamilyFigures(
                    method=method,
                    family=family,
                    houses=len({house for _, house in runs}),
                    success=_over_seeds(runs, lambda run: _mean(run, "success"), confidence),
                    spl=_over_seeds(runs, lambda run: _mean(run, "spl"), confidence),
                    first_success=_over_seeds(runs, _first("success"), confidence),
                    first_spl=_over_seeds(runs, _first("spl"), confidence),
                    late_success=_over_seeds(
                        runs, lambda run: _mean(_late(run), "success"), confidence
                    ),
                    late_spl=_over_seeds(runs, lambda run: _mean(_late(run), "spl"), confidence),
                    worst_window_success=_worst_window(runs.values(), episodes, window),
                    late=(episodes - late + 1, episodes),
                )
            )
    return out


def family_markdown(figures: Sequence[FamilyFigures], window: int = 5) -> str:
    """A table, one row per (method, family), grouped by family, with its legend."""
    if not figures:
        return ""
    lo, hi = figures[0].late
    families = list(dict.fromkeys(f.family for f in figures))
    header = [
        "family",
        "method",
        "houses",
        "success",
        "SPL",
        "first-episode success / SPL",
        f"success, episodes {lo}–{hi}",
        f"SPL, episodes {lo}–{hi}",
        f"worst {window}-episode success",
    ]
    body = [
        [
            f.family,
            f.method,
            f.houses,
            f.success.format(),
            f.spl.format(),
            f"{f.first_success.format()} / {f.first_spl.format()}",
            f.late_success.format(),
            f.late_spl.format(),
            "n/a" if math.isnan(f.worst_window_success) else f"{f.worst_window_success:.2f}",
        ]
        for family in families
        for f in figures
        if f.family == family
    ]
    level = f"{figures[0].success.confidence:.0%}"
    legend = (
        f"Episodes 1–{hi} of each run, for every method (an SB3 agent's later episodes "
        "are left out). Means over seeds of each seed's mean over the family's houses, ± "
        f"the half-width of a {level} Student-t interval; the worst window is the lowest mean "
        f"success over all runs in episodes 1–{window}, {window + 1}–{2 * window}, …"
    )
    return markdown_table(header, body) + "\n\n" + legend + "\n"
