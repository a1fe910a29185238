"""Where a transfer benchmark's time goes, and what another protocol would cost.

A run's cost is counted in behavior steps (env steps, whatever an env step costs on
the machine) and in CPU seconds of the process that ran it (its own cost, even on a
machine that others share). :func:`cost_by_method` sums both per method and phase;
:func:`project_cost` scales a measured benchmark to another protocol: every method
keeps its measured steps per episode (tabular and fixed methods) or runs its exact
step budget (SB3), and its measured CPU seconds per step. Learners' later episodes
are shorter than their first, so scaling a short run up to more episodes
over-estimates: the projection is an upper bound for them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from wrra.bench.protocol import (
    METHODS,
    SB3_METHODS,
    SB3_TRANSFER_METHODS,
    TRANSFER_METHOD,
    TransferProtocol,
)
from wrra.bench.runner import TaskResult
from wrra.markdown import markdown_table

__all__ = ["MethodCost", "Projection", "cost_by_method", "cost_markdown", "project_cost"]

_SB3 = frozenset(SB3_METHODS) | frozenset(SB3_TRANSFER_METHODS)


@dataclass(frozen=True, slots=True)
class MethodCost:
    """What one method cost in one phase (``"source"`` or ``"target"``)."""

    method: str
    phase: str
    runs: int
    episodes: int
    steps: int
    """Behavior steps, summed over the runs."""
    cpu_seconds: float
    wall_seconds: float

    @property
    def cpu_ms_per_step(self) -> float:
        return 1000.0 * self.cpu_seconds / self.steps if self.steps else 0.0

    @property
    def steps_per_episode(self) -> float:
        return self.steps / self.episodes if self.episodes else 0.0


def cost_by_method(results: Iterable[TaskResult]) -> list[MethodCost]:
    """One :class:`MethodCost` per (method, phase) of the successful runs, source
    phases first, methods in :data:`~wrra.bench.protocol.METHODS` order."""
    sums: dict[tuple[str, str], list[float]] = {}
    for r in results:
        if not r.ok:
            continue
        key = (r.task.method, r.task.phase)
        s = sums.setdefault(key, [0, 0, 0, 0.0, 0.0])
        s[0] += 1
        s[1] += len(r.rows)
        if r.task.phase == "target" and key[0] in _SB3:
            # Its rows are the finished episodes; the run took its whole budget.
            s[2] += r.task.protocol.sb3_steps
        else:
            s[2] += sum(row.behaviors for row in r.rows)
        s[3] += r.cpu_time
        s[4] += r.wall_time

    def order(key: tuple[str, str]) -> tuple[int, int]:
        method, phase = key
        rank = METHODS.index(method) if method in METHODS else len(METHODS)
        return (phase != "source", rank)

    return [
        MethodCost(m, phase, int(s[0]), int(s[1]), int(s[2]), s[3], s[4])
        for (m, phase), s in sorted(sums.items(), key=lambda kv: order(kv[0]))
    ]


@dataclass(frozen=True, slots=True)
class Projection:
    """The projected cost of a protocol: behavior steps and CPU seconds per method."""

    protocol: TransferProtocol
    rows: tuple[MethodCost, ...]

    @property
    def steps(self) -> int:
        return sum(r.steps for r in self.rows)

    @property
    def cpu_seconds(self) -> float:
        return sum(r.cpu_seconds for r in self.rows)

    def wall_seconds(self, jobs: int) -> float:
        """Wall clock on ``jobs`` cores that do nothing else, if they stay busy."""
        return self.cpu_seconds / max(1, jobs)


def project_cost(measured: Sequence[MethodCost], protocol: TransferProtocol) -> Projection:
    """What ``protocol`` would cost, from the per-method costs of a measured run.

    Target runs: ``seeds × targets`` per method; SB3 agents run ``sb3_steps`` each,
    the others ``target_episodes`` at their measured steps per episode. Source runs
    (once per seed, shared by all targets): two-level SARSA's ``source_episodes`` at
    its measured steps per episode, each SB3 transfer agent ``sb3_source_multiplier``
    times that. Methods not measured, or not in ``protocol.methods``, are left out.
    """
    by = {(c.method, c.phase): c for c in measured}
    runs = protocol.seeds * len(protocol.targets())
    source = by.get((TRANSFER_METHOD, "source"))
    source_steps = source.steps_per_episode * protocol.source_episodes if source else 0.0
    rows = []
    if protocol.needs_source and source is not None:
        # Two-level SARSA's source runs set every source budget, so they run whenever
        # a transfer method does.
        sources = [TRANSFER_METHOD, *(m for m in protocol.sources if m != TRANSFER_METHOD)]
        for method in sources:
            c = by.get((method, "source"))
            if c is not None:
                k = 1.0 if method == TRANSFER_METHOD else protocol.sb3_source_multiplier
                steps = round(k * source_steps) * protocol.seeds
                episodes = round(steps / c.steps_per_episode) if c.steps_per_episode else 0
                rows.append(_scaled(c, protocol.seeds, episodes, steps))
    for method in protocol.methods:
        c = by.get((method, "target"))
        if c is None:
            continue
        if method in _SB3:
            per_run = protocol.sb3_steps
            episodes = round(per_run / c.steps_per_episode) if c.steps_per_episode else 0
        else:
            per_run = round(c.steps_per_episode * protocol.target_episodes)
            episodes = protocol.target_episodes
        rows.append(_scaled(c, runs, runs * episodes, runs * per_run))
    return Projection(protocol, tuple(rows))


def _scaled(c: MethodCost, runs: int, episodes: int, steps: int) -> MethodCost:
    cpu = c.cpu_seconds / c.steps * steps if c.steps else 0.0
    wall = c.wall_seconds / c.steps * steps if c.steps else 0.0
    return MethodCost(c.method, c.phase, runs, episodes, steps, cpu, wall)


def cost_markdown(rows: Sequence[MethodCost]) -> str:
    """A table of the rows with their share of all CPU seconds, and a total line."""
    total_cpu = sum(r.cpu_seconds for r in rows) or 1.0
    body = [
        [
            r.method,
            r.phase,
            str(r.runs),
            f"{r.steps:,}",
            f"{r.steps_per_episode:.1f}",
            f"{r.cpu_seconds:,.0f}",
            f"{r.cpu_ms_per_step:.1f}",
            f"{100 * r.cpu_seconds / total_cpu:.0f}%",
        ]
        for r in rows
    ]
    steps = sum(r.steps for r in rows)
    cpu = sum(r.cpu_seconds for r in rows)
    runs = sum(r.runs for r in rows)
    body.append(["all", "", str(runs), f"{steps:,}", "", f"{cpu:,.0f}", "", ""])
    header = [
        "method",
        "phase",
        "runs",
        "behavior steps",
        "steps/episode",
        "CPU s",
        "CPU ms/step",
        "share",
    ]
    return markdown_table(header, body)
