"""An episode recorded with Gymnasium's RecordVideo, which the ``video`` extra enables."""

from __future__ import annotations

import gymnasium
import pytest
from gymnasium.wrappers import RecordVideo

import wrra  # noqa: F401  (registers the ids)

pytest.importorskip("moviepy", reason="the video extra is not installed")


def test_an_episode_records_to_mp4(tmp_path) -> None:
    env = RecordVideo(
        gymnasium.make("wrra/PaperHouse-v0", render_mode="rgb_array"),
        video_folder=str(tmp_path),
        episode_trigger=lambda episode: True,
        disable_logger=True,
    )
    _, info = env.reset(seed=0)
    for _ in range(4):
        _, _, terminated, truncated, info = env.step(sorted(info["valid_behaviors"], key=str)[0])
        if terminated or truncated:
            break
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1
    assert videos[0].stat().st_size > 1000
