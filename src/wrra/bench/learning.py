"""The learning benchmark of two-level SARSA (the issue's goals, measured in one run).

1. The paper's house: episodes until two-level SARSA from scratch reaches a 95%
   moving success rate with mean behaviors within 10% of the oracle's.
2. Transfer to unseen ``eval`` houses: first-episode success of the transferred
   abstract policy (the jumpstart), and behavior steps until the moving success
   reaches 95% with behaviors within 20% of the oracle's, for the transferred policy,
   two-level SARSA from scratch and ground SARSA alone.
3. The learner's own cost per step against the environment's, in the same episodes.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

import wrra  # noqa: F401  (registers the wrra/... ids)
from wrra.bench.files import write_results
from wrra.bench.metrics import mean_ci, moving_average
from wrra.bench.protocol import TransferProtocol, make_rounds, run_task
from wrra.bench.runner import collect_rows, failures, run_tasks
from wrra.bench.schema import EpisodeRow
from wrra.relational.config import SarsaConfig
from wrra.relational.sarsa import TwoLevelSarsa

__all__ = ["LearningReport", "learner_cost", "run_learning_benchmark", "steps_to_criterion"]


def steps_to_criterion(
    rows: list[EpisodeRow],
    oracle_behaviors: float,
    success: float,
    slack: float,
    window: int,
) -> tuple[float, float]:
    """(episodes, behavior steps) until, over a trailing ``window`` of episodes, the
    success rate reaches ``success`` and the mean behaviors are within
    ``(1 + slack) × oracle_behaviors``; ``inf`` when never."""
    rows = sorted(rows, key=lambda r: r.episode)
    if len(rows) < window:
        return math.inf, math.inf
    ok = moving_average(np.array([float(r.success) for r in rows]), window)
    behaviors = moving_average(np.array([float(r.behaviors) for r in rows]), window)
    for i in range(window - 1, len(rows)):
        if ok[i] >= success - 1e-12 and behaviors[i] <= (1.0 + slack) * oracle_behaviors:
            return float(i + 1), float(rows[i].behavior_steps)
    return math.inf, math.inf


@dataclass(frozen=True, slots=True)
class LearningReport:
    """The figures of one learning benchmark run."""

    lines: tuple[str, ...]
    figures: dict[str, Any]

    def __str__(self) -> str:
        return "\n".join(self.lines)


def _runs(rows: list[EpisodeRow]) -> dict[tuple[str, int, str], list[EpisodeRow]]:
    runs: dict[tuple[str, int, str], list[EpisodeRow]] = defaultdict(list)
    for r in rows:
        if r.phase == "target":
            runs[(r.method, r.seed, r.house)].append(r)
    return runs


def _oracle_behaviors(runs) -> dict[str, float]:
    per_house: dict[str, list[float]] = defaultdict(list)
    for (method, _, house), rs in runs.items():
        if method == "oracle":
            per_house[house] += [r.behaviors for r in rs if r.success]
    return {h: float(np.mean(v)) for h, v in per_house.items() if v}


def _criterion(runs, oracle, method, success, slack, window) -> dict[str, Any]:
    per_seed: dict[int, list[float]] = defaultdict(list)
    all_steps = []
    for (m, seed, house), rs in runs.items():
        if m != method or house not in oracle:
            continue
        _, steps = steps_to_criterion(rs, oracle[house], success, slack, window)
        per_seed[seed].append(steps)
        all_steps.append(steps)
    seeds = [float(np.mean(v)) for _, v in sorted(per_seed.items())]
    reached = sum(math.isfinite(x) for x in all_steps)
    # The median over runs stays finite while at least half of them got there.
    median = float(np.median(all_steps)) if all_steps else math.nan
    return {
        "estimate": mean_ci(seeds) if seeds else None,
        "median": median,
        "reached": reached,
        "runs": len(all_steps),
    }


def _first_success(runs, method) -> dict[str, Any]:
    firsts = [rs[0].success for (m, _, _), rs in runs.items() if m == method and rs]
    return {"rate": float(np.mean(firsts)) if firsts else math.nan, "runs": len(firsts)}


def learner_cost(episodes: int = 30, seed: int = 0, env_id: str = "wrra/PaperHouse-v0"):
    """Seconds spent in the learner (act + update) and in ``env.step`` over the same
    learning episodes."""
    env = gymnasium.make(env_id)
    agent = TwoLevelSarsa(SarsaConfig(seed=seed))
    t_agent = t_env = 0.0
    steps = 0
    for i in range(episodes):
        s, info = env.reset(seed=seed + i)
        t = time.perf_counter()
        a = agent.begin(s, info["valid_behaviors"])
        t_agent += time.perf_counter() - t
        while a is not None:
            t = time.perf_counter()
            s, r, term, trunc, info = env.step(a)
            t_env += time.perf_counter() - t
            t = time.perf_counter()
            a = agent.observe(r, s, info["valid_behaviors"], term, trunc)
            t_agent += time.perf_counter() - t
            steps += 1
    return {"steps": steps, "agent_s": t_agent, "env_s": t_env, "ratio": t_agent / t_env}


def run_learning_benchmark(
    seeds: int = 5,
    paper_episodes: int = 100,
    target_houses: int = 20,
    target_episodes: int = 40,
    source_episodes: int = 300,
    source_houses: int = 40,
    jobs: int = 1,
    backend: str = "processes",
    progress: bool = True,
    out_dir: str | Path | None = None,
    sarsa: tuple[tuple[str, Any], ...] = (),
) -> LearningReport:
    """Run the three parts and report their figures (see the module docstring)."""
    window = 10
    methods = ("oracle", "ground-sarsa", "two-level-scratch", "two-level-transfer")
    paper = TransferProtocol(
        methods=("oracle", "two-level-scratch"),
        target_layouts=("paper",),
        target_episodes=paper_episodes,
        seeds=seeds,
        window=window,
        sarsa=sarsa,
    )
    transfer = TransferProtocol(
        methods=methods,
        source_houses=source_houses,
        source_episodes=source_episodes,
        target_houses=target_houses,
        target_episodes=target_episodes,
        seeds=seeds,
        window=window,
        sarsa=sarsa,
    )
    with tempfile.TemporaryDirectory() as tmp:
        policy_dir = Path(out_dir) / "policies" if out_dir else Path(tmp)
        paper_tasks = make_rounds(paper, policy_dir / "paper", 0)
        first = make_rounds(transfer, policy_dir, 0)
        kw = dict(jobs=jobs, backend=backend, progress=progress)
        results = run_tasks(run_task, [*paper_tasks, *first], **kw)
        results += run_tasks(run_task, make_rounds(transfer, policy_dir, 1), **kw)
    bad = failures(results)
    rows = collect_rows(results)
    paper_rows = [r for r in rows if r.house == "paper"]
    other_rows = [r for r in rows if r.house != "paper"]
    lines = []
    figures: dict[str, Any] = {"failed_runs": len(bad)}
    # 1. the paper's house
    pruns = _runs(paper_rows)
    poracle = _oracle_behaviors(pruns)
    pc = _criterion(pruns, poracle, "two-level-scratch", 0.95, 0.10, window)
    figures["paper"] = {"oracle_behaviors": poracle.get("paper"), **pc}
    lines.append(f"## Paper house ({seeds} seeds, {paper_episodes} episodes)")
    lines.append(f"- oracle behaviors per episode: {poracle.get('paper', math.nan):.2f}")
    episodes = []
    for (m, _, _), rs in pruns.items():
        if m == "two-level-scratch":
            episodes.append(steps_to_criterion(rs, poracle["paper"], 0.95, 0.10, window)[0])
    figures["paper"]["episodes"] = episodes
    lines.append(
        "- episodes until 95% success (window 10) with behaviors within 10% of the oracle: "
        + ", ".join("never" if math.isinf(e) else f"{e:.0f}" for e in episodes)
    )
    # 2. transfer to unseen houses
    truns = _runs(other_rows)
    toracle = _oracle_behaviors(truns)
    lines.append("")
    lines.append(
        f"## Transfer to {target_houses} unseen eval houses ({seeds} seeds, "
        f"{source_episodes} source episodes on {source_houses} train houses)"
    )
    js = _first_success(truns, "two-level-transfer")
    figures["jumpstart"] = js
    lines.append(f"- first-episode success, transferred policy: {js['rate']:.3f} over {js['runs']}")
    crit = {}
    lines.append(
        "- behavior steps until 95% success (window 10) with behaviors within 20% of the "
        "oracle's; median over runs (∞: never within the episodes), mean over seeds:"
    )
    for m in ("two-level-transfer", "two-level-scratch", "ground-sarsa"):
        crit[m] = _criterion(truns, toracle, m, 0.95, 0.20, window)
        est = crit[m]["estimate"]
        shown = "n/a" if est is None else est.format(1)
        lines.append(
            f"  - {m}: median {crit[m]['median']:.0f}, mean {shown} "
            f"({crit[m]['reached']}/{crit[m]['runs']} runs reached it)"
        )
    figures["criterion"] = {
        m: {"median": c["median"], "reached": c["reached"], "runs": c["runs"]}
        for m, c in crit.items()
    }
    t = crit["two-level-transfer"]["median"]
    for m in ("two-level-scratch", "ground-sarsa"):
        other = crit[m]["median"]
        if math.isfinite(t) and t > 0:
            lines.append(f"- {m} / transferred (medians): {other / t:.1f}x")
    # 3. learner cost
    cost = learner_cost(episodes=min(30, paper_episodes))
    figures["cost"] = cost
    lines.append("")
    lines.append(
        f"## Learner cost: {cost['agent_s'] * 1e6 / cost['steps']:.1f} µs per step against "
        f"{cost['env_s'] * 1e6 / cost['steps']:.0f} µs for env.step "
        f"({100 * cost['ratio']:.2f}% of the env's cost, {cost['steps']} steps)"
    )
    if bad:
        lines.append("")
        lines += [f"- failed: {r.describe()}" for r in bad]
    if out_dir is not None:
        write_results(rows, out_dir, settings={"benchmark": "learning"})
        (Path(out_dir) / "learning.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return LearningReport(tuple(lines), figures)
