"""The paper's case study: the hand-written generic abstract policy in the paper's house.

From the start in the living room, target Kitchen, the robot meets the paper's
situations 1 to 5 in order (section 3, Fig. 4): ``findDoor()``, ``goToDoor(d1)``,
``goToNextPlace(p2)``, ``exploration()``, then ``inRoom(kitchen) ∧ inTargetRoom()``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import gymnasium

from wrra.envs.render import save_png
from wrra.navigation.paper_policy import PaperPolicy
from wrra.relational.abstraction import abstract
from wrra.relational.logic import Atom, Situation

__all__ = ["CaseStudyStep", "format_case_study", "run_case_study"]


@dataclass(frozen=True, slots=True)
class CaseStudyStep:
    """One decision of the case study (the last one has no behavior)."""

    index: int
    situation: Situation
    abstract: Situation
    behavior: Atom | None
    objects: tuple[tuple[str, str], ...]
    """``(object id, class)`` of the objects of the current place."""
    posterior: dict[str, float] = field(default_factory=dict)
    believed_room: str | None = None
    outcome: str | None = None
    """How the behavior that led here ended (``None`` for the first step)."""


def _choose(policy, situation: Situation, valid: tuple[Atom, ...]) -> Atom:
    probs = policy.probabilities(situation, valid)
    # The most probable behavior; ties go to the first in text order (deterministic).
    return max(sorted(valid, key=str), key=lambda b: probs.get(b, 0.0))


def run_case_study(
    policy=None,
    env_id: str = "wrra/PaperHouse-v0",
    seed: int = 0,
    max_steps: int = 30,
    render_dir: str | Path | None = None,
) -> tuple[list[CaseStudyStep], bool]:
    """Run ``policy`` (default: the paper's :class:`~wrra.navigation.paper_policy.PaperPolicy`)
    greedily and return the steps met and whether the target room was truly reached.

    With ``render_dir``, one PNG per step (``step_00.png``, ...) shows the house, the
    trajectory so far and the semantic map.
    """
    policy = policy if policy is not None else PaperPolicy()
    env = gymnasium.make(env_id, render_mode="rgb_array" if render_dir else None)
    base = env.unwrapped
    out = None
    if render_dir is not None:
        out = Path(render_dir)
        out.mkdir(parents=True, exist_ok=True)
    situation, info = env.reset(seed=seed)
    steps: list[CaseStudyStep] = []
    outcome = None
    success = False
    for index in range(max_steps + 1):
        if out is not None:
            save_png(env.render(), out / f"step_{index:02d}.png")
        valid = info["valid_behaviors"]
        behavior = _choose(policy, situation, valid) if valid else None
        steps.append(
            CaseStudyStep(
                index=index + 1,
                situation=situation,
                abstract=abstract(situation),
                behavior=behavior,
                objects=base.perception.objects(),
                posterior=dict(info["posterior"]),
                believed_room=info["believed_room"],
                outcome=outcome,
            )
        )
        if behavior is None or index == max_steps:
            break
        situation, _, _, truncated, info = env.step(behavior)
        outcome = info["outcome"]
        success = bool(info["success"])
        if truncated:
            break
    env.close()
    return steps, success


def format_case_study(steps: list[CaseStudyStep], success: bool) -> str:
    """The steps as text in the paper's notation, with place-inference tables."""
    lines: list[str] = []
    for step in steps:
        lines.append(f"Situation {step.index}: {step.situation}")
        lines.append(f"  abstract:  {step.abstract}")
        if step.objects:
            seen = ", ".join(f"{cls} ({oid})" for oid, cls in step.objects)
            lines.append(f"  objects in this place: {seen}")
            lines.append("  place inference P(room | objects):")
            for room, p in sorted(step.posterior.items(), key=lambda kv: -kv[1]):
                lines.append(f"    {room:<12} {p:.6f}")
        if step.behavior is not None:
            lines.append(f"  behavior:  {step.behavior}")
    verdict = "reached" if success else "NOT reached"
    lines.append(f"Target room {verdict} after {len(steps) - 1} behaviors.")
    return "\n".join(lines)
