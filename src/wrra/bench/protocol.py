"""The transfer benchmark protocol (DESIGN.md section 6).

Source houses come from the ``train`` family; targets are unseen houses of one or
more other families, or a user's own layout files. Every method runs on the same
targets and seeds; a run is one (method, seed, target) and its learning curve is
counted in behavior steps (env steps) and physics ticks, so tabular and deep agents
compare sample for sample.

Transfer is fair: two-level SARSA with transfer learns ``source_episodes`` episodes
on the source houses; every SB3 ``*-transfer`` agent then pre-trains on the same
source houses for the same number of behavior steps (times
``sb3_source_multiplier``), and each transfer method is fine-tuned on every target
with its own learner. Source costs are reported and amortized over the targets.

Every source and target house runs under one sensor-noise preset (``world_preset``):
``"realistic"`` in the full benchmark, ``"ideal"`` in :meth:`TransferProtocol.quick`
(see :data:`QUICK`).

Runs are independent tasks (:class:`RunTask`), except that some need a source run's
output. The two-level source runs and every run that needs no source can start at
once (round 0 of :func:`make_rounds`); a seed's two-level source run releases that
seed's SB3 source runs (their budget is its behavior steps) and the target runs of
two-level transfer and its zero-shot policy; an SB3 source run releases its transfer
and zero-shot agents' target runs (:func:`released_by`). The benchmark starts each
run as soon as what it needs exists, so no worker waits for a round to end.

A ``*-zero-shot`` method is its ``*-transfer`` method without the target learning:
the same source run (shared, not repeated), then the transferred policy acts for
``target_episodes`` episodes on each target and learns nothing there. It measures
what the source training alone is worth on unseen houses.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from wrra.baselines.agents import OracleAgent, PolicyAgent, oracle_path_length, run_episodes
from wrra.baselines.sb3_agents import fine_tune_sb3, load_sb3, run_sb3_episodes, train_sb3
from wrra.bench.schema import EpisodeRow, rows_from_records
from wrra.bench.solvability import name_seed
from wrra.envs.config import NOISE_PRESETS
from wrra.envs.generator import FAMILIES, generate_layout
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout_types import HouseLayout
from wrra.envs.presets import load_layout
from wrra.errors import ConfigError
from wrra.navigation.flat_features import FlatFeatures
from wrra.navigation.paper_policy import PaperPolicy
from wrra.navigation.vocabulary import NAVIGATION
from wrra.relational.config import SarsaConfig
from wrra.relational.policy import RandomPolicy
from wrra.relational.sarsa import TwoLevelSarsa

__all__ = [
    "BASELINE_OF",
    "METHODS",
    "METHOD_FAMILIES",
    "SB3_METHODS",
    "SB3_TRANSFER_METHODS",
    "SB3_ZERO_SHOT_METHODS",
    "SOURCE_OF",
    "ZERO_SHOT_OF",
    "RunTask",
    "TransferProtocol",
    "make_rounds",
    "released_by",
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
    "two-level-zero-shot",
    "dqn",
    "dqn-transfer",
    "dqn-zero-shot",
    "ppo",
    "ppo-transfer",
    "ppo-zero-shot",
    "maskable-ppo",
    "maskable-ppo-transfer",
    "maskable-ppo-zero-shot",
)
#: SB3 methods and their algorithm names.
SB3_METHODS = {"dqn": "dqn", "ppo": "ppo", "maskable-ppo": "maskable_ppo"}
SB3_TRANSFER_METHODS = {f"{m}-transfer": algo for m, algo in SB3_METHODS.items()}
TRANSFER_METHOD = "two-level-transfer"
#: Each transfer method's learner without transfer: its jumpstart and ratios' baseline.
BASELINE_OF: dict[str, str] = {
    TRANSFER_METHOD: "two-level-scratch",
    **{f"{m}-transfer": m for m in SB3_METHODS},
}
#: Zero-shot methods: a transfer method's source training, then its policy acts on each
#: target without learning there (π_ab alone, sampled; an SB3 network's stochastic
#: policy), for the transferred policy's own worth.
ZERO_SHOT_OF: dict[str, str] = {
    "two-level-zero-shot": TRANSFER_METHOD,
    **{f"{m}-zero-shot": f"{m}-transfer" for m in SB3_METHODS},
}
#: SB3 zero-shot methods and their algorithm names.
SB3_ZERO_SHOT_METHODS = {
    z: SB3_TRANSFER_METHODS[t] for z, t in ZERO_SHOT_OF.items() if t != TRANSFER_METHOD
}
#: Each method that needs a source run, and the method whose source run it uses.
SOURCE_OF: dict[str, str] = {**{m: m for m in BASELINE_OF}, **ZERO_SHOT_OF}
#: The plots' panels: methods that learn alike, read against the oracle and the paper.
METHOD_FAMILIES: dict[str, tuple[str, ...]] = {
    "fixed policies": ("random", "paper-policy", "oracle"),
    "SARSA": ("ground-sarsa", "two-level-scratch", "two-level-transfer", "two-level-zero-shot"),
    "DQN": ("dqn", "dqn-transfer", "dqn-zero-shot"),
    "PPO": ("ppo", "ppo-transfer", "ppo-zero-shot"),
    "MaskablePPO": ("maskable-ppo", "maskable-ppo-transfer", "maskable-ppo-zero-shot"),
}
SOURCE_HOUSE = "source-family"
_COUNTS = (
    "source_houses",
    "source_episodes",
    "target_houses",
    "target_episodes",
    "sb3_steps",
    "seeds",
    "max_behaviors",
    "window",
)


@dataclass(frozen=True, slots=True)
class TransferProtocol:
    """Settings of one transfer benchmark; every field is a count, a ratio or a name.

    The defaults are the full benchmark; :meth:`quick` is the small one that the
    README's first command runs in a few minutes on two cores. The command line
    reads its defaults from here.
    """

    source_family: str = "train"
    """Layout family of the source houses."""
    target_families: tuple[str, ...] = ("eval",)
    """Layout families of the unseen target houses (the first ``target_houses`` of each)."""
    target_layouts: tuple[str, ...] = ()
    """Preset names or layout JSON files used as the targets instead of the families."""
    source_houses: int = 40
    """Source episodes draw their house among the first ``source_houses`` of the family."""
    source_episodes: int = 300
    """Episodes of two-level SARSA on source houses (per seed) before transfer."""
    target_houses: int = 20
    """Target houses per target family."""
    target_episodes: int = 30
    """Episodes of every tabular or fixed method per (seed, target house)."""
    sb3_steps: int = 2000
    """Behavior steps each SB3 agent learns for per (seed, target house)."""
    sb3_source_multiplier: float = 1.0
    """SB3 pre-training budget as a multiple of two-level SARSA's source steps."""
    seeds: int = 3
    """Seeds 0 .. seeds-1; every interval is over seeds."""
    max_behaviors: int = 60
    """Behaviors before an episode is truncated."""
    world_preset: str = "realistic"
    """Sensor-noise preset of every source and target house
    (:meth:`~wrra.envs.config.WorldConfig.preset`: ``ideal``, ``realistic``, ``hard``).
    SPL's ℓ is the oracle's driven path under ``ideal`` noise in any preset."""
    threshold: float = 0.9
    """Success rate (moving average) that counts as learned."""
    window: int = 5
    """Moving-average window in episodes, and the final episodes of the asymptote."""
    methods: tuple[str, ...] = METHODS
    """Methods to run (a subset of :data:`METHODS`)."""
    sarsa: tuple[tuple[str, Any], ...] = ()
    """Overrides of :class:`~wrra.relational.config.SarsaConfig` fields (pairs)."""
    stall_guard: bool = False
    """The policies that act without learning, ``random``, ``paper-policy`` and
    ``two-level-zero-shot``, act with the stall guard: a behavior after which the
    situation is unchanged is left out of the next choice
    (:func:`~wrra.baselines.agents.run_episodes`, ``SarsaConfig.stall_guard``), so
    π_ab alone and the paper's rules are compared on equal terms."""

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in METHODS]
        if unknown:
            raise ConfigError(
                f"TransferProtocol.methods: unknown {unknown}; expected some of {METHODS}"
            )
        for name in _COUNTS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"TransferProtocol.{name}: expected an int >= 1, got {value!r}")
        for name in (self.source_family, *self.target_families):
            if name not in FAMILIES:
                raise ConfigError(
                    f"TransferProtocol: unknown layout family {name!r}; expected one of "
                    f"{', '.join(FAMILIES)}"
                )
        if not self.target_families and not self.target_layouts:
            raise ConfigError("TransferProtocol: no targets (target_families and target_layouts)")
        if not self.target_layouts and self.source_family in self.target_families:
            raise ConfigError(
                f"TransferProtocol.target_families: {self.source_family!r} is the source "
                "family; targets must be unseen houses"
            )
        if self.world_preset not in NOISE_PRESETS:
            raise ConfigError(
                f"TransferProtocol.world_preset: unknown preset {self.world_preset!r}; "
                f"expected one of {', '.join(NOISE_PRESETS)}"
            )
        if not 0.0 < self.threshold <= 1.0:
            raise ConfigError(f"TransferProtocol.threshold: expected (0, 1], got {self.threshold}")
        if not isinstance(self.stall_guard, bool):
            raise ConfigError(
                f"TransferProtocol.stall_guard: expected True or False, got {self.stall_guard!r}"
            )
        overrides = dict(self.sarsa)
        if "seed" in overrides:
            raise ConfigError("TransferProtocol.sarsa: seed is set per run, not overridden")
        try:
            SarsaConfig.from_dict(overrides)
        except ConfigError as exc:
            raise ConfigError(f"TransferProtocol.sarsa: {exc}") from exc
        if not self.sb3_source_multiplier > 0:
            raise ConfigError(
                "TransferProtocol.sb3_source_multiplier: expected a number > 0, got "
                f"{self.sb3_source_multiplier!r}"
            )

    @classmethod
    def quick(cls, **overrides: Any) -> TransferProtocol:
        """A small benchmark: fewer houses, episodes, steps and seeds."""
        settings: dict[str, Any] = dict(QUICK)
        settings.update(overrides)
        return cls(**settings)

    def targets(self) -> tuple[str | tuple[str, int], ...]:
        """The target houses in order: layout specs, or (family, index) pairs."""
        if self.target_layouts:
            return tuple(self.target_layouts)
        return tuple((f, i) for f in self.target_families for i in range(self.target_houses))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        for name in ("methods", "target_families", "target_layouts"):
            d[name] = list(getattr(self, name))
        d["sarsa"] = dict(self.sarsa)
        # The learner's whole configuration (defaults included, the seed is per run),
        # so that runs saved under other SarsaConfig defaults are not reused.
        effective = SarsaConfig.from_dict(dict(self.sarsa)).to_dict()
        effective.pop("seed")
        d["sarsa_config"] = effective
        return d

    @property
    def needs_source(self) -> bool:
        return any(m in SOURCE_OF for m in self.methods)

    @property
    def sources(self) -> tuple[str, ...]:
        """The methods whose source runs the chosen methods need, in :data:`METHODS` order."""
        needed = {SOURCE_OF[m] for m in self.methods if m in SOURCE_OF}
        return tuple(m for m in METHODS if m in needed)


