"""The examples run as a user would run them, with a tiny budget."""

from __future__ import annotations

import importlib.util
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_train_two_level_example(tmp_path):
    result = _load("train_two_level").main(
        ["--episodes", "4", "--target-episodes", "2", "--out", str(tmp_path)]
    )
    assert (tmp_path / "policy.json").exists() and (tmp_path / "q_abstract.json").exists()
    assert 0.0 <= result["transfer_success"] <= 1.0
    assert result["transfer_behaviors"] >= 1


def test_sb3_flat_baseline_example():
    result = _load("sb3_flat_baseline").main(["--steps", "64", "--eval-episodes", "1"])
    assert set(result) == {"maskable_ppo_success", "dqn_success"}


def test_case_study_example():
    assert _load("case_study").main([]) is True
