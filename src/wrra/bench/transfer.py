"""Run the whole transfer benchmark and write its result files.

Writes ``results.csv`` and ``results.json`` (one row per method, seed, house and
episode), ``summary.md`` (per-method table with 95% intervals over seeds, the goals'
ratios and the cost split between agents and harness), ``curves.png`` and, when runs
failed, ``failures.txt`` (each failed task with its seed and error; the other runs are
still written).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from wrra.bench.protocol import SB3_METHODS, TRANSFER_METHOD, TransferProtocol, make_tasks, run_task
from wrra.bench.results import MethodSummary, summarize, write_results, write_summary_md
from wrra.bench.runner import TaskResult, collect_rows, failures, run_tasks

__all__ = ["TransferReport", "run_transfer_benchmark"]


@dataclass(frozen=True, slots=True)
class TransferReport:
    """What a benchmark run produced."""

    out_dir: Path
    summaries: tuple[MethodSummary, ...]
    failed: tuple[TaskResult, ...]
    agent_seconds: float
    """Wall time summed over all runs (the agents and their envs)."""
    harness_seconds: float
    """Wall time of the result files, the summary and the plots."""
    elapsed_seconds: float

    def summary(self, method: str) -> MethodSummary | None:
        return next((s for s in self.summaries if s.method == method), None)


def _goal_lines(report_summaries: list[MethodSummary], sb3_steps: int) -> list[str]:
    by = {s.method: s for s in report_summaries}
    lines = ["", "## Goals", ""]
    transfer = by.get(TRANSFER_METHOD)
    sb3 = [by[m] for m in SB3_METHODS if m in by]
    if transfer is not None and sb3:
        best = min(sb3, key=lambda s: s.steps_to_threshold.mean)
        t_steps = transfer.steps_to_threshold.mean
        b_steps = best.steps_to_threshold.mean
        if math.isinf(t_steps):
            ratio = "n/a (the transferred policy did not reach the threshold)"
        elif math.isinf(b_steps):
            # Never reached: each run's whole budget is a lower bound on its steps.
            ratio = (
                f"> {sb3_steps / t_steps:.1f} (no SB3 agent reached the threshold within "
                f"its {sb3_steps} steps per house)"
            )
        else:
            ratio = f"{b_steps / t_steps:.1f}"
        lines.append(
            f"- behavior steps to the threshold, best SB3 agent ({best.method}) / "
            f"transferred policy: {ratio}"
        )
    paper = by.get("paper-policy")
    if transfer is not None:
        lines.append(f"- SPL of the transferred policy: {transfer.spl.format()}")
        if paper is not None:
            lines.append(f"- SPL of the paper's hand-written policy: {paper.spl.format()}")
        lines.append(f"- jumpstart (first-episode success): {transfer.jumpstart.format()}")
    return lines


def run_transfer_benchmark(
    protocol: TransferProtocol,
    out_dir: str | Path,
    jobs: int = 1,
    backend: str = "loky",
    progress: bool = True,
    address: str | None = None,
) -> TransferReport:
    """Run ``protocol`` and write its result files into ``out_dir``."""
    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    first, second = make_tasks(protocol, out / "policies")
    results = run_tasks(
        run_task, first, jobs=jobs, backend=backend, progress=progress, address=address
    )
    if second:
        # Target runs of the transfer method need their seed's source policy.
        ok_seeds = {r.task.seed for r in results if r.ok and r.task.phase == "source"}
        runnable = [t for t in second if t.seed in ok_seeds]
        skipped = [
            TaskResult(t, (), f"SourceFailed: no source policy for seed {t.seed}")
            for t in second
            if t.seed not in ok_seeds
        ]
        results += run_tasks(
            run_task, runnable, jobs=jobs, backend=backend, progress=progress, address=address
        )
        results += skipped
    agent_seconds = sum(r.wall_time for r in results)
    t_write = time.perf_counter()
    rows = collect_rows(results)
    failed = tuple(failures(results))
    timing = {"agent_seconds": agent_seconds}
    write_results(rows, out, settings={**protocol.to_dict(), **timing})
    summaries = summarize(rows, threshold=protocol.threshold, window=protocol.window, first=1)
    write_summary_md(summaries, out / "summary.md", title="Transfer benchmark")
    from wrra.bench.plots import plot_curves

    if rows:
        plot_curves(rows, out / "curves.png", x="behavior_steps", window=protocol.window)
    if failed:
        text = "\n\n".join(f"{r.describe()}\n{r.traceback or ''}" for r in failed)
        (out / "failures.txt").write_text(text + "\n", encoding="utf-8")
    elapsed = time.perf_counter() - start
    harness = time.perf_counter() - t_write
    # Dispatch overhead and idle workers: the wall clock the runs did not fill.
    idle = max(0.0, (elapsed - harness) * min(max(1, jobs), max(1, len(results))) - agent_seconds)
    lines = _goal_lines(summaries, protocol.sb3_steps)
    lines += [
        "",
        "## Cost",
        "",
        f"- runs: {len(results)} ({len(failed)} failed)",
        f"- agents and their envs (summed over runs): {agent_seconds:.1f} s",
        f"- harness (result files, summary, plots): {harness:.1f} s",
        f"- dispatch and idle workers (worker-seconds not spent in runs): {idle:.1f} s",
        f"- wall clock: {elapsed:.1f} s with {jobs} job(s), backend {backend}",
    ]
    with open(out / "summary.md", "a", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    return TransferReport(out, tuple(summaries), failed, agent_seconds, harness, elapsed)