#: The settings :meth:`TransferProtocol.quick` changes: smaller budgets, and noise-free
#: sensors, which keep it within five minutes on two cores (each episode under
#: ``"realistic"`` noise costs 1.3-1.5 times as much CPU, measured with the paper
#: policy and the random policy on two ``eval`` houses). Families and truncation stay
#: the full benchmark's; ``--quick --world-preset realistic`` previews its noise.
QUICK: Mapping[str, Any] = {
    "source_houses": 10,
    "source_episodes": 80,
    "target_houses": 3,
    "target_episodes": 12,
    "sb3_steps": 400,
    "seeds": 3,
    "world_preset": "ideal",
}


@dataclass(frozen=True, slots=True)
class RunTask:
    """One independent run: a method, a seed and a target (``house=-1``: source phase).

    ``budget`` is the behavior-step budget of an SB3 source run (0 otherwise).
    """

    method: str
    seed: int
    house: int
    protocol: TransferProtocol
    policy_dir: str
    phase: str = field(default="target")
    budget: int = 0

    def __str__(self) -> str:
        where = "source houses" if self.house < 0 else f"target house {self.house}"
        return f"{self.method} seed {self.seed} on {where}"

    @property
    def key(self) -> str:
        """A name unique within a benchmark, used for its result file."""
        return f"{self.phase}-{self.method}-seed{self.seed}-house{self.house}"


