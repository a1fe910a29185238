"""The step-cost micro-benchmark runs and reports consistent figures."""

from __future__ import annotations

import pytest

from wrra.relational.bench import make_stream, sarsa_step_cost


def test_stream_is_seeded_and_well_formed() -> None:
    first, second = make_stream(300, seed=4), make_stream(300, seed=4)
    assert first == second
    assert any(done for _, _, _, done in first)
    for situation, valid, reward, done in first:
        assert valid == sorted(valid, key=str) and valid
        assert reward == (10.0 if done else -1.0)
        assert situation.is_ground


def test_step_cost_reports_times_and_ratios() -> None:
    result = sarsa_step_cost(400, repeat=1)
    for prefix in ("", "fresh_"):
        ref = result[prefix + "reference_us"]
        assert ref > 0
        assert result[prefix + "two_level_ratio"] == pytest.approx(
            result[prefix + "two_level_us"] / ref
        )
        assert result[prefix + "ground_ratio"] == pytest.approx(result[prefix + "ground_us"] / ref)
    with pytest.raises(ValueError, match="at least 2"):
        sarsa_step_cost(1)
