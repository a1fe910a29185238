"""Curves over seeds computed by hand, their freedom from length bias, and the PNG files."""

from __future__ import annotations

import numpy as np
import pytest

from wrra.bench.plots import choose_xscale, curve_bands, plot_curves, plot_learning_curve
from wrra.bench.schema import EpisodeRow
from wrra.errors import ConfigError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
T_975_1 = 12.7062047


def rows_of(method, seed, behaviors, successes, house="h", phase="target"):
    steps = np.cumsum(behaviors).tolist()
    return [
        EpisodeRow(
            method=method,
            seed=seed,
            house=house,
            episode=i,
            success=bool(s),
            behaviors=int(b),
            ticks=10,
            path_length=4.0,
            oracle_length=3.0,
            spl=0.75 if s else 0.0,
            return_=0.0,
            behavior_steps=int(x),
            phase=phase,
            wall_time=0.0,
        )
        for i, (b, x, s) in enumerate(zip(behaviors, steps, successes, strict=True))
    ]


def test_curve_bands_by_hand():
    rows = rows_of("m", 0, [2, 2], [0, 1]) + rows_of("m", 1, [2, 4, 1], [1, 1, 0])
    (band,) = curve_bands(rows)
    assert band.method == "m"
    # aligned by episode; seed 0 has two episodes, so the curve has two points
    assert band.x == pytest.approx([2, (4 + 6) / 2])
    assert band.n.tolist() == [2, 2]
    assert band.mean == pytest.approx([0.5, 1.0])
    # sd(0, 1) / sqrt(2) = 0.5; at episode 1 both seeds are 1
    assert band.high[0] - band.mean[0] == pytest.approx(T_975_1 * 0.5, rel=1e-6)
    assert band.low[1] == pytest.approx(1.0) and band.high[1] == pytest.approx(1.0)


def test_curve_bands_average_houses_smooth_and_skip_source_rows():
    rows = (
        rows_of("m", 0, [1, 2], [0, 1], house="a")
        + rows_of("m", 0, [1, 2], [1, 1], house="b")
        + rows_of("m", 0, [1, 2], [0, 0], house="src", phase="source")
    )
    (band,) = curve_bands(rows)
    assert band.mean == pytest.approx([0.5, 1.0])
    assert band.n.tolist() == [1, 1] and np.isnan(band.low).all()
    (smoothed,) = curve_bands(rows_of("m", 0, [1, 2], [0, 1]), window=2)
    assert smoothed.mean == pytest.approx([0.0, 0.5])
    (spl,) = curve_bands(rows_of("m", 0, [1, 2], [0, 1]), metric="spl")
    assert spl.mean == pytest.approx([0.0, 0.75])
    (episodes,) = curve_bands(rows_of("m", 0, [5, 7], [0, 1]), x="episode")
    assert episodes.x == pytest.approx([1, 2])


def test_total_steps_shift_each_seed_by_its_source_share():
    rows = rows_of("t", 0, [1, 1], [1, 1]) + rows_of("t", 1, [1, 1], [1, 1])
    (band,) = curve_bands(rows, x="total_steps", offsets={("t", 0): 100.0, ("t", 1): 300.0})
    assert band.x == pytest.approx([201, 202])


def test_runs_that_end_early_or_run_long_bias_no_point():
    # One seed always succeeds in 3 steps, the other always fails in 12: on a common
    # step axis the long failing run would be alone at the right end. Aligned by
    # episode, every point is over both seeds.
    rows = rows_of("m", 0, [3] * 20, [1] * 20) + rows_of("m", 1, [12] * 20, [0] * 20)
    (band,) = curve_bands(rows)
    assert band.mean == pytest.approx(np.full(20, 0.5))
    assert band.n.tolist() == [2] * 20


def test_a_step_budget_curve_stops_where_the_shortest_run_does():
    # SB3-like runs: a fixed step budget, so the number of episodes differs.
    rows = rows_of("m", 0, [2] * 10, [1] * 10) + rows_of("m", 1, [5] * 4, [0] * 4)
    (band,) = curve_bands(rows)
    assert len(band.x) == 4 and band.n.tolist() == [2] * 4
    assert band.mean == pytest.approx(np.full(4, 0.5))


