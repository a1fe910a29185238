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
failure, or how the episode ended). ``wrra bench solvability`` prints the report.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

from wrra.baselines.agents import OracleAgent, PolicyAgent
from wrra.envs.generator import FAMILIES, draw_layout
from wrra.envs.house_env import HouseEnv
from wrra.errors import LayoutError
from wrra.markdown import markdown_table
from wrra.navigation.paper_policy import PaperPolicy

__all__ = [
    "AGENTS",
    "HouseResult",
    "SolvabilityReport",
    "format_report",
    "run_solvability",
]

#: The agents every valid house is tried with.
AGENTS: tuple[str, ...] = ("oracle", "paper")


@dataclass(frozen=True, slots=True)
class HouseResult:
    """How one agent did in one house.

    Attributes:
        house: The house's seed in its family.
        name: The layout's name (empty when the generator rejected the house).
        agent: ``"oracle"`` or ``"paper"``; ``""`` for a rejected house.
        status: ``"solved"``, ``"rejected"`` or ``"failed"``.
        reason: Why the house was rejected or the episode failed; empty when solved.
        behaviors: Behaviors of the episode (0 for a rejected house).
    """

    house: int
    name: str
    agent: str
    status: str
    reason: str = ""
    behaviors: int = 0


@dataclass(frozen=True, slots=True)
class SolvabilityReport:
    """Every house's results in a family."""

    family: str
    houses: int
    results: tuple[HouseResult, ...]

    def counts(self, agent: str) -> dict[str, int]:
        """Solved, rejected and failed houses for ``agent``."""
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


def run_solvability(
    family: str, houses: int, *, start: int = 0, max_behaviors: int = 60
) -> SolvabilityReport:
    """Run the oracle and the paper policy on houses ``start .. start + houses - 1``.

    Args:
        family: A generator family (:data:`wrra.envs.generator.FAMILIES`).
        houses: How many houses.
        start: The first house's seed.
        max_behaviors: The episode's behavior limit.

    Raises:
        LayoutError: ``family`` is not a generator family.
    """

    if family not in FAMILIES:
        raise LayoutError(f"family: unknown family {family!r} (families: {', '.join(FAMILIES)})")
    results: list[HouseResult] = []
    for house in range(start, start + houses):
        try:
            layout = draw_layout(house, family=family)
            layout.validate()
        except LayoutError as exc:
            results.append(HouseResult(house, "", "", "rejected", "; ".join(exc.faults)))
            continue
        env = HouseEnv(layout=layout, max_behaviors=max_behaviors)
        agents = {"oracle": OracleAgent(), "paper": PolicyAgent(PaperPolicy(), seed=house)}
        for name in AGENTS:
            ok, reason, steps = _episode(env, agents[name], seed=house)
            status = "solved" if ok else "failed"
            results.append(HouseResult(house, layout.name, name, status, reason, steps))
        env.close()
    return SolvabilityReport(family, houses, tuple(results))


def format_report(report: SolvabilityReport) -> str:
    """The counts per agent, then each rejected house and each failure."""
    rows = [[agent, *map(str, report.counts(agent).values())] for agent in AGENTS]
    lines = [
        f"Solvability of {report.houses} {report.family!r} houses",
        "",
        markdown_table(["agent", "solved", "rejected", "failed"], rows),
    ]
    if report.rejected:
        lines += ["", "Rejected:"]
        lines += [f"- house {r.house}: {r.reason}" for r in report.rejected]
    if report.failures:
        lines += ["", "Failed:"]
        lines += [f"- {r.agent}, house {r.house} ({r.name}): {r.reason}" for r in report.failures]
    return "\n".join(lines)
