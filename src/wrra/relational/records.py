"""Per-episode records of a learner's run."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from wrra.relational.logic import Atom

__all__ = ["EpisodeRecord"]


@dataclass(frozen=True, slots=True)
class EpisodeRecord:
    """One episode of ``learn`` or ``evaluate``.

    Attributes:
        episode: index of the episode in the agent's life (learning episodes count
            on across ``learn`` calls; evaluation episodes are numbered from 0).
        episode_return: sum of the rewards.
        success: ``info["success"]`` of the last step, else whether it terminated.
        behaviors: number of behaviors executed (env steps).
        ticks: sum of ``info["ticks"]`` (physics ticks), 0 when the env has none.
        path_length: sum of ``info["path_length"]`` (metres), 0 when absent.
        n_abstract: actions chosen from the abstract policy π_ab.
        n_ground: actions chosen from the ground table Q_g.
        seed: the seed given to ``env.reset``.
        truncated: the episode ended by truncation, not termination.
        levels: one letter per action, ``"a"`` (abstract) or ``"g"`` (ground).
        actions: the behaviors executed, in order.
    """

    episode: int
    episode_return: float
    success: bool
    behaviors: int
    ticks: int
    path_length: float
    n_abstract: int
    n_ground: int
    seed: int | None
    truncated: bool = False
    levels: str = ""
    actions: tuple[Atom, ...] = field(default=(), repr=False)

    def as_row(self) -> dict[str, Any]:
        """The scalar fields as a flat dict (``"return"`` for the return), for CSV."""
        return {
            "episode": self.episode,
            "return": self.episode_return,
            "success": self.success,
            "behaviors": self.behaviors,
            "ticks": self.ticks,
            "path_length": self.path_length,
            "n_abstract": self.n_abstract,
            "n_ground": self.n_ground,
            "seed": self.seed,
            "truncated": self.truncated,
        }
