"""Gymnasium registration of the wrra ids (idempotent, no heavy imports)."""

from __future__ import annotations

import gymnasium

ENV_IDS: tuple[str, ...] = ("wrra/PaperHouse-v0", "wrra/House-v0", "wrra/HouseEval-v0")

_ENTRY_POINT = "wrra.envs.house_env:HouseEnv"

_KWARGS: dict[str, dict[str, object]] = {
    "wrra/PaperHouse-v0": {"layout": "paper", "target": "Kitchen", "world_config": "ideal"},
    "wrra/House-v0": {"family": "train", "world_config": "realistic"},
    "wrra/HouseEval-v0": {"family": "eval", "world_config": "realistic"},
}


def register_envs() -> None:
    """Register every wrra id once; calling it again changes nothing."""
    for env_id in ENV_IDS:
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=_ENTRY_POINT, kwargs=dict(_KWARGS[env_id]))
