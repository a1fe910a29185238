"""stable-baselines3 agents (DQN, PPO, MaskablePPO) on :class:`FlatFeatures`.

They learn with the libraries' own ``learn``; a callback records one
:class:`~wrra.relational.sarsa.EpisodeRecord`-like dict per finished episode from the
env's ``info`` so that their learning curves are comparable with the tabular
learners', step for step. torch and SB3 are imported here only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium

__all__ = ["SB3_ALGOS", "SB3Episode", "make_sb3", "train_sb3"]

SB3_ALGOS: tuple[str, ...] = ("dqn", "ppo", "maskable_ppo")

# Small networks and short rollouts: the flat task has a few dozen binary features and
# episodes of a few to a few dozen steps, and budgets here are thousands of steps.
_DEFAULTS: dict[str, dict[str, Any]] = {
    "dqn": {
        "learning_rate": 1e-3,
        "buffer_size": 20_000,
        "learning_starts": 100,
        "batch_size": 64,
        "train_freq": 1,
        "target_update_interval": 250,
        "exploration_fraction": 0.3,
        "exploration_final_eps": 0.05,
        "gamma": 0.95,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
    "ppo": {
        "learning_rate": 3e-4,
        "n_steps": 128,
        "batch_size": 64,
        "n_epochs": 4,
        "gamma": 0.95,
        "ent_coef": 0.01,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
}
_DEFAULTS["maskable_ppo"] = dict(_DEFAULTS["ppo"])


@dataclass(frozen=True, slots=True)
class SB3Episode:
    """One finished training episode of an SB3 agent."""

    episode: int
    return_: float
    success: bool
    behaviors: int
    ticks: int
    path_length: float
    route_length: float
    behavior_steps: int
    """Behavior steps of the whole run up to and including this episode."""


def _require_sb3() -> None:
    try:
        import sb3_contrib  # noqa: F401
        import stable_baselines3  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "the SB3 baselines need the 'baselines' extra: "
            "pip install torch==2.13.0 && pip install 'wrra[baselines]'"
        ) from exc


def make_sb3(algo: str, env: gymnasium.Env, seed: int, **overrides: Any):
    """A fresh SB3 model of ``algo`` (``"dqn"``, ``"ppo"`` or ``"maskable_ppo"``) on ``env``.

    ``env`` must be a :class:`~wrra.navigation.flat_features.FlatFeatures` env (or any env
    with ``action_masks()`` for MaskablePPO). Keyword overrides replace the defaults.
    """
    _require_sb3()
    if algo not in SB3_ALGOS:
        raise ValueError(f"unknown SB3 algorithm {algo!r}; expected one of {SB3_ALGOS}")
    import torch

    # One thread per agent: benchmark runs are parallel across processes instead.
    torch.set_num_threads(1)
    kwargs = {**_DEFAULTS[algo], **overrides}
    if algo == "dqn":
        from stable_baselines3 import DQN

        return DQN("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **kwargs)
    if algo == "ppo":
        from stable_baselines3 import PPO

        return PPO("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **kwargs)
    from sb3_contrib import MaskablePPO

    return MaskablePPO("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **kwargs)


def _episode_callback(on_episode: Callable[[SB3Episode], None]):
    from stable_baselines3.common.callbacks import BaseCallback

    class _Recorder(BaseCallback):
        """Turns finished episodes in ``infos`` into :class:`SB3Episode` values."""

        def __init__(self) -> None:
            super().__init__()
            self.episodes = 0
            self.returns = 0.0

        def _on_step(self) -> bool:
            rewards = self.locals["rewards"]
            self.returns += float(rewards[0])
            if bool(self.locals["dones"][0]):
                info = self.locals["infos"][0]
                on_episode(
                    SB3Episode(
                        episode=self.episodes,
                        return_=self.returns,
                        success=bool(info.get("success", False)),
                        behaviors=int(info.get("behaviors", 0)),
                        ticks=int(info.get("total_ticks", 0)),
                        path_length=float(info.get("total_path_length", 0.0)),
                        route_length=float(info.get("route_length", 0.0)),
                        behavior_steps=int(self.num_timesteps),
                    )
                )
                self.episodes += 1
                self.returns = 0.0
            return True

    return _Recorder()


def train_sb3(
    algo: str,
    env: gymnasium.Env,
    total_steps: int,
    seed: int,
    on_episode: Callable[[SB3Episode], None] | None = None,
    **overrides: Any,
) -> tuple[Any, list[SB3Episode]]:
    """Train ``algo`` on ``env`` for ``total_steps`` behavior steps.

    Returns the model and the episodes that finished during training, in order.
    """
    if total_steps < 1:
        raise ValueError(f"train_sb3: total_steps must be >= 1, got {total_steps}")
    episodes: list[SB3Episode] = []

    def record(ep: SB3Episode) -> None:
        episodes.append(ep)
        if on_episode is not None:
            on_episode(ep)

    model = make_sb3(algo, env, seed, **overrides)
    model.learn(total_timesteps=int(total_steps), callback=_episode_callback(record))
    return model, episodes
