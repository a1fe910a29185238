"""The step-cost micro-benchmark's input stream (its timings are not unit-tested)."""

from __future__ import annotations

import pytest

from wrra.relational.bench import make_stream, sarsa_step_cost


def test_stream_is_seeded_and_well_formed() -> None:
    first, second = make_stream(300, seed=4), make_stream(300, seed=4)
    assert first == second
    assert first != make_stream(300, seed=5)
    for situation, valid, reward, done in first:
        assert valid == sorted(valid, key=str) and valid
        assert reward == (10.0 if done else -1.0)
        assert situation.is_ground


def test_stream_episodes_last_5_to_30_steps() -> None:
    ends = [i for i, (_, _, _, done) in enumerate(make_stream(2000, seed=1)) if done]
    lengths = [b - a for a, b in zip([-1, *ends], ends, strict=False)]
    assert len(lengths) > 50
    assert min(lengths) >= 5 and max(lengths) <= 30


def test_step_cost_needs_two_steps() -> None:
    with pytest.raises(ValueError, match="at least 2"):
        sarsa_step_cost(1)
