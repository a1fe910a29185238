"""stable-baselines3 agents (DQN, PPO, MaskablePPO) on :class:`FlatFeatures`.

They learn with the libraries' own ``learn``; a callback turns each finished episode's
``info`` into an :class:`~wrra.relational.records.EpisodeRecord`, the record type of
every learner here, so their learning curves compare with the tabular learners' step
for step. A budget of N behavior steps means N env steps: PPO's rollout length is
chosen to divide N (:func:`rollout_steps`). A model saved after training on source
houses is fine-tuned on a target with :func:`fine_tune_sb3`; the flat features mean
the same in every house, so the network's inputs keep their meaning. torch and SB3
are imported here only.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import gymnasium

from wrra.relational.records import EpisodeRecord

__all__ = [
    "FINE_TUNE",
    "SB3_ALGOS",
    "fine_tune_sb3",
    "load_sb3",
    "make_sb3",
    "rollout_steps",
    "run_sb3_episodes",
    "train_sb3",
]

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


#: Changes for fine-tuning a pre-trained model: DQN starts from little exploration,
#: since its network already acts; PPO keeps its own entropy bonus.
FINE_TUNE: dict[str, dict[str, Any]] = {
    "dqn": {"exploration_initial_eps": 0.2, "exploration_final_eps": 0.05},
    "ppo": {},
    "maskable_ppo": {},
}


def rollout_steps(total_steps: int, preferred: int = 128, smallest: int = 16) -> int:
    """PPO's ``n_steps`` for a budget: the largest divisor of ``total_steps`` up to
    ``preferred`` (at least ``smallest``), so ``learn`` runs exactly ``total_steps``;
    else ``preferred``, and the last partial rollout is stopped at the budget.

    >>> rollout_steps(400), rollout_steps(2000), rollout_steps(64), rollout_steps(7919)
    (100, 125, 64, 128)
    """
    if total_steps <= preferred:
        return max(1, int(total_steps))
    for d in range(preferred, smallest - 1, -1):
        if total_steps % d == 0:
            return d
    return preferred


def _algo_class(algo: str) -> Any:
    _require_sb3()
    if algo not in SB3_ALGOS:
        raise ValueError(f"unknown SB3 algorithm {algo!r}; expected one of {SB3_ALGOS}")
    if algo == "dqn":
        from stable_baselines3 import DQN

        return DQN
    if algo == "ppo":
        from stable_baselines3 import PPO

        return PPO
    from sb3_contrib import MaskablePPO

    return MaskablePPO


def _budget_settings(algo: str, total_steps: int | None) -> dict[str, Any]:
    if algo == "dqn" or total_steps is None:
        return {}
    n_steps = rollout_steps(total_steps)
    # Minibatches that split the rollout evenly (SB3 warns about a ragged last one).
    batch = next((d for d in range(64, 7, -1) if n_steps % d == 0), min(64, n_steps))
    return {"n_steps": n_steps, "batch_size": batch}


def _require_sb3() -> None:
    try:
        import sb3_contrib  # noqa: F401
        import stable_baselines3  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "the SB3 baselines need the 'baselines' extra: "
            "pip install torch==2.13.0 && pip install 'wrra[baselines]'"
        ) from exc


def make_sb3(
    algo: str, env: gymnasium.Env, seed: int, total_steps: int | None = None, **overrides: Any
):
    """A fresh SB3 model of ``algo`` (``"dqn"``, ``"ppo"`` or ``"maskable_ppo"``) on ``env``.

    ``env`` must be a :class:`~wrra.navigation.flat_features.FlatFeatures` env (or any env
    with ``action_masks()`` for MaskablePPO). With ``total_steps`` PPO's rollout fits
    that budget. Keyword overrides replace the defaults.
    """
    cls = _algo_class(algo)
    import torch

    # One thread per agent: benchmark runs are parallel across processes instead.
    torch.set_num_threads(1)
    kwargs = {**_DEFAULTS[algo], **_budget_settings(algo, total_steps), **overrides}
    return cls("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **kwargs)


def load_sb3(
    algo: str,
    path: str | os.PathLike[str],
    env: gymnasium.Env,
    seed: int,
    total_steps: int | None = None,
    **overrides: Any,
):
    """A model saved by ``model.save(path)``, on ``env``, ready for more ``learn``.

    The replay buffer (DQN) is not saved, so it starts empty; PPO's rollout is fitted
    to ``total_steps``; ``overrides`` replace saved settings (see :data:`FINE_TUNE`).
    """
    cls = _algo_class(algo)
    import torch

    torch.set_num_threads(1)
    kwargs = {**_budget_settings(algo, total_steps), **overrides}
    model = cls.load(path, env=env, device="cpu", **kwargs)
    # load() applies the overrides before building the model (DQN's exploration
    # schedule, PPO's rollout buffer), so they take effect.
    model.set_random_seed(seed)
    return model


def _record(index: int, total: float, info: dict[str, Any], truncated: bool) -> EpisodeRecord:
    return EpisodeRecord(
        episode=index,
        episode_return=total,
        success=bool(info.get("success", False)),
        behaviors=int(info.get("behaviors", 0)),
        ticks=int(info.get("total_ticks", 0)),
        path_length=float(info.get("total_path_length", 0.0)),
        n_abstract=0,
        n_ground=0,
        seed=None,
        truncated=truncated,
    )


def _rollout_complete(local: dict[str, Any]) -> bool:
    """Whether the step SB3 just took ends its rollout (``collect_rollouts``' locals)."""
    if "n_rollout_steps" in local:  # PPO, MaskablePPO: counted before the increment
        return int(local["n_steps"]) + 1 >= int(local["n_rollout_steps"])
    freq = local.get("train_freq")  # DQN: a rollout of train_freq steps
    if freq is not None and getattr(freq.unit, "value", None) == "step":
        return int(local["num_collected_steps"]) >= int(freq.frequency)
    return False


def _episode_callback(on_episode: Callable[[EpisodeRecord], None], total_steps: int):
    from stable_baselines3.common.callbacks import BaseCallback

    class _Recorder(BaseCallback):
        """Records finished episodes from ``infos``; stops at exactly ``total_steps``."""

        def __init__(self) -> None:
            super().__init__()
            self.episodes = 0
            self.returns = 0.0
            self.start = 0
            self.last_info: dict[str, Any] = {}

        def _on_training_start(self) -> None:
            self.start = int(self.num_timesteps)

        def _on_step(self) -> bool:
            self.returns += float(self.locals["rewards"][0])
            info = self.locals["infos"][0]
            self.last_info = info
            if bool(self.locals["dones"][0]):
                truncated = bool(info.get("TimeLimit.truncated", False))
                on_episode(_record(self.episodes, self.returns, info, truncated))
                self.episodes += 1
                self.returns = 0.0
                self.last_info = {}
            elapsed = int(self.num_timesteps) - self.start
            # At the budget, stop, unless this step completes a rollout: then SB3
            # stores it, learns from the rollout and ends at the budget by itself
            # (stopping here would drop the budget's last update). Only a rollout
            # longer than the budget's remainder gets past the budget.
            return elapsed < total_steps or (
                elapsed == total_steps and _rollout_complete(self.locals)
            )

        def unfinished(self) -> EpisodeRecord | None:
            """The episode the budget cut short, if any (not a success)."""
            if not self.last_info:
                return None
            return _record(self.episodes, self.returns, {**self.last_info, "success": False}, True)

    return _Recorder()


def _learn(
    model: Any, total_steps: int, on_episode, with_unfinished: bool = False
) -> list[EpisodeRecord]:
    episodes: list[EpisodeRecord] = []

    def record(ep: EpisodeRecord) -> None:
        episodes.append(ep)
        if on_episode is not None:
            on_episode(ep)

    callback = _episode_callback(record, int(total_steps))
    model.learn(total_timesteps=int(total_steps), callback=callback, reset_num_timesteps=True)
    last = callback.unfinished() if with_unfinished else None
    if last is not None:
        record(last)
    return episodes


def train_sb3(
    algo: str,
    env: gymnasium.Env,
    total_steps: int,
    seed: int,
    on_episode: Callable[[EpisodeRecord], None] | None = None,
    with_unfinished: bool = False,
    **overrides: Any,
) -> tuple[Any, list[EpisodeRecord]]:
    """Train a fresh ``algo`` model on ``env`` for exactly ``total_steps`` behavior steps.

    Returns the model and the episodes that finished during training, in order; with
    ``with_unfinished`` also the last episode the budget cut short (a failure marked
    truncated), so that the records' behaviors add up to ``total_steps``.
    """
    if total_steps < 1:
        raise ValueError(f"train_sb3: total_steps must be >= 1, got {total_steps}")
    model = make_sb3(algo, env, seed, total_steps=total_steps, **overrides)
    return model, _learn(model, total_steps, on_episode, with_unfinished)


def fine_tune_sb3(
    algo: str,
    path: str | os.PathLike[str],
    env: gymnasium.Env,
    total_steps: int,
    seed: int,
    on_episode: Callable[[EpisodeRecord], None] | None = None,
) -> tuple[Any, list[EpisodeRecord]]:
    """Load a pre-trained ``algo`` model and go on learning on ``env`` with its own
    ``learn`` for exactly ``total_steps`` steps (settings of :data:`FINE_TUNE`)."""
    if total_steps < 1:
        raise ValueError(f"fine_tune_sb3: total_steps must be >= 1, got {total_steps}")
    model = load_sb3(algo, path, env, seed, total_steps=total_steps, **FINE_TUNE[algo])
    return model, _learn(model, total_steps, on_episode)


def run_sb3_episodes(
    model: Any,
    env: gymnasium.Env,
    episodes: int,
    reset_seeds: Sequence[int] | None = None,
    deterministic: bool = False,
) -> list[EpisodeRecord]:
    """Run ``model``'s policy on ``env`` for ``episodes`` episodes without learning.

    Episode i resets with ``reset_seeds[i]`` (default i). MaskablePPO acts only
    among ``env.action_masks()``. The policy is sampled by default: a situation of
    the house recurs in several places, and the argmax of a fixed policy can loop
    where its samples do not (as the sampled π_ab it is compared with). The samples
    come from the model's generator, seeded by :func:`load_sb3`.
    """
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 0:
        raise ValueError(f"run_sb3_episodes: episodes must be an int >= 0, got {episodes!r}")
    if reset_seeds is not None and len(reset_seeds) < episodes:
        raise ValueError(
            f"run_sb3_episodes: {len(reset_seeds)} reset seeds for {episodes} episodes"
        )
    masked = isinstance(model, _algo_class("maskable_ppo"))
    records = []
    for i in range(episodes):
        seed = int(reset_seeds[i]) if reset_seeds is not None else i
        obs, info = env.reset(seed=seed)
        total, terminated, truncated = 0.0, False, False
        while not (terminated or truncated):
            kwargs = {"action_masks": env.action_masks()} if masked else {}
            action, _ = model.predict(obs, deterministic=deterministic, **kwargs)
            obs, reward, terminated, truncated, info = env.step(int(action))
            total += float(reward)
        record = _record(i, total, info, bool(truncated and not terminated))
        records.append(replace(record, seed=seed))
    return records
