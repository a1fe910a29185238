"""The per-method summary: Taylor & Stone's metrics on hand-made curves, and its table."""

from __future__ import annotations

import math

import pytest
from _rows import run
from scipy import stats

from wrra.bench.schema import ResultsFormatError
from wrra.bench.summary import summarize, write_summary_md

T_975_1 = 12.7062047  # t quantile, 1 degree of freedom, from a printed table
BASELINES = {"transfer": "scratch"}


def _two_methods():
    return (
        run("scratch", 0, [0, 0, 1, 1], [5, 4, 3, 2])
        + run("scratch", 1, [0, 1, 1, 1], [6, 3, 2, 2])
        + run("transfer", 0, [1, 1], [10, 20], house="src", phase="source", ticks=[100, 200])
        + run("transfer", 1, [1], [40], house="src", phase="source", ticks=[500])
        + run("transfer", 0, [1, 1, 1, 1], [2, 2, 2, 2])
        + run("transfer", 1, [0, 1, 1, 1], [3, 2, 2, 2])
    )


def test_summary_on_hand_made_runs():
    scratch, transfer = summarize(_two_methods(), threshold=1.0, window=2, baselines=BASELINES)
    assert (scratch.method, transfer.method) == ("scratch", "transfer")
    assert scratch.seeds == (0, 1) and scratch.episodes == 8 and scratch.houses == 1

    # success rate per seed .5 and .75; sd/sqrt(2) = .125
    assert scratch.success_rate.mean == pytest.approx(0.625)
    assert scratch.success_rate.half_width == pytest.approx(T_975_1 * 0.125, rel=1e-6)
    assert scratch.behaviors.mean == pytest.approx((3.5 + 3.25) / 2)
    assert scratch.spl.mean == pytest.approx(0.75 * 0.625)
    # the last two episodes both succeed first at steps 14 (seed 0) and 11 (seed 1)
    assert scratch.target_steps.mean == pytest.approx(12.5)
    assert scratch.total_steps.mean == pytest.approx(12.5)  # no source cost
    assert scratch.threshold_reached == 2
    assert scratch.asymptotic.mean == pytest.approx(1.0)
    assert scratch.first_success.mean == pytest.approx(0.0)
    assert scratch.jumpstart is None and scratch.baseline is None
    assert scratch.time_to_threshold_ratio is None and scratch.total_reward_ratio is None
    assert scratch.source_behavior_steps.mean == 0.0

    assert transfer.baseline == "scratch"
    assert transfer.first_success.mean == pytest.approx(0.5)  # absolute: 1 and 0
    assert transfer.episodes == 8  # source rows are not target episodes
    assert transfer.source_behavior_steps.mean == pytest.approx((30 + 40) / 2)
    assert transfer.source_ticks.mean == pytest.approx((300 + 500) / 2)


def test_jumpstart_is_the_difference_to_the_same_learner_without_transfer():
    rows = (
        run("scratch", 0, [1, 0], [1, 1])
        + run("scratch", 1, [0, 0], [1, 1])
        + run("transfer", 0, [1, 1], [1, 1])
        + run("transfer", 1, [1, 0], [1, 1])
    )
    scratch, transfer = summarize(rows, threshold=1.0, window=1, baselines=BASELINES)
    # paired by seed: 1 - 1 = 0 and 1 - 0 = 1
    assert transfer.jumpstart.mean == pytest.approx(0.5)
    assert transfer.jumpstart.half_width == pytest.approx(T_975_1 * 0.5, rel=1e-6)
    # the absolute first-episode success is a column of its own
    assert transfer.first_success.mean == pytest.approx(1.0)
    assert scratch.first_success.mean == pytest.approx(0.5)


def test_target_and_total_steps_charge_each_house_its_share_of_the_source():
    rows = (
        run("transfer", 0, [1] * 3, [100, 200, 100], house="src", phase="source")  # 400 steps
        + run("transfer", 0, [0, 1, 1], [5, 3, 2], house="a")  # threshold at 10
        + run("transfer", 0, [1, 1], [4, 4], house="b")  # threshold at 8
        + run("scratch", 0, [0, 0, 0, 1, 1], [9, 9, 9, 5, 5], house="a")  # at 37
        + run("scratch", 0, [0, 1, 1], [9, 5, 5], house="b")  # at 19
    )
    by = {s.method: s for s in summarize(rows, threshold=1.0, window=2, baselines=BASELINES)}
    scratch, transfer = by["scratch"], by["transfer"]
    assert transfer.target_steps.mean == pytest.approx((10 + 8) / 2)
    # 400 source steps over 2 target houses: 200 more per house
    assert transfer.total_steps.mean == pytest.approx(9 + 200)
    assert scratch.target_steps.mean == pytest.approx((37 + 19) / 2)
    assert transfer.time_to_threshold_ratio == pytest.approx(28 / 9)
    # over the episodes both runs have: house a 3 episodes (2 vs 0), house b 2 (2 vs 1)
    assert transfer.total_reward_ratio == pytest.approx((2 + 2) / (0 + 1))


