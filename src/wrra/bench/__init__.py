"""Benchmark harness: result rows and files, transfer metrics, plots and parallel runs.

- :mod:`wrra.bench.schema`: the result row, validated once on construction;
- :mod:`wrra.bench.files`: rows to and from CSV and JSON;
- :mod:`wrra.bench.summary`: the per-method summary and its markdown table;
- :mod:`wrra.bench.metrics`: Taylor & Stone's transfer metrics, SPL, intervals;
- :mod:`wrra.bench.plots`: learning curves in small multiples;
- :mod:`wrra.bench.runner`: independent runs on local workers or Ray;
- :mod:`wrra.bench.protocol` and :mod:`wrra.bench.transfer`: the transfer benchmark.

Importing this package costs numpy and scipy; matplotlib, tqdm and Ray are imported
by the functions that use them.
"""

from __future__ import annotations

from wrra.bench.files import read_rows, write_csv, write_json, write_results
from wrra.bench.metrics import (
    Estimate,
    MetricInputError,
    area_under_curve,
    asymptotic_performance,
    jumpstart,
    mean_ci,
    moving_average,
    normalized_area_under_curve,
    spl,
    time_to_threshold,
    time_to_threshold_ratio,
    total_reward_ratio,
)
from wrra.bench.plots import CurveBand, curve_bands, plot_curves, plot_learning_curve
from wrra.bench.runner import (
    BACKENDS,
    MissingExtraError,
    TaskResult,
    collect_rows,
    failures,
    run_tasks,
)
from wrra.bench.schema import COLUMNS, PHASES, EpisodeRow, ResultsFormatError
from wrra.bench.summary import MethodSummary, summarize, write_summary_md

__all__ = [
    "BACKENDS",
    "COLUMNS",
    "PHASES",
    "CurveBand",
    "EpisodeRow",
    "Estimate",
    "MethodSummary",
    "MetricInputError",
    "MissingExtraError",
    "ResultsFormatError",
    "TaskResult",
    "area_under_curve",
    "asymptotic_performance",
    "collect_rows",
    "curve_bands",
    "failures",
    "jumpstart",
    "mean_ci",
    "moving_average",
    "normalized_area_under_curve",
    "plot_curves",
    "plot_learning_curve",
    "read_rows",
    "run_tasks",
    "spl",
    "summarize",
    "time_to_threshold",
    "time_to_threshold_ratio",
    "total_reward_ratio",
    "write_csv",
    "write_json",
    "write_results",
    "write_summary_md",
]