def make_rounds(
    protocol: TransferProtocol,
    policy_dir: str | Path,
    round_index: int,
    source_steps: Mapping[int, int] | None = None,
) -> list[RunTask]:
    """The tasks of round 0, 1 or 2 (see the module docstring): round 1 is what the
    two-level source runs release, round 2 what the SB3 source runs release.

    Round 1 needs ``source_steps``: the behavior steps of each seed's two-level
    source run, the budget the SB3 source runs get (times the multiplier).
    """
    policy_dir = str(policy_dir)
    seeds = range(protocol.seeds)
    n_targets = len(protocol.targets())

    def targets(method: str) -> list[RunTask]:
        return [
            RunTask(method, seed, house, protocol, policy_dir)
            for seed in seeds
            for house in range(n_targets)
        ]

    if round_index == 0:
        tasks = []
        if protocol.needs_source:
            tasks += [_source_task(protocol, policy_dir, s) for s in seeds]
        for method in protocol.methods:
            if method not in SOURCE_OF:
                tasks += targets(method)
        return tasks
    if round_index == 1:
        steps = dict(source_steps or {})
        tasks = []
        for s in seeds:
            source = _source_task(protocol, policy_dir, s)
            released = released_by(protocol, policy_dir, source, steps.get(s, 0))
            # A seed without its source steps has no SB3 budget yet: its targets only.
            tasks += [t for t in released if s in steps or t.phase == "target"]
        # The SB3 source runs first: they are the long ones.
        return sorted(tasks, key=lambda t: t.phase != "source")
    if round_index == 2:
        return [
            t
            for m in protocol.sources
            if m in SB3_TRANSFER_METHODS
            for s in seeds
            for t in released_by(protocol, policy_dir, _source_task(protocol, policy_dir, s, m), 0)
        ]
    raise ValueError(f"make_rounds: round_index must be 0, 1 or 2, got {round_index!r}")


