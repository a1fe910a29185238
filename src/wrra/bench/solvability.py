"""Validity means solvable: generated houses either validate and are solved, or are
rejected with a reason.

For each house of a generator family, :func:`run_solvability` takes the seed's first
draw (:func:`~wrra.envs.generator.draw_layout`, what
:func:`~wrra.envs.generator.generate_layout` returns when that draw is valid) and
validates it: a :class:`~wrra.errors.LayoutError` counts as *rejected*, with the
faults (each naming the place). Every valid house gets one episode of the oracle
(:class:`~wrra.baselines.agents.OracleAgent`) and one of the paper's hand-written
policy in :class:`~wrra.envs.house_env.HouseEnv`; an episode that does not reach the
target room counts as *failed*, with the house and the reason (the last behavior
failure, or how the episode ended). :func:`run_layout_solvability` does the same for
a user's own houses (files or presets), and both take a sensor-noise preset, so that
"valid means solvable" can be checked under the noise a benchmark runs.
``wrra bench solvability`` prints the report.
"""

from __future__ import annotations

import os
import zlib
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from wrra.baselines.agents import OracleAgent, PolicyAgent
from wrra.envs.config import NOISE_PRESETS
from wrra.envs.generator import FAMILIES, draw_layout
from wrra.envs.house_env import HouseEnv
from wrra.envs.layout_types import HouseLayout
from wrra.envs.presets import load_layout
from wrra.errors import ConfigError, LayoutError
from wrra.markdown import markdown_table
from wrra.navigation.paper_policy import PaperPolicy

__all__ = [
    "AGENTS",
    "HouseResult",
    "SolvabilityReport",
    "format_report",
    "name_seed",
    "run_layout_solvability",
    "run_solvability",
]

#: The agents every valid house is tried with.
AGENTS: tuple[str, ...] = ("oracle", "paper")


@dataclass(frozen=True, slots=True)
class HouseResult:
    """How one agent did in one house.

    Attributes:
        house: The house's seed in its family (also its episodes' seed), or its
            position in a list of layouts (whose episodes' seed is
            :func:`name_seed` of its name).
        name: The layout's name (for a generated house the generator rejected, empty;
            for a file that does not load, the path as given).
        agent: ``"oracle"`` or ``"paper"``; ``""`` for a rejected house.
        status: ``"solved"``, ``"rejected"`` or ``"failed"``.
        reason: Why the house was rejected or the episode failed; empty when solved.
        behaviors: Behaviors of the episode (0 for a rejected house).
        seed: The episode's reset seed (``None`` for a rejected house).
    """

    house: int
    name: str
    agent: str
    status: str
    reason: str = ""
    behaviors: int = 0
    seed: int | None = None


@dataclass(frozen=True, slots=True)
class SolvabilityReport:
    """Every house's results in a family, or in a list of layouts.

    Attributes:
        family: The generator family; empty for a user's list of layouts.
        houses: How many houses were tried.
        results: Each house's rejection, or each agent's episode in it.
        world_preset: The sensor-noise preset the episodes ran under (``"ideal"``:
            HouseEnv's noise-free default).
        episodes: Episodes per agent in each valid house; :meth:`counts` counts
            solved and failed episodes, and rejected houses.
    """

    family: str
    houses: int
    results: tuple[HouseResult, ...]
    world_preset: str = "ideal"
    episodes: int = 1

    def counts(self, agent: str) -> dict[str, int]:
        """Solved and failed episodes of ``agent`` (one a house unless ``episodes``
        says more), and rejected houses."""
        c = Counter(r.status for r in self.results if r.agent in (agent, ""))
        return {k: c.get(k, 0) for k in ("solved", "rejected", "failed")}

    @property
    def failures(self) -> tuple[HouseResult, ...]:
        """The failed episodes, by house."""
        return tuple(r for r in self.results if r.status == "failed")

    @property
    def rejected(self) -> tuple[HouseResult, ...]:
        """The houses the generator or validation rejected."""
        return tuple(r for r in self.results if r.status == "rejected")


def _episode(env: Any, agent: Any, seed: int) -> tuple[bool, str, int]:
    """One episode: success, the reason it failed, and its behaviors."""
    situation, info = env.reset(seed=seed)
    last_failure = ""
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        behavior = agent(env, situation, tuple(info["valid_behaviors"]))
        situation, _, terminated, truncated, info = env.step(behavior)
        steps += 1
        if info.get("failure"):
            last_failure = f"{behavior}: {info['failure']}"
    if info["success"]:
        return True, "", steps
    end = "wrong room believed" if terminated else f"truncated after {steps} behaviors"
    return False, end + (f" (last failure {last_failure})" if last_failure else ""), steps


def _tried(
    draws: Iterator[tuple[int, str, Callable[[], HouseLayout]]],
    max_behaviors: int,
    world_preset: str | None,
    seed_of: Callable[[int, HouseLayout], int],
    episodes: int,
) -> list[HouseResult]:
    """Each house rejected with its faults, or each agent's ``episodes`` in it, the
    k-th reset and sampled with ``seed_of(house, layout) + k``."""
    results: list[HouseResult] = []
    for house, label, draw in draws:
        try:
            layout = draw()
        except LayoutError as exc:
            results.append(HouseResult(house, label, "", "rejected", "; ".join(exc.faults)))
            continue
        env = HouseEnv(layout=layout, max_behaviors=max_behaviors, world_config=world_preset)
        for k in range(episodes):
            seed = seed_of(house, layout) + k
            agents = {"oracle": OracleAgent(), "paper": PolicyAgent(PaperPolicy(), seed=seed)}
            for name in AGENTS:
                ok, reason, steps = _episode(env, agents[name], seed=seed)
                status = "solved" if ok else "failed"
                results.append(HouseResult(house, layout.name, name, status, reason, steps, seed))
        env.close()
    return results