@pytest.mark.parametrize("p", [0.0, 0.3, 0.7, 1.0])
def test_a_fixed_policy_plots_flat_within_its_band(p):
    # A policy that does not learn: success with probability p in every episode, and
    # failures last four times longer (they run to the truncation).
    rng = np.random.default_rng(11)
    rows = []
    for seed in range(5):
        for house in ("a", "b", "c"):
            ok = rng.random(40) < p
            rows += rows_of("fixed", seed, np.where(ok, 3, 12), ok, house=house)
    (band,) = curve_bands(rows, window=5)
    inside = (band.low - 1e-9 <= p) & (p <= band.high + 1e-9)
    if p in (0.0, 1.0):
        assert band.mean == pytest.approx(np.full(40, p))
    else:
        assert inside.mean() >= 0.9  # a 95% band holds p at nearly every point
        third = len(band.mean) // 3
        # no drift along the axis: the start and the end agree within the noise
        assert abs(band.mean[:third].mean() - band.mean[-third:].mean()) < 0.1


def test_log_x_when_budgets_differ_by_orders_of_magnitude():
    small = rows_of("tabular", 0, [2] * 10, [1] * 10)
    big = rows_of("deep", 0, [50] * 40, [0] * 40)
    assert choose_xscale(curve_bands(small + big)) == "log"
    assert choose_xscale(curve_bands(small)) == "linear"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"x": "ticks"}, "x must be one of"), ({"metric": "colour"}, "metric must be one of")],
)
def test_curve_bands_rejects_bad_settings(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        curve_bands(rows_of("m", 0, [1, 2], [0, 1]), **kwargs)


def test_plot_curves_draws_small_multiples_to_a_png(tmp_path):
    rows = []
    for seed in range(3):
        rows += rows_of("scratch", seed, [3, 3, 3, 3], [0, 0, 1, 1])
        rows += rows_of("transfer", seed, [1, 1, 1, 1], [1, 1, seed % 2, 1])
        rows += rows_of("oracle", seed, [1, 1, 1, 1], [1, 1, 1, 1])
        rows += rows_of("lonely", seed, [1, 1], [0, 1])
    families = {"learners": ("scratch", "transfer"), "fixed": ("oracle",)}
    path = plot_curves(rows, tmp_path / "plots" / "curves.png", window=2, families=families)
    assert path.read_bytes().startswith(PNG_SIGNATURE)
    assert [p.name for p in path.parent.iterdir()] == ["curves.png"]  # no temp file left
    log_path = plot_curves(rows, tmp_path / "log.png", metrics=("success",), xscale="log")
    assert log_path.read_bytes().startswith(PNG_SIGNATURE)
    with pytest.raises(ConfigError, match="xscale"):
        plot_curves(rows, tmp_path / "x.png", xscale="cubic")


def test_plot_curves_needs_rows_of_the_phase(tmp_path):
    rows = rows_of("m", 0, [1, 2], [0, 1], phase="source")
    with pytest.raises(ConfigError, match="no rows of phase 'target'"):
        plot_curves(rows, tmp_path / "c.png")
    assert not (tmp_path / "c.png").exists()


def test_plot_learning_curve_accepts_rows_or_mappings(tmp_path):
    rng = np.random.default_rng(3)
    records = [{"success": bool(rng.random() < 0.5), "behaviors": 3} for _ in range(25)]
    path = plot_learning_curve(records, tmp_path / "lc.png", window=5)
    assert path.read_bytes().startswith(PNG_SIGNATURE)
    path = plot_learning_curve(rows_of("m", 0, [1, 2], [0, 1]), tmp_path / "rows.png")
    assert path.read_bytes().startswith(PNG_SIGNATURE)
    with pytest.raises(ConfigError, match="record 1 has no 'behaviors'"):
        plot_learning_curve([{"success": 1, "behaviors": 2}, {"success": 0}], tmp_path / "x.png")
    with pytest.raises(ConfigError, match="no records"):
        plot_learning_curve([], tmp_path / "x.png")
