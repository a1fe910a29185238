"""Run the whole transfer benchmark and write its result files.

Writes into ``out_dir``:

- ``runs/<run>.json``: each run's rows, written atomically as soon as the run ends,
  so an interrupted benchmark keeps every finished run and ``resume=True`` reuses it;
- ``results.csv`` and ``results.json``: all rows (one per method, seed, house and
  episode);
- ``summary.md``: the per-method table with 95% intervals over seeds, the goals'
  ratios on target and on total steps, the cost split between agents and harness,
  each method's cost in behavior steps and CPU seconds, and (for a smaller protocol)
  the projected cost of the full benchmark at the measured costs;
- ``curves.png`` (against target steps) and ``curves_total.png`` (against total
  steps, each target run carrying its share of the source cost);
- ``failures.txt`` when runs failed (each failed task with its error; the other runs
  are still written).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from wrra.bench.cost import cost_by_method, cost_markdown, project_cost
from wrra.bench.families import family_figures, family_markdown, family_of
from wrra.bench.files import json_text, read_results_json, write_results
from wrra.bench.plots import plot_curves
from wrra.bench.protocol import (
    BASELINE_OF,
    METHOD_FAMILIES,
    METHODS,
    SB3_METHODS,
    SB3_TRANSFER_METHODS,
    SB3_ZERO_SHOT_METHODS,
    SOURCE_OF,
    TRANSFER_METHOD,
    ZERO_SHOT_OF,
    RunTask,
    TransferProtocol,
    make_rounds,
    released_by,
    run_task,
    source_outputs,
)
from wrra.bench.runner import TaskResult, collect_rows, failures, run_tasks
from wrra.bench.schema import EpisodeRow, ResultsFormatError
from wrra.bench.summary import MethodSummary, summarize, write_summary_md
from wrra.errors import ConfigError
from wrra.files import atomic_write_bytes, atomic_write_text

__all__ = ["TransferReport", "run_inputs", "run_transfer_benchmark"]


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
    reused: int = 0
    """Runs taken from an earlier, interrupted benchmark in the same folder."""

    def summary(self, method: str) -> MethodSummary | None:
        return next((s for s in self.summaries if s.method == method), None)


# --- per-run files and resuming ------------------------------------------------------


def _plain(value: Any) -> Any:
    return json.loads(json.dumps(value, default=str))


def _run_path(out: Path, task: RunTask) -> Path:
    return out / "runs" / f"{task.key}.json"


def _save_run(out: Path, result: TaskResult) -> None:
    if not result.ok:
        return
    task = result.task
    settings = {
        "run": task.key,
        "budget": task.budget,
        "wall_time": result.wall_time,
        "cpu_time": result.cpu_time,
        "protocol": task.protocol.to_dict(),
    }
    atomic_write_text(_run_path(out, task), json_text(result.rows, settings))


#: Protocol settings that choose which runs exist, not what one run does.
_NOT_INPUTS = ("methods", "seeds")


def run_inputs(task: RunTask) -> dict[str, Any]:
    """The settings a run depends on: its protocol without the method list and the
    number of seeds (a run is one method and one seed, whatever the others are) and,
    except for a method on an SB3 source run (``*-transfer``, ``*-zero-shot``), without
    the SB3 source multiplier (no other method reads it)."""
    return _saved_inputs({"protocol": _plain(task.protocol.to_dict())}, task)


def _saved_inputs(settings: Mapping[str, Any], task: RunTask) -> dict[str, Any]:
    saved = dict(settings.get("protocol") or {})
    for name in _NOT_INPUTS:
        saved.pop(name, None)
    if SOURCE_OF.get(task.method) not in SB3_TRANSFER_METHODS:
        saved.pop("sb3_source_multiplier", None)
    return saved


def _read_run(folder: Path, task: RunTask) -> tuple[dict[str, Any], list[EpisodeRow]] | None:
    path = _run_path(folder, task)
    if not path.exists():
        return None
    try:
        return read_results_json(path)
    except ResultsFormatError:
        return None  # unreadable: run it again


def _as_result(task: RunTask, settings: Mapping[str, Any], rows: list[EpisodeRow]) -> TaskResult:
    return TaskResult(
        task,
        tuple(rows),
        wall_time=float(settings.get("wall_time", 0.0)),
        cpu_time=float(settings.get("cpu_time", 0.0)),
    )


def _reuse(out: Path, task: RunTask) -> TaskResult | None:
    """The finished run of ``task`` saved in ``out``, if it is the same run."""
    found = _read_run(out, task)
    if found is None:
        return None
    settings, rows = found
    inputs, saved = run_inputs(task), _saved_inputs(settings, task)
    if saved != inputs:
        changed = sorted(k for k in inputs.keys() | saved.keys() if saved.get(k) != inputs.get(k))
        raise ConfigError(
            f"resume: {_run_path(out, task)} was made with other settings "
            f"({', '.join(changed)} differ); use another folder, or run without resume "
            "to start afresh"
        )
    if settings.get("budget") != task.budget:
        return None
    if task.phase == "source" and not all(p.exists() for p in source_outputs(task)):
        return None
    return _as_result(task, settings, rows)


def _copy_from(folder: Path, out: Path, task: RunTask) -> TaskResult | None:
    """The finished run of ``task`` in another benchmark's ``folder``, copied into
    ``out`` (with a source run's outputs), if it has the same inputs and budget."""
    found = _read_run(folder, task)
    if found is None:
        return None
    settings, rows = found
    if _saved_inputs(settings, task) != run_inputs(task) or settings.get("budget") != task.budget:
        return None
    copies = []
    if task.phase == "source":
        mine = source_outputs(task)
        theirs = source_outputs(replace(task, policy_dir=str(folder / "policies")))
        if not all(p.exists() for p in theirs):
            return None
        copies = list(zip(theirs, mine, strict=True))
    for src, dst in copies:
        dst.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(dst, src.read_bytes())
    atomic_write_bytes(_run_path(out, task), _run_path(folder, task).read_bytes())
    return _as_result(task, settings, rows)


class _Schedule:
    """Every run of one benchmark, each released when the source run it needs ends.

    A run saved with the same inputs (``resume``, or in ``reuse_from``) is taken as it
    is, and releases what waits for it at once; a failed source run releases nothing,
    and the target runs that waited for it are reported failed, not run.
    """

    def __init__(
        self,
        protocol: TransferProtocol,
        policies: Path,
        out: Path,
        resume: bool,
        donor: Path | None,
    ) -> None:
        self.protocol, self.policies, self.out = protocol, policies, out
        self.resume, self.donor = resume, donor
        self.reused: list[TaskResult] = []
        self.skipped: list[TaskResult] = []

    def to_run(self, tasks: Sequence[RunTask]) -> list[RunTask]:
        """The tasks among ``tasks`` and what they release that must run."""
        todo, pending = [], list(tasks)
        while pending:
            task = pending.pop(0)
            old = _reuse(self.out, task) if self.resume else None
            if old is None and self.donor is not None:
                old = _copy_from(self.donor, self.out, task)
            if old is None:
                todo.append(task)
            else:
                self.reused.append(old)
                pending[:0] = self.released(old)
        return todo

    def released(self, result: TaskResult) -> list[RunTask]:
        """The runs that ``result``'s end lets start (none for a failed source run,
        whose waiting target runs are reported as failed)."""
        task = result.task
        steps = sum(row.behaviors for row in result.rows)
        waiting = released_by(self.protocol, self.policies, task, steps)
        if result.ok:
            return waiting
        while waiting:
            t = waiting.pop(0)
            if t.phase == "source":
                waiting += released_by(self.protocol, self.policies, t, 0)
            else:
                reason = f"SourceFailed: no source run for seed {t.seed}"
                self.skipped.append(TaskResult(t, (), reason))
        return []

    def follow_up(self, result: TaskResult) -> list[RunTask]:
        return self.to_run(self.released(result))


def _run_order(result: TaskResult) -> tuple[int, int, int, int]:
    """Source runs first, then by method, seed and house: the order of the result
    files, whatever order the runs ended in."""
    t = result.task
    return (t.phase != "source", METHODS.index(t.method), t.seed, t.house)


# --- the report ---------------------------------------------------------------------


def _ratio_text(numerator: float, denominator: float) -> str:
    if math.isinf(denominator):
        return "n/a (the transferred policy did not reach the threshold)"
    if math.isinf(numerator):
        return "∞ (it never reached the threshold)"
    return f"{numerator / denominator:.1f}"


def _best_by(steps: str):
    """Fewest steps first; among agents that never got there, the most seeds that did
    on some house, then the highest success rate."""

    def key(s: MethodSummary) -> tuple[float, int, float]:
        return (getattr(s, steps).mean, -s.threshold_reached, -s.success_rate.mean)

    return key


def _goal_lines(summaries: Sequence[MethodSummary], multiplier: float) -> list[str]:
    by = {s.method: s for s in summaries}
    lines = ["", "## Goals", ""]
    transfer = by.get(TRANSFER_METHOD)
    if transfer is None:
        return [*lines, "- two-level-transfer did not run: no goal to check."]
    sb3_transfer = [by[m] for m in SB3_TRANSFER_METHODS if m in by]
    sb3_any = sb3_transfer + [by[m] for m in (*SB3_METHODS, *SB3_ZERO_SHOT_METHODS) if m in by]
    if sb3_transfer:
        best = min(sb3_transfer, key=_best_by("target_steps"))
        lines.append(
            f"- target steps to {transfer.threshold:g}, best SB3 transfer agent "
            f"({best.method}, source budget ×{multiplier:g}) / two-level-transfer: "
            f"{_ratio_text(best.target_steps.mean, transfer.target_steps.mean)} "
            f"({best.target_steps.format(0)} against {transfer.target_steps.format(0)})"
        )
    if sb3_any:
        best = min(sb3_any, key=_best_by("total_steps"))
        lines.append(
            f"- total steps (source share included), best SB3 agent ({best.method}) / "
            f"two-level-transfer: {_ratio_text(best.total_steps.mean, transfer.total_steps.mean)}"
            f" ({best.total_steps.format(0)} against {transfer.total_steps.format(0)})"
        )
    lines.append(f"- SPL of the transferred policy: {transfer.spl.format()}")
    if "paper-policy" in by:
        lines.append(f"- SPL of the paper's hand-written policy: {by['paper-policy'].spl.format()}")
    zero = by.get("two-level-zero-shot")
    if zero is not None:
        lines.append(
            "- π_ab alone (two-level-zero-shot), success / SPL: "
            f"{zero.success_rate.format()} / {zero.spl.format()}"
        )
    lines.append(
        f"- first-episode success of two-level-transfer: {transfer.first_success.format()}"
    )
    if transfer.jumpstart is not None:
        lines.append(f"- jumpstart over {transfer.baseline}: {transfer.jumpstart.format()}")
    return lines


def _family_lines(rows: Sequence[EpisodeRow], protocol: TransferProtocol) -> list[str]:
    """The per-family table (:mod:`wrra.bench.families`), in the order of the methods."""
    figures = family_figures(
        rows,
        lambda house: family_of(house, protocol.target_families),
        episodes=protocol.target_episodes,
        window=protocol.window,
    )
    rank = {m: i for i, m in enumerate(METHODS)}
    families = {f: i for i, f in enumerate(protocol.target_families)}
    # Families in the protocol's order (a user's houses after them), then methods.
    figures.sort(
        key=lambda f: (families.get(f.family, len(families)), rank.get(f.method, len(rank)))
    )
    if not figures:
        return []
    return ["", "## Per family", "", family_markdown(figures, protocol.window)]


def _offsets(rows: Sequence[EpisodeRow], houses: int) -> dict[tuple[str, int], float]:
    """Each (method, seed)'s source steps divided over the target houses."""
    offsets: dict[tuple[str, int], float] = {}
    for row in rows:
        if row.phase == "source":
            key = (row.method, row.seed)
            offsets[key] = offsets.get(key, 0.0) + row.behaviors / houses
    # A zero-shot method carries its transfer method's source cost.
    for (method, seed), offset in list(offsets.items()):
        offsets.update({(z, seed): offset for z, src in ZERO_SHOT_OF.items() if src == method})
    return offsets


#: The full benchmark with ten times the SB3 source budget: the methods on an SB3
#: source run, since nothing else depends on the multiplier, and two-level transfer.
K10_METHODS = (
    TRANSFER_METHOD,
    *(m for m in METHODS if SOURCE_OF.get(m) in SB3_TRANSFER_METHODS),
)


def _cost_lines(results: Sequence[TaskResult], protocol: TransferProtocol, jobs: int) -> list[str]:
    """Each method's measured cost and, for a smaller protocol, the full benchmark's."""
    costs = cost_by_method(results)
    if not costs:
        return []
    lines = ["", "### Cost by method (measured)", "", cost_markdown(costs)]
    full = TransferProtocol()
    if replace(protocol, methods=full.methods, sb3_source_multiplier=1.0) == full:
        return lines  # the full benchmark itself
    # Per-step costs depend on the noise (realistic episodes cost more than ideal ones).
    basis = f'costs per step measured here, under "{protocol.world_preset}" noise'
    cores = max(2, jobs)
    for name, target in (
        ("K = 1", full),
        ("K = 10", replace(full, sb3_source_multiplier=10.0, methods=K10_METHODS)),
    ):
        p = project_cost(costs, target)
        lines += [
            "",
            f"### Projected cost of the full benchmark, {name} (at the {basis})",
            "",
            cost_markdown(p.rows),
            "",
            f"- {p.steps:,} behavior steps, {p.cpu_seconds:,.0f} CPU s: "
            f"{p.wall_seconds(cores) / 60:.0f} min on {cores} cores kept busy",
        ]
    return lines


def run_transfer_benchmark(
    protocol: TransferProtocol,
    out_dir: str | Path,
    jobs: int = 1,
    backend: str = "processes",
    progress: bool = True,
    address: str | None = None,
    resume: bool = False,
    retries: int = 2,
    reuse_from: str | Path | None = None,
) -> TransferReport:
    """Run ``protocol`` and write its result files into ``out_dir``.

    With ``resume`` the runs already saved in ``out_dir/runs`` with the same inputs
    (:func:`run_inputs`) are reused; without it they are replaced. With
    ``reuse_from`` (another benchmark's folder, only read) every run there with the
    same inputs and budget is copied into ``out_dir`` instead of run again: a K = 10
    benchmark after a K = 1 one re-runs only the SB3 ``*-transfer`` methods.

    Raises:
        ConfigError: ``resume`` and the saved runs were made with other settings, or
            ``reuse_from`` is ``out_dir`` or not a benchmark folder.
    """
    start = time.perf_counter()
    out = Path(out_dir)
    donor = None if reuse_from is None else Path(reuse_from)
    if donor is not None:
        if not (donor / "runs").is_dir():
            raise ConfigError(f"reuse_from: {donor} holds no runs/ folder of a benchmark")
        if donor.resolve() == out.resolve():
            raise ConfigError(f"reuse_from: {donor} is the output folder; use resume instead")
    (out / "runs").mkdir(parents=True, exist_ok=True)
    if not resume:
        for old in (out / "runs").glob("*.json"):
            old.unlink()
    kw = dict(
        jobs=jobs,
        backend=backend,
        progress=progress,
        address=address,
        retries=retries,
    )
    schedule = _Schedule(protocol, out / "policies", out, resume, donor)
    first = schedule.to_run(make_rounds(protocol, schedule.policies, 0))
    results = run_tasks(
        run_task,
        first,
        on_result=lambda r: _save_run(out, r),
        follow_up=schedule.follow_up,
        **kw,
    )
    reused = schedule.reused
    results = sorted([*results, *reused, *schedule.skipped], key=_run_order)
    reused_ids = {id(r) for r in reused}
    agent_seconds = sum(r.wall_time for r in results if id(r) not in reused_ids)
    t_write = time.perf_counter()
    rows = collect_rows(results)
    failed = tuple(failures(results))
    write_results(rows, out, settings={**protocol.to_dict(), "agent_seconds": agent_seconds})
    summaries = summarize(
        rows,
        threshold=protocol.threshold,
        window=protocol.window,
        first=1,
        baselines=BASELINE_OF,
        source_of=SOURCE_OF,
    )
    summaries.sort(key=lambda s: METHODS.index(s.method) if s.method in METHODS else len(METHODS))
    if rows:
        houses = len(protocol.targets())
        common = dict(window=protocol.window, families=METHOD_FAMILIES)
        plot_curves(rows, out / "curves.png", x="behavior_steps", **common)
        plot_curves(
            rows,
            out / "curves_total.png",
            x="total_steps",
            offsets=_offsets(rows, houses),
            **common,
        )
    if failed:
        text = "\n\n".join(f"{r.describe()}\n{r.traceback or ''}" for r in failed)
        atomic_write_text(out / "failures.txt", text + "\n")
    elapsed = time.perf_counter() - start
    harness = time.perf_counter() - t_write
    # Dispatch overhead and idle workers: the wall clock the runs did not fill.
    idle = max(0.0, (elapsed - harness) * max(1, jobs) - agent_seconds)
    lines = _goal_lines(summaries, protocol.sb3_source_multiplier)
    lines += _family_lines(rows, protocol)
    lines += [
        "",
        "## Cost",
        "",
        f"- runs: {len(results)} ({len(failed)} failed, {len(reused)} reused from an earlier run)",
        f"- agents and their envs (summed over runs): {agent_seconds:.1f} s",
        f"- harness (result files, summary, plots): {harness:.1f} s",
        f"- dispatch and idle workers (worker-seconds not spent in runs): {idle:.1f} s",
        f"- wall clock: {elapsed:.1f} s with {jobs} job(s), backend {backend}",
    ]
    lines += _cost_lines(results, protocol, jobs)
    write_summary_md(summaries, out / "summary.md", "Transfer benchmark", "\n".join(lines))
    return TransferReport(
        out, tuple(summaries), failed, agent_seconds, harness, elapsed, len(reused)
    )