def _source_task(
    protocol: TransferProtocol, policy_dir: str, seed: int, method: str = TRANSFER_METHOD
) -> RunTask:
    return RunTask(method, seed, -1, protocol, policy_dir, "source")


def _budget(protocol: TransferProtocol, steps: int) -> int:
    """An SB3 source run's behavior steps: the two-level source's times the multiplier."""
    return max(1, round(protocol.sb3_source_multiplier * steps))


def released_by(
    protocol: TransferProtocol, policy_dir: str | Path, source: RunTask, steps: int
) -> list[RunTask]:
    """The runs that wait for ``source``, a source run of one seed that took ``steps``
    behavior steps: after two-level SARSA's, the SB3 source runs of that seed (their
    budget is ``steps`` times the multiplier) and the target runs of two-level transfer
    and its zero-shot policy; after an SB3 source run, its transfer and zero-shot
    methods' target runs. A target run is never a source of anything.

    >>> p = TransferProtocol(
    ...     methods=("two-level-zero-shot", "dqn-transfer"), seeds=1, target_houses=1
    ... )
    >>> [(t.method, t.house, t.budget) for t in released_by(p, "p", make_rounds(p, "p", 0)[0], 40)]
    [('dqn-transfer', -1, 40), ('two-level-zero-shot', 0, 0)]
    """
    if source.phase != "source":
        return []
    policy_dir = str(policy_dir)
    seed = source.seed
    tasks = []
    if source.method == TRANSFER_METHOD:
        tasks += [
            RunTask(m, seed, -1, protocol, policy_dir, "source", _budget(protocol, steps))
            for m in protocol.sources
            if m in SB3_TRANSFER_METHODS
        ]
    tasks += [
        RunTask(m, seed, house, protocol, policy_dir)
        for m in protocol.methods
        if SOURCE_OF.get(m) == source.method
        for house in range(len(protocol.targets()))
    ]
    return tasks


# ---------------------------------------------------------------- running one task
def _sarsa_config(protocol: TransferProtocol, seed: int, **extra: Any) -> SarsaConfig:
    values = {**dict(protocol.sarsa), **extra, "seed": seed}
    return replace(SarsaConfig(), **values)


def _seed_dir(task: RunTask) -> Path:
    return Path(task.policy_dir) / f"seed-{task.seed}"


def source_outputs(task: RunTask) -> tuple[Path, ...]:
    """The files a source run leaves for the target runs of its seed."""
    folder = _seed_dir(task)
    if task.method == TRANSFER_METHOD:
        return folder / "policy.json", folder / "q_abstract.json"
    return (folder / f"{SB3_TRANSFER_METHODS[task.method]}.zip",)


def _reset_seeds(task: RunTask, n: int, key: int) -> list[int]:
    """The reset seeds of a run's ``n`` episodes in the house keyed ``key``, distinct
    per seed and house (source runs use the key -1)."""
    base = 1_000_003 * (task.seed + 1) + 7919 * (key + 2)
    return [base + i for i in range(n)]


def _house_key(task: RunTask, layout: HouseLayout) -> int:
    """A target house's key: its place in its own family, or for a user's layout
    :func:`~wrra.bench.solvability.name_seed` of its name. Not its place among all the
    targets, so a house gets the same episodes whatever else runs beside it."""
    target = task.protocol.targets()[task.house]
    return target[1] if isinstance(target, tuple) else name_seed(layout.name)


def _target_env(task: RunTask) -> tuple[HouseEnv, Any]:
    target = task.protocol.targets()[task.house]
    if isinstance(target, tuple):
        layout = generate_layout(target[1], family=target[0])
    else:
        layout = load_layout(target)
    p = task.protocol
    env = HouseEnv(layout=layout, max_behaviors=p.max_behaviors, world_config=p.world_preset)
    return env, layout


