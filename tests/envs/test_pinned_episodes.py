"""The same seeds give the same trajectories as the pinned reference episodes."""

from __future__ import annotations

import json

import pytest
from pinned_episodes import PINS, SEEDS, record

from wrra.envs.registration import ENV_IDS

_PINNED = json.loads(PINS.read_text())


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("seed", SEEDS)
def test_episode_matches_its_pin(env_id: str, seed: int) -> None:
    assert record(env_id, seed) == _PINNED[f"{env_id}@{seed}"]
