"""``wrra bench perception``: place inference and search success over a noise sweep.

Noise levels run from 0 (``"ideal"``) through 1 (``"realistic"``) to 2 (``"hard"``);
a level between two presets interpolates every noise field linearly
(:func:`noise_config`). Cameras always see through open doors. For each level and
agent (the oracle, the paper's policy, the paper's policy with the
``targetLikelyBehind`` rule) every episode on ``eval`` houses records:

* place-inference accuracy: of the steps whose situation says ``inRoom(r)``, the
  share where ``r`` is the true type of the room the robot is in;
* uncertain rate: the share of steps with objects whose situation says
  ``uncertainRoom()``;
* success, wrong belief (``inTargetRoom()`` inferred elsewhere), truncation and
  crashes (an exception in the episode);
* SPL against the oracle's path in the noise-free world.
"""

from __future__ import annotations

import io
import json
import math
import traceback
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wrra.baselines.agents import OracleAgent, PolicyAgent, oracle_path_length
from wrra.bench.metrics import spl
from wrra.envs.config import NOISE_PRESETS, WorldConfig
from wrra.envs.house_env import HouseEnv
from wrra.files import atomic_write_bytes, atomic_write_text
from wrra.kb import constant_name
from wrra.markdown import markdown_table
from wrra.navigation.glimpse_policy import glimpse_policy
from wrra.navigation.paper_policy import PaperPolicy

__all__ = [
    "AGENTS",
    "LEVELS",
    "MAX_LEVEL",
    "PerceptionEpisode",
    "knee",
    "noise_config",
    "run_perception_benchmark",
    "summarize",
    "write_report",
]

#: Noise levels of the default sweep: ideal, halfway, realistic, halfway, hard.
LEVELS: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)
#: The agents compared.
AGENTS: tuple[str, ...] = ("oracle", "paper", "paper+glimpse")
_ANCHORS = ("ideal", "realistic", "hard")


def noise_config(level: float) -> WorldConfig:
    """The world config at noise ``level`` (0 ideal, 1 realistic, 2 hard).

    Between presets every noise field is interpolated linearly; beyond 2 (up to
    :data:`MAX_LEVEL`) it is extrapolated along the realistic-to-hard line, the
    detection probability kept at 0.05 or more, to find where perception breaks.

    >>> noise_config(1.0) == WorldConfig.preset("realistic")
    True
    >>> noise_config(0.5).range_noise_m
    0.015
    >>> round(noise_config(3.0).detection_probability, 6)
    0.5
    """
    if math.isnan(level) or not 0.0 <= level <= MAX_LEVEL:
        raise ValueError(f"noise level must be in [0, {MAX_LEVEL:g}], got {level!r}")
    low = min(int(level), 1)
    frac = level - low
    a, b = NOISE_PRESETS[_ANCHORS[low]], NOISE_PRESETS[_ANCHORS[low + 1]]
    values = {f: round((1 - frac) * a[f][0] + frac * b[f][0], 12) for f in a}
    values["detection_probability"] = max(0.05, values["detection_probability"])
    return WorldConfig(**values)


#: The largest noise level: hard's step from realistic taken twice more.
MAX_LEVEL = 4.0


@dataclass(frozen=True, slots=True)
class PerceptionEpisode:
    """One episode of the sweep."""

    level: float
    agent: str
    house: int
    seed: int
    success: bool
    wrong_belief: bool
    truncated: bool
    crashed: bool
    behaviors: int
    path_length: float
    spl: float
    in_room_steps: int
    correct_steps: int
    uncertain_steps: int
    object_steps: int
    error: str = ""


def _agent(name: str, seed: int) -> Any:

    if name == "oracle":
        return OracleAgent()
    if name == "paper":
        return PolicyAgent(PaperPolicy(), seed=seed)
    if name == "paper+glimpse":
        return PolicyAgent(glimpse_policy(), seed=seed)
    raise ValueError(f"unknown agent {name!r} (agents: {', '.join(AGENTS)})")


def _episode(level: float, agent_name: str, house: int, seed: int, max_behaviors: int):

    env = HouseEnv(family="eval", max_behaviors=max_behaviors, world_config=noise_config(level))
    agent = _agent(agent_name, seed)
    counts = dict(in_room=0, correct=0, uncertain=0, objects=0)
    behaviors, path = 0, 0.0
    terminated = truncated = False
    info: dict[str, Any] = {}

    def score(situation: Any, info: dict[str, Any]) -> None:
        true = info["true_room"]
        rooms = [a.args[0] for a in situation.atoms if a.predicate == "inRoom"]
        if situation.holds("uncertainRoom") or rooms:
            counts["objects"] += 1
        if situation.holds("uncertainRoom"):
            counts["uncertain"] += 1
        for r in rooms:
            counts["in_room"] += 1
            counts["correct"] += int(true is not None and r == constant_name(true))

    try:
        situation, info = env.reset(seed=seed, options={"house": house})
        score(situation, info)
        while not (terminated or truncated):
            behavior = agent(env, situation, tuple(info["valid_behaviors"]))
            situation, _, terminated, truncated, info = env.step(behavior)
            behaviors += 1
            path += float(info["path_length"])
            score(situation, info)
        error = ""
    except Exception:
        error = traceback.format_exc(limit=3)
    crashed = bool(error)
    success = bool(info.get("success")) and not crashed
    try:
        oracle = oracle_path_length(env.layout, max_behaviors) if env.layout is not None else 0.0
    except RuntimeError:  # the noise-free oracle fails here: no SPL reference
        oracle = 0.0
    return PerceptionEpisode(
        level=level,
        agent=agent_name,
        house=house,
        seed=seed,
        success=success,
        wrong_belief=bool(terminated and not success),
        truncated=bool(truncated and not terminated),
        crashed=crashed,
        behaviors=behaviors,
        path_length=path,
        spl=spl(success, path, oracle) if oracle > 0 else 0.0,
        in_room_steps=counts["in_room"],
        correct_steps=counts["correct"],
        uncertain_steps=counts["uncertain"],
        object_steps=counts["objects"],
        error=error,
    )


