"""The learning benchmark: its criterion on hand-made curves, and a tiny real run."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from wrra.baselines.agents import oracle_path_length
from wrra.bench.learning import (
    ABLATION,
    HAND_WRITTEN_HOUSES,
    run_learning_benchmark,
    run_transfer_study,
    steps_to_criterion,
)
from wrra.bench.schema import EpisodeRow
from wrra.errors import ConfigError
from wrra.relational.config import SarsaConfig


def test_every_ablation_variant_is_a_valid_config_that_changes_the_default():
    assert ABLATION["default"] == ()
    for name, overrides in ABLATION.items():
        config = replace(SarsaConfig(), **dict(overrides))
        if name != "default":
            assert config != SarsaConfig(), name
            for field, value in overrides:
                assert getattr(SarsaConfig(), field) != value, (name, field)


def _rows(successes, behaviors):
    rows, steps = [], 0
    for i, (s, b) in enumerate(zip(successes, behaviors, strict=True)):
        steps += b
        rows.append(
            EpisodeRow("m", 0, "h", i, bool(s), b, 0, 1.0, 1.0, float(s), 0.0, steps, "target", 0)
        )
    return rows


def test_criterion_needs_both_success_and_few_behaviors():
    # Window 2: episodes (3, 4) are the first pair with both successes and a mean of
    # behaviors (5 + 5) / 2 = 5 <= 1.2 * 4.5 = 5.4.
    rows = _rows([1, 0, 1, 1, 1], [10, 9, 5, 5, 5])
    episodes, steps = steps_to_criterion(rows, 4.5, success=1.0, slack=0.2, window=2)
    assert episodes == 4 and steps == 10 + 9 + 5 + 5
    # Never fast enough: infinite.
    slow = _rows([1, 1, 1], [9, 9, 9])
    assert steps_to_criterion(slow, 4.5, 1.0, 0.2, 2) == (math.inf, math.inf)
    assert steps_to_criterion(rows[:1], 4.5, 1.0, 0.2, 2) == (math.inf, math.inf)


def test_tiny_learning_benchmark_reports_every_part():
    report = run_learning_benchmark(
        seeds=1,
        paper_episodes=3,
        target_houses=1,
        target_episodes=2,
        source_episodes=2,
        source_houses=2,
        jobs=1,
        backend="serial",
        progress=False,
    )
    text = str(report)
    assert "## Paper house" in text and "## Transfer" in text and "## Learner cost" in text
    assert report.figures["failed_runs"] == 0
    assert report.figures["paper"]["oracle_behaviors"] == 4.0  # the case-study route
    assert 0.0 <= report.figures["jumpstart"]["rate"] <= 1.0
    assert report.figures["cost"]["steps"] > 0


def test_tiny_transfer_study_reports_each_variant_and_family(tmp_path):
    report = run_transfer_study(
        variants=("default", "renaming-phi"),
        seeds=1,
        source_episodes=3,
        source_houses=2,
        houses_per_family=1,
        houses=(HAND_WRITTEN_HOUSES[1],),
        target_episodes=6,
        zero_shot_episodes=2,
        backend="serial",
        progress=False,
        out_dir=tmp_path,
    )
    assert report.figures["failed_runs"] == 0
    figures = report.figures["variants"]
    assert set(figures) == {"default", "renaming-phi", "paper-policy"}
    # every held-out family is a target, reported on its own, and the hand-written house
    families = {"eval", "stress", "large", "grid", "grid3x3"}
    assert set(figures["paper-policy"]) == families
    for variant in ("default", "renaming-phi"):
        assert set(figures[variant]) == families
        for family in families:
            fig = figures[variant][family]
            assert set(fig) >= {"zero-shot_spl", "transfer_spl", "spl_1_5", "spl_6_10"}
            assert "spl_11_15" not in fig  # only 6 target episodes
            assert 0.0 <= fig["spl_1_5"] <= 1.0
            assert fig["houses"] == 1
    assert figures["paper-policy"]["grid3x3"]["policy_success"] == 1.0
    text = str(report)
    assert "| renaming-phi | grid3x3 (1) |" in text
    assert (tmp_path / "study.md").read_text(encoding="utf-8") == text + "\n"
    # each variant's source policy was saved, with the variant's φ in its metadata
    policy = json.loads((tmp_path / "policies/renaming-phi/seed-0/policy.json").read_text())
    assert policy["metadata"]["config"]["abstraction"] == "renaming"


def test_unknown_variant_is_refused():
    with pytest.raises(ConfigError, match="unknown variant"):
        run_transfer_study(variants=("nope",), progress=False)


def test_the_targets_are_the_chosen_houses_of_the_chosen_families(tmp_path):
    run_transfer_study(
        variants=("default",),
        source_episodes=1,
        source_houses=1,
        houses_per_family=2,
        houses=(),
        families=("grid",),
        first_house=3,
        target_episodes=1,
        zero_shot_episodes=1,
        backend="serial",
        progress=False,
        out_dir=tmp_path,
    )
    rows = json.loads((tmp_path / "results.json").read_text(encoding="utf-8"))["rows"]
    targets = {r["house"] for r in rows if r["phase"] == "target"}
    assert targets == {"grid/3", "grid/4"}


def test_the_source_family_is_never_a_target():
    with pytest.raises(ConfigError, match=r"families \['train'\]: targets come from held-out"):
        run_transfer_study(families=("eval", "train"), progress=False)


def test_hand_written_houses_are_valid_and_solvable():
    from wrra.envs.presets import load_layout

    ranch, grid = (load_layout(p) for p in HAND_WRITTEN_HOUSES)
    assert (len(ranch.rooms), len(ranch.doors)) == (10, 9)
    assert (len(grid.rooms), len(grid.doors)) == (9, 12)
    for layout in (ranch, grid):
        assert math.isfinite(oracle_path_length(layout)) and oracle_path_length(layout) > 0


def test_cli_ablation_rejects_an_unknown_variant(capsys):
    from wrra.cli import main

    assert main(["bench", "learning", "--ablation", "--variants", "default", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown variant(s) ['nope']" in err and "renaming-phi" in err