def test_a_zero_shot_method_is_charged_the_source_run_it_shares():
    rows = (
        run("transfer", 0, [1] * 2, [300, 100], house="src", phase="source")  # 400 steps
        + run("transfer", 0, [1, 1], [4, 4], house="a")
        + run("zero-shot", 0, [1, 1], [6, 6], house="a")
    )
    alone = {s.method: s for s in summarize(rows, threshold=1.0, window=2)}
    assert alone["zero-shot"].source_behavior_steps.mean == 0
    by = {
        s.method: s
        for s in summarize(rows, threshold=1.0, window=2, source_of={"zero-shot": "transfer"})
    }
    shot = by["zero-shot"]
    assert shot.source_behavior_steps.mean == 400 == by["transfer"].source_behavior_steps.mean
    assert shot.target_steps.mean == 12
    assert shot.total_steps.mean == 12 + 400  # one target house carries all of it


def test_ratios_when_a_learner_never_reaches_the_threshold():
    rows = run("scratch", 0, [0, 0], [1, 1]) + run("transfer", 0, [1, 1], [1, 1])
    scratch, transfer = summarize(rows, threshold=1.0, window=1, baselines=BASELINES)
    assert scratch.target_steps.mean == math.inf
    assert transfer.time_to_threshold_ratio == math.inf
    assert transfer.total_reward_ratio == math.inf
    rows = run("scratch", 0, [1, 1], [1, 1]) + run("transfer", 0, [0, 0], [1, 1])
    _, transfer = summarize(rows, threshold=1.0, window=1, baselines=BASELINES)
    assert transfer.time_to_threshold_ratio == 0.0
    assert transfer.total_reward_ratio == 0.0


def test_a_baseline_that_did_not_run_gives_no_transfer_metrics():
    (transfer,) = summarize(run("transfer", 0, [1], [1]), baselines=BASELINES)
    assert transfer.baseline is None and transfer.jumpstart is None
    assert transfer.first_success.mean == 1.0


def test_summary_averages_houses_within_a_seed_and_keeps_never_as_infinite():
    rows = (
        run("m", 0, [1, 1], [1, 1], house="a")
        + run("m", 0, [0, 1], [1, 1], house="b")
        + run("m", 1, [0, 0], [1, 1], house="a")
    )
    (s,) = summarize(rows, threshold=1.0, window=1)
    # seed 0: houses .. 1.0 and .5 -> .75; seed 1: 0
    assert s.success_rate.mean == pytest.approx((0.75 + 0.0) / 2)
    assert s.target_steps.mean == math.inf
    assert s.threshold_reached == 1


def test_intervals_are_student_t_over_seeds():
    rows = [r for seed, ok in enumerate([1, 0, 1, 1]) for r in run("m", seed, [ok], [1])]
    (s,) = summarize(rows)
    values = [1.0, 0.0, 1.0, 1.0]
    low, high = stats.t.interval(0.95, 3, loc=0.75, scale=stats.sem(values))
    assert (s.success_rate.low, s.success_rate.high) == pytest.approx((low, high))


def test_summary_measure_spl_and_errors():
    (s,) = summarize(run("m", 0, [0, 1], [1, 1]), measure="spl", threshold=0.75, window=1)
    assert s.asymptotic.mean == pytest.approx(0.75)
    assert s.target_steps.mean == 2.0
    with pytest.raises(ValueError, match="unknown measure"):
        summarize([], measure="reward")
    with pytest.raises(ResultsFormatError, match="episode numbers repeat"):
        summarize(run("m", 0, [1], [1]) + run("m", 0, [1], [1]))


def test_summary_markdown_has_one_row_per_method_and_a_legend(tmp_path):
    rows = _two_methods() + run("never", 0, [0, 0], [1, 1]) + run("never", 1, [1, 1], [1, 1])
    summaries = summarize(rows, threshold=1.0, window=2, baselines=BASELINES)
    path = write_summary_md(summaries, tmp_path / "summary.md", extra="## More\n\ntext")
    text = path.read_text()
    table = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(table) == 1 + 3  # header and three methods
    header = table[0]
    for column in ("first-episode success", "jumpstart", "target steps to 1", "total steps to 1"):
        assert column in header
    transfer = next(line for line in table if line.startswith("| transfer "))
    assert "| 0.50 ± " in transfer  # first-episode success and jumpstart
    assert "| 35 ± " in transfer  # source steps
    never = next(line for line in table if line.startswith("| never "))
    assert "∞ (1/2 reached)" in never
    assert "`transfer` − `scratch`" in text
    assert "last 2 episodes" in text
    assert text.rstrip().endswith("## More\n\ntext")