def run_perception_benchmark(
    houses: int = 20,
    seeds: int = 3,
    levels: Sequence[float] = LEVELS,
    agents: Sequence[str] = AGENTS,
    max_behaviors: int = 60,
) -> list[PerceptionEpisode]:
    """Every (level, agent, house, seed) episode of the sweep, in that order."""
    for name in agents:
        if name not in AGENTS:
            raise ValueError(f"unknown agent {name!r} (agents: {', '.join(AGENTS)})")
    for level in levels:
        noise_config(level)  # reject a bad level before any work
    return [
        _episode(float(level), name, house, seed, max_behaviors)
        for level in levels
        for name in agents
        for house in range(houses)
        for seed in range(seeds)
    ]


def summarize(episodes: Sequence[PerceptionEpisode]) -> list[dict[str, Any]]:
    """One row per (level, agent): rates over its episodes."""
    groups: dict[tuple[float, str], list[PerceptionEpisode]] = {}
    for e in episodes:
        groups.setdefault((e.level, e.agent), []).append(e)
    rows = []
    for (level, agent), es in groups.items():
        n = len(es)
        in_room = sum(e.in_room_steps for e in es)
        objects = sum(e.object_steps for e in es)
        rows.append(
            {
                "level": level,
                "agent": agent,
                "episodes": n,
                "success": sum(e.success for e in es) / n,
                "wrong_belief": sum(e.wrong_belief for e in es) / n,
                "truncated": sum(e.truncated for e in es) / n,
                "crashed": sum(e.crashed for e in es),
                "accuracy": in_room and sum(e.correct_steps for e in es) / in_room,
                "uncertain": objects and sum(e.uncertain_steps for e in es) / objects,
                "spl": float(np.mean([e.spl for e in es])),
                "behaviors": float(np.mean([e.behaviors for e in es])),
            }
        )
    return rows


def knee(levels: Sequence[float], values: Sequence[float]) -> float | None:
    """The level where a curve bends most: the point farthest from the chord joining
    its ends (the "Kneedle" rule); ``None`` with fewer than three points or a curve
    that stays within 0.005 of that chord (no knee)."""
    x = np.asarray(levels, dtype=float)
    y = np.asarray(values, dtype=float)
    if len(x) < 3:
        return None
    dx, dy = x[-1] - x[0], y[-1] - y[0]
    norm = math.hypot(dx, dy) or 1.0
    dist = np.abs(dy * (x - x[0]) - dx * (y - y[0])) / norm
    if dist.max() < 0.005:
        return None
    return float(x[int(np.argmax(dist))])


def _fmt(v: Any) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def write_report(
    episodes: Sequence[PerceptionEpisode], out_dir: str | Path
) -> tuple[Path, Path, Path]:
    """Write ``perception.md`` (table and knees), ``perception.json`` (every
    episode) and ``perception.png`` (accuracy and success against the level)."""

    out = Path(out_dir)
    rows = summarize(episodes)
    header = list(rows[0]) if rows else []
    table = markdown_table(header, [[_fmt(r[k]) for k in header] for r in rows])
    lines = ["# Perception under noise", "", table, ""]
    for agent in dict.fromkeys(r["agent"] for r in rows):
        mine = sorted((r for r in rows if r["agent"] == agent), key=lambda r: r["level"])
        k = knee([r["level"] for r in mine], [r["accuracy"] for r in mine])
        s = knee([r["level"] for r in mine], [r["success"] for r in mine])
        lines.append(f"- {agent}: knee of the accuracy curve at level {k}, of success at {s}")
    md = out / "perception.md"
    atomic_write_text(md, "\n".join(lines) + "\n")
    js = out / "perception.json"
    atomic_write_text(js, json.dumps([asdict(e) for e in episodes], indent=1) + "\n")
    png = out / "perception.png"
    _plot(rows, png)
    return md, js, png


def _plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for agent in dict.fromkeys(r["agent"] for r in rows):
        mine = sorted((r for r in rows if r["agent"] == agent), key=lambda r: r["level"])
        x = [r["level"] for r in mine]
        for ax, key in zip(axes, ("accuracy", "success", "wrong_belief"), strict=True):
            ax.plot(x, [r[key] for r in mine], marker="o", label=agent)
    for ax, title in zip(
        axes, ("place-inference accuracy", "success", "wrong belief"), strict=True
    ):
        ax.set_title(title)
        ax.set_xlabel("noise level (0 ideal, 1 realistic, 2 hard)")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower left")
    fig.tight_layout()

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