def _source_env(p: TransferProtocol) -> HouseEnv:
    return HouseEnv(
        family=p.source_family,
        houses=p.source_houses,
        max_behaviors=p.max_behaviors,
        world_config=p.world_preset,
    )


def _source_rows(task: RunTask) -> list[EpisodeRow]:
    p = task.protocol
    outputs = source_outputs(task)
    outputs[0].parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if task.method == TRANSFER_METHOD:
        agent = TwoLevelSarsa(_sarsa_config(p, task.seed))
        records = agent.learn(
            _source_env(p),
            p.source_episodes,
            progress=False,
            reset_seeds=_reset_seeds(task, p.source_episodes, key=-1),
        )
        agent.save(*outputs)
    else:
        env = FlatFeatures(_source_env(p))
        # The unfinished last episode is kept: the source cost is the whole budget.
        model, records = train_sb3(
            SB3_TRANSFER_METHODS[task.method], env, task.budget, task.seed, with_unfinished=True
        )
        model.save(outputs[0])
    # Source houses differ per episode; SPL there is not reported (oracle length 0).
    return rows_from_records(
        records,
        method=task.method,
        seed=task.seed,
        house=SOURCE_HOUSE,
        phase="source",
        oracle_length=0.0,
        seconds=time.perf_counter() - t0,
    )


def _target_rows(task: RunTask) -> list[EpisodeRow]:
    p = task.protocol
    env, layout = _target_env(task)
    oracle_length = oracle_path_length(layout, p.max_behaviors)
    seeds = _reset_seeds(task, p.target_episodes, _house_key(task, layout))
    t0 = time.perf_counter()
    method = task.method
    records: Sequence[Any]
    if method in SB3_METHODS:
        _, records = train_sb3(SB3_METHODS[method], FlatFeatures(env), p.sb3_steps, task.seed)
    elif method in SB3_TRANSFER_METHODS:
        (model_path,) = source_outputs(replace(task, phase="source"))
        _, records = fine_tune_sb3(
            SB3_TRANSFER_METHODS[method], model_path, FlatFeatures(env), p.sb3_steps, task.seed
        )
    elif method in SB3_ZERO_SHOT_METHODS:
        (model_path,) = source_outputs(replace(task, method=SOURCE_OF[method], phase="source"))
        flat = FlatFeatures(env)
        model = load_sb3(SB3_ZERO_SHOT_METHODS[method], model_path, flat, task.seed)
        records = run_sb3_episodes(model, flat, p.target_episodes, reset_seeds=seeds)
    elif method in ("random", "paper-policy", "oracle"):
        if method == "oracle":
            agent: Any = OracleAgent()
        else:
            policy = RandomPolicy() if method == "random" else PaperPolicy()
            agent = PolicyAgent(policy, seed=task.seed)
        guard = p.stall_guard and method != "oracle"
        records = run_episodes(env, agent, p.target_episodes, reset_seeds=seeds, stall_guard=guard)
    elif method == "two-level-zero-shot":
        # π_ab alone: the abstract level always acts and keeps the transferred π_0.
        alone = _sarsa_config(p, task.seed, kappa=math.inf, transfer_kappa=math.inf)
        if p.stall_guard:
            alone = replace(alone, stall_guard=True)
        paths = source_outputs(replace(task, method=TRANSFER_METHOD, phase="source"))
        zero = TwoLevelSarsa.from_transfer(alone, *paths, vocabulary=NAVIGATION)
        records = zero.evaluate(env, p.target_episodes, greedy=False, reset_seeds=seeds)
    else:
        if method == TRANSFER_METHOD:
            paths = source_outputs(replace(task, phase="source"))
            learner = TwoLevelSarsa.from_transfer(
                _sarsa_config(p, task.seed), *paths, vocabulary=NAVIGATION
            )
        else:
            use_abstract = method == "two-level-scratch"
            learner = TwoLevelSarsa(_sarsa_config(p, task.seed, use_abstract=use_abstract))
        records = learner.learn(env, p.target_episodes, progress=False, reset_seeds=seeds)
    return rows_from_records(
        records,
        method=method,
        seed=task.seed,
        house=layout.name,
        phase="target",
        oracle_length=oracle_length,
        seconds=time.perf_counter() - t0,
    )


def run_task(task: RunTask) -> list[EpisodeRow]:
    """Run one task and return its rows (module level, so workers can import it)."""
    if task.phase == "source":
        return _source_rows(task)
    return _target_rows(task)
