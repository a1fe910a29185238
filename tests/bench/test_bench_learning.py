"""The learning benchmark: its criterion on hand-made curves, and a tiny real run."""

from __future__ import annotations

import math

from wrra.bench.learning import run_learning_benchmark, steps_to_criterion
from wrra.bench.schema import EpisodeRow


def _rows(successes, behaviors):
    rows, steps = [], 0
    for i, (s, b) in enumerate(zip(successes, behaviors, strict=True)):
        steps += b
        rows.append(
            EpisodeRow("m", 0, "h", i, bool(s), b, 0, 1.0, 1.0, float(s), 0.0, steps, "target", 0)
        )
    return rows


def test_criterion_needs_both_success_and_few_behaviors():
    # Window 2: episodes (3, 4) are the first pair with both successes and a mean of
    # behaviors (5 + 5) / 2 = 5 <= 1.2 * 4.5 = 5.4.
    rows = _rows([1, 0, 1, 1, 1], [10, 9, 5, 5, 5])
    episodes, steps = steps_to_criterion(rows, 4.5, success=1.0, slack=0.2, window=2)
    assert episodes == 4 and steps == 10 + 9 + 5 + 5
    # Never fast enough: infinite.
    slow = _rows([1, 1, 1], [9, 9, 9])
    assert steps_to_criterion(slow, 4.5, 1.0, 0.2, 2) == (math.inf, math.inf)
    assert steps_to_criterion(rows[:1], 4.5, 1.0, 0.2, 2) == (math.inf, math.inf)


def test_tiny_learning_benchmark_reports_every_part():
    report = run_learning_benchmark(
        seeds=1,
        paper_episodes=3,
        target_houses=1,
        target_episodes=2,
        source_episodes=2,
        source_houses=2,
        jobs=1,
        backend="serial",
        progress=False,
    )
    text = str(report)
    assert "## Paper house" in text and "## Transfer" in text and "## Learner cost" in text
    assert report.figures["failed_runs"] == 0
    assert report.figures["paper"]["oracle_behaviors"] == 4.0  # the case-study route
    assert 0.0 <= report.figures["jumpstart"]["rate"] <= 1.0
    assert report.figures["cost"]["steps"] > 0
