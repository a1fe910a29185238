"""The learning benchmark of two-level SARSA (the issue's goals, measured in one run).

1. The paper's house: episodes until two-level SARSA from scratch reaches a 95%
   moving success rate with mean behaviors within 10% of the oracle's.
2. Transfer to unseen ``eval`` houses: first-episode success of the transferred
   abstract policy (the jumpstart), and behavior steps until the moving success
   reaches 95% with behaviors within 20% of the oracle's, for the transferred policy,
   two-level SARSA from scratch and ground SARSA alone.
3. The learner's own cost per step against the environment's, in the same episodes.

:func:`run_transfer_study` (``wrra bench learning --ablation``) is the transfer
study of the learner's own choices: for each variant of :data:`ABLATION` (the
default ``SarsaConfig`` with one ingredient switched back), source training on
``train`` houses, then on held-out houses (every held-out generator family,
``eval``, ``stress``, ``large`` and ``grid``, and hand-written layouts) the
transferred π_ab alone (sampled, no target learning), ``PaperPolicy`` and
transfer learning, with success and SPL per family and window of target episodes.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

import wrra  # noqa: F401  (registers the wrra/... ids)
from wrra.baselines.agents import PolicyAgent, oracle_path_length, run_episodes
from wrra.bench.files import write_results
from wrra.bench.metrics import mean_ci, moving_average
from wrra.bench.protocol import RunTask, TransferProtocol, make_rounds, released_by, run_task
from wrra.bench.runner import TaskResult, collect_rows, failures, run_tasks
from wrra.bench.schema import EpisodeRow, rows_from_records
from wrra.envs.generator import FAMILIES, HELD_OUT_FAMILIES, generate_layout
from wrra.envs.house_env import HouseEnv
from wrra.envs.presets import load_layout
from wrra.errors import ConfigError
from wrra.files import atomic_write_text
from wrra.markdown import markdown_table
from wrra.navigation import PaperPolicy
from wrra.relational.config import SarsaConfig
from wrra.relational.records import EpisodeRecord
from wrra.relational.sarsa import TwoLevelSarsa

__all__ = [
    "ABLATION",
    "HAND_WRITTEN_HOUSES",
    "LearningReport",
    "StudyTask",
    "learner_cost",
    "run_learning_benchmark",
    "run_study_task",
    "run_transfer_study",
    "steps_to_criterion",
]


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
        world_preset="ideal",  # this benchmark's figures are noise-free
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
        world_preset="ideal",
    )
    with tempfile.TemporaryDirectory() as tmp:
        policy_dir = Path(out_dir) / "policies" if out_dir else Path(tmp)
        paper_tasks = make_rounds(paper, policy_dir / "paper", 0)
        first = make_rounds(transfer, policy_dir, 0)
        kw = dict(jobs=jobs, backend=backend, progress=progress)
        # A source run releases its seed's target runs (which fail, named, without it).
        results = run_tasks(run_task, [*paper_tasks, *first], follow_up=_released, **kw)
        order = {
            t: i
            for i, t in enumerate([*paper_tasks, *first, *make_rounds(transfer, policy_dir, 1)])
        }
        results.sort(key=lambda r: order[r.task])  # the order of the files, whatever ended first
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


# ---------------------------------------------------------------- the transfer study

#: Each ingredient of the default learner switched back to the rule it replaced
#: (the renaming φ, π_ab exported at the learning temperature 0.5, optimistic Q_ab,
#: constant ground values, uniform exploration), and measured alternatives that are
#: not defaults switched on: the renaming φ with the role-pattern fallback of rare
#: rows (``SarsaConfig.prior_fallback``), the ground level tilting π_ab by its
#: values (``SarsaConfig.ground_policy``) and π_ab exported from Q_ab averaged over
#: the last quarter of the source episodes (``SarsaConfig.export_average``);
#: ``before`` has the three value and exploration rules switched back.
ABLATION: dict[str, tuple[tuple[str, Any], ...]] = {
    "default": (),
    "renaming-phi": (("abstraction", "renaming"),),
    "renaming-fallback": (("abstraction", "renaming"), ("prior_fallback", 10.0)),
    "soft-export": (("export_temperature", 0.5),),
    "optimistic-q-ab": (("q_abstract_init", 0.0),),
    "constant-ground-init": (("ground_init", "constant"),),
    "uniform-exploration": (("exploration", "uniform"),),
    "prior-softmax-ground": (("ground_policy", "prior_softmax"),),
    "averaged-export": (("export_average", 0.25),),
    "before": (
        ("q_abstract_init", 0.0),
        ("ground_init", "constant"),
        ("exploration", "uniform"),
    ),
}

#: Houses written by hand (not by the generator), in the checkout's benchmarks folder:
#: a ranch (9 rooms off a 20 m hallway, target at the far end) and a 3 × 3 grid of
#: 4 m rooms with 12 doors.
HOUSES_DIR = Path(__file__).resolve().parents[3] / "benchmarks" / "houses"
HAND_WRITTEN_HOUSES: tuple[str, ...] = (
    str(HOUSES_DIR / "ranch.json"),
    str(HOUSES_DIR / "grid3x3.json"),
)

#: Windows of target episodes (first and last, 1-based, inclusive) of the report.
WINDOWS: tuple[tuple[int, int], ...] = ((1, 5), (6, 10), (11, 15), (16, 20), (21, 25), (26, 30))


@dataclass(frozen=True, slots=True)
class StudyTask:
    """One run of the study: a variant's source training (``house == ""``), or its
    zero-shot and transfer runs on one house, or ``PaperPolicy`` on one house
    (``variant == "paper-policy"``). ``house`` is ``"<family>/<seed>"`` of a generator
    family or a layout path."""

    variant: str
    sarsa: tuple[tuple[str, Any], ...]
    seed: int
    house: str
    policy_dir: str
    source_houses: int
    source_episodes: int
    target_episodes: int
    zero_shot_episodes: int
    max_behaviors: int = 60


def _released(result: TaskResult) -> list[RunTask]:
    t = result.task
    steps = sum(row.behaviors for row in result.rows)
    return released_by(t.protocol, t.policy_dir, t, steps)


def _generated(house: str) -> tuple[str, int] | None:
    """(family, seed) of a ``"<family>/<seed>"`` house, None for a layout path."""
    family, _, seed = house.partition("/")
    if family in FAMILIES and seed.isdigit():
        return family, int(seed)
    return None


def _study_layout(house: str):
    generated = _generated(house)
    if generated is not None:
        return generate_layout(generated[1], family=generated[0])
    return load_layout(house)


def _study_rows(
    task: StudyTask,
    method: str,
    house: str,
    records: list[EpisodeRecord],
    oracle_length: float,
    phase: str = "target",
) -> list[EpisodeRow]:
    return rows_from_records(
        records,
        method=method,
        seed=task.seed,
        house=house,
        phase=phase,
        oracle_length=oracle_length,
    )


def run_study_task(task: StudyTask) -> list[EpisodeRow]:
    """Run one :class:`StudyTask` (module level, so workers can import it)."""
    config = replace(SarsaConfig(), **dict(task.sarsa), seed=task.seed)
    folder = Path(task.policy_dir) / task.variant / f"seed-{task.seed}"
    policy_path, q_path = folder / "policy.json", folder / "q_abstract.json"
    base = 1_000_003 * (task.seed + 1)
    if not task.house:
        env = HouseEnv(family="train", houses=task.source_houses, max_behaviors=task.max_behaviors)
        agent = TwoLevelSarsa(config)
        seeds = [base + i for i in range(task.source_episodes)]
        records = agent.learn(env, task.source_episodes, progress=False, reset_seeds=seeds)
        folder.mkdir(parents=True, exist_ok=True)
        agent.save(policy_path, q_path)
        return _study_rows(task, f"{task.variant}/source", "train", records, 0.0, "source")
    layout = _study_layout(task.house)
    name = task.house if _generated(task.house) else layout.name
    env = HouseEnv(layout=layout, max_behaviors=task.max_behaviors)
    oracle = oracle_path_length(layout, task.max_behaviors)
    n = max(task.target_episodes, task.zero_shot_episodes)
    seeds = [base + 7919 * (k + 1) for k in range(n)]
    if task.variant == "paper-policy":
        agent = PolicyAgent(PaperPolicy(), seed=task.seed)
        records = run_episodes(env, agent, task.zero_shot_episodes, reset_seeds=seeds)
        return _study_rows(task, "paper-policy", name, records, oracle)
    # π_ab alone: the abstract level always acts and keeps the transferred π_0.
    alone = replace(config, kappa=math.inf, transfer_kappa=math.inf)
    zero = TwoLevelSarsa.from_transfer(alone, policy_path, q_path)
    records = zero.evaluate(env, task.zero_shot_episodes, greedy=False, reset_seeds=seeds)
    rows = _study_rows(task, f"{task.variant}/zero-shot", name, records, oracle)
    learner = TwoLevelSarsa.from_transfer(config, policy_path, q_path)
    records = learner.learn(env, task.target_episodes, progress=False, reset_seeds=seeds)
    return rows + _study_rows(task, f"{task.variant}/transfer", name, records, oracle)


def _family(house: str) -> str:
    return house.split("/")[0]


def _per_seed_mean(rows: list[EpisodeRow], value: Callable[[EpisodeRow], float]) -> float:
    """Mean over seeds of the per-seed mean over houses and episodes."""
    by_seed: dict[int, list[float]] = defaultdict(list)
    for r in rows:
        by_seed[r.seed].append(value(r))
    return float(np.mean([np.mean(v) for v in by_seed.values()])) if by_seed else math.nan


def summarize_study(rows: list[EpisodeRow]) -> dict[str, dict[str, dict[str, Any]]]:
    """Figures per variant and family: success and SPL of π_ab alone, of
    ``PaperPolicy`` (under ``"paper-policy"``), and of transfer learning per window."""
    out: dict[str, dict[str, dict[str, Any]]] = defaultdict(dict)
    groups: dict[tuple[str, str, str], list[EpisodeRow]] = defaultdict(list)
    for r in rows:
        if r.phase != "target":
            continue
        variant, _, kind = r.method.partition("/")
        groups[(variant, kind or "policy", _family(r.house))].append(r)
    for (variant, kind, family), rs in sorted(groups.items()):
        fig = out[variant].setdefault(family, {"houses": len({r.house for r in rs})})
        fig[f"{kind}_success"] = _per_seed_mean(rs, lambda r: float(r.success))
        fig[f"{kind}_spl"] = _per_seed_mean(rs, lambda r: r.spl)
        fig[f"{kind}_behaviors"] = _per_seed_mean(rs, lambda r: float(r.behaviors))
        if kind == "transfer":
            for lo, hi in WINDOWS:
                inside = [r for r in rs if lo <= r.episode + 1 <= hi]
                if inside:
                    fig[f"spl_{lo}_{hi}"] = _per_seed_mean(inside, lambda r: r.spl)
                    fig[f"success_{lo}_{hi}"] = _per_seed_mean(inside, lambda r: float(r.success))
    return {k: dict(v) for k, v in out.items()}


def _study_lines(figures: dict[str, dict[str, dict[str, Any]]], settings: str) -> list[str]:
    lines = [f"## Transfer study ({settings})", ""]
    paper = figures.get("paper-policy", {})
    header = ["variant", "family", "π_ab alone success / SPL", "PaperPolicy success / SPL"]
    header += [f"SPL {lo}–{hi}" for lo, hi in WINDOWS]
    header += ["worst window success"]
    rows = []
    for variant, families in figures.items():
        if variant == "paper-policy":
            continue
        for family, f in sorted(families.items()):
            p = paper.get(family, {})
            windows = [f.get(f"spl_{lo}_{hi}") for lo, hi in WINDOWS]
            succ = [f.get(f"success_{lo}_{hi}") for lo, hi in WINDOWS]
            succ = [x for x in succ if x is not None]
            rows.append(
                [
                    variant,
                    f"{family} ({f['houses']})",
                    f"{f.get('zero-shot_success', math.nan):.2f} / "
                    f"{f.get('zero-shot_spl', math.nan):.2f}",
                    f"{p.get('policy_success', math.nan):.2f} / "
                    f"{p.get('policy_spl', math.nan):.2f}",
                    *("" if w is None else f"{w:.2f}" for w in windows),
                    f"{min(succ):.2f}" if succ else "",
                ]
            )
    lines.append(markdown_table(header, rows))
    return lines


def run_transfer_study(
    variants: tuple[str, ...] = tuple(ABLATION),
    seeds: int = 1,
    source_episodes: int = 300,
    source_houses: int = 40,
    houses_per_family: int = 10,
    houses: tuple[str, ...] = HAND_WRITTEN_HOUSES,
    families: tuple[str, ...] = HELD_OUT_FAMILIES,
    first_house: int = 0,
    target_episodes: int = 30,
    zero_shot_episodes: int = 10,
    jobs: int = 1,
    backend: str = "loky",
    progress: bool = True,
    out_dir: str | Path | None = None,
) -> LearningReport:
    """Source training, then π_ab alone, ``PaperPolicy`` and transfer learning on
    held-out houses, for each variant of :data:`ABLATION` named in ``variants``.

    The targets are the houses of seeds ``first_house`` to ``first_house +
    houses_per_family - 1`` of each of ``families`` (held-out families only: the
    source houses are ``train``'s), then the layout files ``houses``.

    Raises:
        ConfigError: an unknown variant, or a family that is not held out.
    """
    unknown = [v for v in variants if v not in ABLATION]
    if unknown:
        raise ConfigError(f"unknown variant(s) {unknown}; choose from {', '.join(ABLATION)}")
    wrong = [f for f in families if f not in HELD_OUT_FAMILIES]
    if wrong:
        raise ConfigError(
            f"families {wrong}: targets come from held-out families only "
            f"({', '.join(HELD_OUT_FAMILIES)})"
        )
    span = range(first_house, first_house + houses_per_family)
    targets = [f"{family}/{i}" for family in families for i in span] + list(houses)
    with tempfile.TemporaryDirectory() as tmp:
        policy_dir = str(Path(out_dir) / "policies") if out_dir else tmp

        def task(variant: str, seed: int, house: str) -> StudyTask:
            sarsa = ABLATION.get(variant, ())
            counts = (source_houses, source_episodes, target_episodes, zero_shot_episodes)
            return StudyTask(variant, sarsa, seed, house, policy_dir, *counts)

        sources = [task(v, s, "") for v in variants for s in range(seeds)]
        paper = [task("paper-policy", s, h) for s in range(seeds) for h in targets]
        target = [task(v, s, h) for v in variants for s in range(seeds) for h in targets]
        kw = dict(jobs=jobs, backend=backend, progress=progress)

        def released(result: TaskResult) -> list[StudyTask]:
            """A variant's source run releases its seed's runs on every house."""
            t = result.task
            if t.variant == "paper-policy" or t.house:
                return []
            return [r for r in target if (r.variant, r.seed) == (t.variant, t.seed)]

        results = run_tasks(run_study_task, sources + paper, follow_up=released, **kw)
        order = {t: i for i, t in enumerate(sources + paper + target)}
        results.sort(key=lambda r: order[r.task])
    bad = failures(results)
    rows = collect_rows(results)
    figures: dict[str, Any] = {"variants": summarize_study(rows), "failed_runs": len(bad)}
    settings = (
        f"{seeds} seed(s), {source_episodes} source episodes on {source_houses} train houses, "
        f"{houses_per_family} houses per family ({', '.join(families)}) from seed "
        f"{first_house} + {len(houses)} hand-written, {zero_shot_episodes} episodes "
        f"of π_ab alone and PaperPolicy, {target_episodes} of transfer learning"
    )
    lines = _study_lines(figures["variants"], settings)
    lines += [f"- failed: {r.describe()}" for r in bad]
    if out_dir is not None:
        write_results(rows, out_dir, settings={"benchmark": "learning-study"})
        atomic_write_text(Path(out_dir) / "study.md", "\n".join(lines) + "\n")
    return LearningReport(tuple(lines), figures)
