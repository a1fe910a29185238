"""The transfer benchmark protocol (DESIGN.md section 6).

Source houses come from the ``train`` family, unseen target houses from ``eval``.
Every method runs on the same target houses and seeds; a run is one (method, seed,
house) and its learning curve is counted in behavior steps (env steps) and physics
ticks, so tabular and deep agents compare sample for sample. Two-level SARSA with
transfer first learns on source houses (its source cost is reported), saves its
stochastic abstract policy, and starts every target run from it with an empty
ground table.

Runs are independent tasks (:class:`RunTask`) run in parallel by
:func:`wrra.bench.runner.run_tasks` (joblib, or Ray with ``backend="ray"``).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from wrra.bench.metrics import spl
from wrra.bench.results import EpisodeRow
from wrra.errors import ConfigError

__all__ = [
    "METHODS",
    "RunTask",
    "TransferProtocol",
    "make_tasks",
    "run_task",
]

#: Every method of the benchmark, in the order of the tables.
METHODS: tuple[str, ...] = (
    "random",
    "paper-policy",
    "oracle",
    "ground-sarsa",
    "two-level-scratch",
    "two-level-transfer",
    "dqn",
    "ppo",
    "maskable-ppo",
)
SB3_METHODS = {"dqn": "dqn", "ppo": "ppo", "maskable-ppo": "maskable_ppo"}
TRANSFER_METHOD = "two-level-transfer"
SOURCE_HOUSE = "source-family"


@dataclass(frozen=True, slots=True)
class TransferProtocol:
    """Settings of one transfer benchmark; every field is a count or a name.

    The defaults are the full benchmark; :meth:`quick` is the small one that the
    README's first command runs in a few minutes on two cores.
    """

    source_family: str = "train"
    """Layout family of the source houses."""
    target_family: str = "eval"
    """Layout family of the unseen target houses."""
    source_houses: int = 40
    """Source episodes draw their house among the first ``source_houses`` of the family."""
    source_episodes: int = 300
    """Episodes of two-level SARSA on source houses (per seed) before transfer."""
    target_houses: int = 20
    """Target houses: the first ``target_houses`` of the target family."""
    target_episodes: int = 30
    """Episodes of every tabular or fixed method per (seed, target house)."""
    sb3_steps: int = 2000
    """Behavior steps each SB3 agent learns for per (seed, target house)."""
    seeds: int = 3
    """Seeds 0 .. seeds-1; every interval is over seeds."""
    max_behaviors: int = 60
    """Behaviors before an episode is truncated."""
    threshold: float = 0.9
    """Success rate (moving average) that counts as learned."""
    window: int = 5
    """Moving-average window in episodes, and the final episodes of the asymptote."""
    methods: tuple[str, ...] = METHODS
    """Methods to run (a subset of :data:`METHODS`)."""
    sarsa: tuple[tuple[str, Any], ...] = ()
    """Overrides of :class:`~wrra.relational.config.SarsaConfig` fields (pairs)."""
    target_layout: str | None = None
    """A preset name or JSON path used as the only target house instead of the family."""

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in METHODS]
        if unknown:
            raise ConfigError(
                f"TransferProtocol.methods: unknown {unknown}; expected some of {METHODS}"
            )
        for name in (
            "source_houses",
            "source_episodes",
            "target_houses",
            "target_episodes",
            "sb3_steps",
            "seeds",
            "max_behaviors",
            "window",
        ):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ConfigError(f"TransferProtocol.{name}: expected an int >= 1, got {value!r}")
        if self.target_layout is not None and self.target_houses != 1:
            raise ConfigError("TransferProtocol.target_layout: needs target_houses=1")
        if not 0.0 < self.threshold <= 1.0:
            raise ConfigError(f"TransferProtocol.threshold: expected (0, 1], got {self.threshold}")

    @classmethod
    def quick(cls, **overrides: Any) -> TransferProtocol:
        """A small benchmark: fewer houses, episodes, steps and seeds."""
        settings = dict(
            source_houses=10,
            source_episodes=80,
            target_houses=3,
            target_episodes=12,
            sb3_steps=400,
            seeds=2,
        )
        settings.update(overrides)
        return cls(**settings)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["methods"] = list(self.methods)
        d["sarsa"] = dict(self.sarsa)
        return d


@dataclass(frozen=True, slots=True)
class RunTask:
    """One independent run: a method, a seed and a house (``-1``: the source phase)."""

    method: str
    seed: int
    house: int
    protocol: TransferProtocol
    policy_dir: str
    phase: str = field(default="target")

    def __str__(self) -> str:
        where = "source houses" if self.house < 0 else f"target house {self.house}"
        return f"{self.method} seed {self.seed} on {where}"


def make_tasks(protocol: TransferProtocol, policy_dir: str | Path) -> tuple[list, list]:
    """The tasks in two rounds: source runs and the target runs that need no
    transferred policy; then the transfer method's target runs."""
    first: list[RunTask] = []
    second: list[RunTask] = []
    policy_dir = str(policy_dir)
    for seed in range(protocol.seeds):
        if TRANSFER_METHOD in protocol.methods:
            first.append(RunTask(TRANSFER_METHOD, seed, -1, protocol, policy_dir, "source"))
    for method in protocol.methods:
        for seed in range(protocol.seeds):
            for house in range(protocol.target_houses):
                task = RunTask(method, seed, house, protocol, policy_dir)
                (second if method == TRANSFER_METHOD else first).append(task)
    return first, second


