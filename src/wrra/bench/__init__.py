"""Benchmark harness: result rows and files, transfer metrics, plots and parallel runs.

Importing it costs numpy only; matplotlib, joblib, tqdm and Ray are imported by the
functions that use them.
"""

from __future__ import annotations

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
    student_t_quantile,
    time_to_threshold,
    transfer_ratio,
)
from wrra.bench.plots import CurveBand, curve_bands, plot_curves, plot_learning_curve
from wrra.bench.results import (
    COLUMNS,
    PHASES,
    EpisodeRow,
    MethodSummary,
    ResultsFormatError,
    read_rows,
    summarize,
    write_csv,
    write_json,
    write_results,
    write_summary_md,
)
from wrra.bench.runner import (
    BACKENDS,
    MissingExtraError,
    TaskResult,
    collect_rows,
    failures,
    run_tasks,
)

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
    "student_t_quantile",
    "summarize",
    "time_to_threshold",
    "transfer_ratio",
    "write_csv",
    "write_json",
    "write_results",
    "write_summary_md",
]