def _check_episodes(episodes: int) -> None:
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ConfigError(f"episodes: expected a whole number >= 1, got {episodes!r}")


def _checked_preset(world_preset: str | None) -> str | None:
    if world_preset is not None and world_preset not in NOISE_PRESETS:
        raise ConfigError(
            f"world_preset: unknown preset {world_preset!r} (presets: {', '.join(NOISE_PRESETS)})"
        )
    return world_preset


def run_solvability(
    family: str,
    houses: int,
    *,
    start: int = 0,
    max_behaviors: int = 60,
    world_preset: str | None = None,
    episodes: int = 1,
) -> SolvabilityReport:
    """Run the oracle and the paper policy on houses ``start .. start + houses - 1``.

    Args:
        family: A generator family (:data:`wrra.envs.generator.FAMILIES`).
        houses: How many houses.
        start: The first house's seed.
        max_behaviors: The episode's behavior limit.
        world_preset: A sensor-noise preset (:data:`wrra.envs.config.NOISE_PRESETS`);
            ``None`` is HouseEnv's noise-free default.
        episodes: Episodes per agent in each valid house (house h's k-th is reset
            with seed ``h + k``; under noise, one episode is a sample).

    Raises:
        LayoutError: ``family`` is not a generator family.
        ConfigError: ``world_preset`` is not a preset, or ``episodes`` < 1.
    """

    if family not in FAMILIES:
        raise LayoutError(f"family: unknown family {family!r} (families: {', '.join(FAMILIES)})")
    preset = _checked_preset(world_preset)
    _check_episodes(episodes)

    def draw(seed: int) -> HouseLayout:
        return draw_layout(seed, family=family).validate()

    draws = ((h, "", lambda h=h: draw(h)) for h in range(start, start + houses))
    results = _tried(draws, max_behaviors, preset, lambda house, _layout: house, episodes)
    return SolvabilityReport(family, houses, tuple(results), preset or "ideal", episodes)


def run_layout_solvability(
    layouts: Sequence[str | os.PathLike[str] | HouseLayout],
    *,
    max_behaviors: int = 60,
    world_preset: str | None = None,
    episodes: int = 1,
) -> SolvabilityReport:
    """Run the oracle and the paper policy in each of a user's houses.

    A file that does not load, or a layout that does not validate, counts as
    rejected with its faults; the others are tried as generated houses are. A
    house's episodes are reset and sampled with :func:`name_seed` of its name, so
    adding, removing or reordering files leaves the others' results as they were.

    Args:
        layouts: Layout JSON files, preset names or layouts.
        max_behaviors: The episode's behavior limit.
        world_preset: A sensor-noise preset; ``None`` is HouseEnv's noise-free default.
        episodes: Episodes per agent in each valid house (seeds ``name_seed + k``).

    Raises:
        ConfigError: ``world_preset`` is not a preset, ``episodes`` < 1, or no layout
            was given.
    """
    if not layouts:
        raise ConfigError("layouts: give at least one layout file or preset name")
    preset = _checked_preset(world_preset)
    _check_episodes(episodes)
    draws = (
        (
            i,
            spec.name if isinstance(spec, HouseLayout) else os.fspath(spec),
            lambda spec=spec: load_layout(spec),
        )
        for i, spec in enumerate(layouts)
    )
    results = _tried(
        draws, max_behaviors, preset, lambda _house, layout: name_seed(layout.name), episodes
    )
    return SolvabilityReport("", len(layouts), tuple(results), preset or "ideal", episodes)


def name_seed(name: str) -> int:
    """The episode seed of a house named ``name``: its CRC-32, so that a house's
    episodes do not depend on which other houses are tried with it, or in what order.

    >>> name_seed("paper") == name_seed("paper") != name_seed("ranch")
    True
    """
    return zlib.crc32(name.encode("utf-8"))


def _label(r: HouseResult) -> str:
    """`` (name)`` for a rejected house, unless its faults start with it already (a
    file's faults name its path)."""
    return f" ({r.name})" if r.name and not r.reason.startswith(r.name) else ""


def format_report(report: SolvabilityReport) -> str:
    """The counts per agent, then each rejected house and each failure."""
    rows = [[agent, *map(str, report.counts(agent).values())] for agent in AGENTS]
    what = f"{report.family!r} houses" if report.family else "given layouts"
    per = "" if report.episodes == 1 else f", {report.episodes} episodes per agent and house"
    lines = [
        f"Solvability of {report.houses} {what}, {report.world_preset!r} sensors{per}",
        "",
        markdown_table(["agent", "solved", "rejected", "failed"], rows),
    ]
    if report.rejected:
        lines += ["", "Rejected:"]
        lines += [f"- house {r.house}{_label(r)}: {r.reason}" for r in report.rejected]
    if report.failures:
        lines += ["", "Failed:"]
        seed = (lambda r: "") if report.episodes == 1 else (lambda r: f", seed {r.seed}")
        lines += [
            f"- {r.agent}, house {r.house} ({r.name}{seed(r)}): {r.reason}" for r in report.failures
        ]
    return "\n".join(lines)