# ---------------------------------------------------------------- running one task
def _sarsa_config(protocol: TransferProtocol, seed: int, **extra: Any):
    from wrra.relational.config import SarsaConfig

    values = {**dict(protocol.sarsa), **extra, "seed": seed}
    return replace(SarsaConfig(), **values)


def _policy_paths(task: RunTask) -> tuple[Path, Path]:
    folder = Path(task.policy_dir) / f"seed-{task.seed}"
    return folder / "policy.json", folder / "q_abstract.json"


def _reset_seeds(task: RunTask, n: int) -> list[int]:
    # Distinct per seed and house, so no two runs share their noise streams.
    base = 1_000_003 * (task.seed + 1) + 7919 * (task.house + 2)
    return [base + i for i in range(n)]


def _target_env(task: RunTask):
    from wrra.envs.generator import generate_layout
    from wrra.envs.house_env import HouseEnv
    from wrra.envs.presets import load_layout

    if task.protocol.target_layout is not None:
        layout = load_layout(task.protocol.target_layout)
    else:
        layout = generate_layout(task.house, family=task.protocol.target_family)
    return HouseEnv(layout=layout, max_behaviors=task.protocol.max_behaviors), layout


def _rows_from_records(task: RunTask, house: str, records, oracle_length: float, t0: float):
    rows = []
    steps = 0
    per_episode = (time.perf_counter() - t0) / max(1, len(records))
    for i, r in enumerate(records):
        steps += r.behaviors
        rows.append(
            EpisodeRow(
                method=task.method,
                seed=task.seed,
                house=house,
                episode=i,
                success=bool(r.success),
                behaviors=int(r.behaviors),
                ticks=int(r.ticks),
                path_length=float(r.path_length),
                oracle_length=float(oracle_length),
                spl=spl(bool(r.success), float(r.path_length), float(oracle_length)),
                return_=float(r.episode_return),
                behavior_steps=steps,
                phase=task.phase,
                wall_time=per_episode,
            )
        )
    return rows


def _source_rows(task: RunTask) -> list[EpisodeRow]:
    from wrra.envs.house_env import HouseEnv
    from wrra.relational.sarsa import TwoLevelSarsa

    p = task.protocol
    env = HouseEnv(family=p.source_family, houses=p.source_houses, max_behaviors=p.max_behaviors)
    agent = TwoLevelSarsa(_sarsa_config(p, task.seed))
    t0 = time.perf_counter()
    records = agent.learn(
        env, p.source_episodes, progress=False, reset_seeds=_reset_seeds(task, p.source_episodes)
    )
    policy_path, q_path = _policy_paths(task)
    policy_path.parent.mkdir(parents=True, exist_ok=True)
    agent.save(policy_path, q_path)
    # Source houses differ per episode; SPL there is not reported (oracle length 0).
    return _rows_from_records(task, SOURCE_HOUSE, records, 0.0, t0)


def _target_rows(task: RunTask) -> list[EpisodeRow]:
    from wrra.baselines.agents import oracle_path_length

    p = task.protocol
    env, layout = _target_env(task)
    oracle_length = oracle_path_length(layout, p.max_behaviors)
    seeds = _reset_seeds(task, p.target_episodes)
    t0 = time.perf_counter()
    method = task.method
    if method in SB3_METHODS:
        return _sb3_rows(task, env, layout.name, oracle_length, t0)
    if method in ("random", "paper-policy", "oracle"):
        from wrra.baselines.agents import OracleAgent, PolicyAgent, run_episodes
        from wrra.navigation.paper_policy import PaperPolicy
        from wrra.relational.policy import RandomPolicy

        if method == "oracle":
            agent: Any = OracleAgent()
        else:
            policy = RandomPolicy() if method == "random" else PaperPolicy()
            agent = PolicyAgent(policy, seed=task.seed)
        records = run_episodes(env, agent, p.target_episodes, reset_seeds=seeds)
    else:
        from wrra.navigation.vocabulary import NAVIGATION
        from wrra.relational.sarsa import TwoLevelSarsa

        if method == TRANSFER_METHOD:
            policy_path, q_path = _policy_paths(task)
            learner = TwoLevelSarsa.from_transfer(
                _sarsa_config(p, task.seed), policy_path, q_path, vocabulary=NAVIGATION
            )
        else:
            use_abstract = method == "two-level-scratch"
            learner = TwoLevelSarsa(_sarsa_config(p, task.seed, use_abstract=use_abstract))
        records = learner.learn(env, p.target_episodes, progress=False, reset_seeds=seeds)
    return _rows_from_records(task, layout.name, records, oracle_length, t0)


def _sb3_rows(task: RunTask, env, house: str, oracle_length: float, t0: float):
    from wrra.baselines.sb3_agents import train_sb3
    from wrra.navigation.flat_features import FlatFeatures

    _, episodes = train_sb3(
        SB3_METHODS[task.method], FlatFeatures(env), task.protocol.sb3_steps, seed=task.seed
    )
    per_episode = (time.perf_counter() - t0) / max(1, len(episodes))
    return [
        EpisodeRow(
            method=task.method,
            seed=task.seed,
            house=house,
            episode=e.episode,
            success=e.success,
            behaviors=e.behaviors,
            ticks=e.ticks,
            path_length=e.path_length,
            oracle_length=float(oracle_length),
            spl=spl(e.success, e.path_length, float(oracle_length)),
            return_=e.return_,
            behavior_steps=e.behavior_steps,
            phase="target",
            wall_time=per_episode,
        )
        for e in episodes
    ]


def run_task(task: RunTask) -> list[EpisodeRow]:
    """Run one task and return its rows (module level, so workers can import it)."""
    if task.phase == "source":
        return _source_rows(task)
    return _target_rows(task)
