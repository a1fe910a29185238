"""Short reference episodes per env id, pinned so a refactor cannot change behaviour unseen.

Each episode: ``reset(seed=...)``, then up to ``STEPS`` behaviors chosen by a seeded
generator among ``info["valid_behaviors"]``. A change that alters physics or perception on
purpose rewrites the pins in the same commit, with ``python tests/envs/pinned_episodes.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium
import numpy as np

import wrra  # noqa: F401  (registers the ids)
from wrra.envs.registration import ENV_IDS

PINS = Path(__file__).with_name("pinned_episodes.json")
STEPS = 12
SEEDS = (0, 1)


def record(env_id: str, seed: int) -> list[dict]:
    """The steps of one reference episode as plain JSON values."""
    env = gymnasium.make(env_id)
    try:
        situation, info = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        steps = [{"situation": str(situation), "layout": str(info["layout"])}]
        for _ in range(STEPS):
            valid = sorted(str(b) for b in info["valid_behaviors"])
            if not valid:
                break
            behavior = valid[int(rng.integers(len(valid)))]
            situation, reward, terminated, truncated, info = env.step(behavior)
            steps.append(
                {
                    "behavior": behavior,
                    "situation": str(situation),
                    "reward": float(reward),
                    "terminated": bool(terminated),
                    "truncated": bool(truncated),
                    "ticks": int(info["ticks"]),
                    "path_length": round(float(info["path_length"]), 6),
                }
            )
            if terminated or truncated:
                break
        return steps
    finally:
        env.close()


def record_all() -> dict[str, list[dict]]:
    return {f"{env_id}@{seed}": record(env_id, seed) for env_id in ENV_IDS for seed in SEEDS}


if __name__ == "__main__":
    PINS.write_text(json.dumps(record_all(), ensure_ascii=False, indent=1) + "\n")
    print(f"wrote {PINS}")
