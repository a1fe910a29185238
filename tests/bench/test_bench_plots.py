"""Curves over seeds computed by hand, and the PNG files drawn from them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wrra.bench.plots import curve_bands, plot_curves, plot_learning_curve
from wrra.bench.results import EpisodeRow
from wrra.errors import ConfigError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
T_975_1 = 12.7062047


def rows_of(method, seed, steps, successes, house="h", phase="target"):
    return [
        EpisodeRow(
            method=method,
            seed=seed,
            house=house,
            episode=i,
            success=bool(s),
            behaviors=1,
            ticks=10,
            path_length=4.0,
            oracle_length=3.0,
            spl=0.75 if s else 0.0,
            return_=0.0,
            behavior_steps=x,
            phase=phase,
            wall_time=0.0,
        )
        for i, (x, s) in enumerate(zip(steps, successes, strict=True))
    ]


def test_curve_bands_by_hand():
    rows = rows_of("m", 0, [2, 4], [0, 1]) + rows_of("m", 1, [2, 6], [1, 1])
    (band,) = curve_bands(rows, points=3)
    assert band.method == "m"
    assert band.x == pytest.approx([2, 4, 6])
    # seed 0 ends at x = 4, so only seed 1 is left at x = 6
    assert band.n.tolist() == [2, 2, 1]
    assert band.mean == pytest.approx([0.5, 1.0, 1.0])
    # sd(0, 1) / sqrt(2) = 0.5; at x = 4 both seeds are 1
    assert band.high[0] - band.mean[0] == pytest.approx(T_975_1 * 0.5, rel=1e-6)
    assert band.low[1] == pytest.approx(1.0) and band.high[1] == pytest.approx(1.0)
    assert math.isnan(band.low[2]) and math.isnan(band.high[2])


def test_curve_bands_interpolate_average_houses_and_smooth():
    rows = (
        rows_of("m", 0, [1, 3], [0, 1], house="a")
        + rows_of("m", 0, [1, 3], [1, 1], house="b")
        + rows_of("m", 0, [1, 3], [0, 0], house="src", phase="source")
    )
    (band,) = curve_bands(rows, points=3)
    # house a: 0, .5, 1; house b: 1, 1, 1 -> the seed's mean; source rows ignored
    assert band.mean == pytest.approx([0.5, 0.75, 1.0])
    assert band.n.tolist() == [1, 1, 1]
    (smoothed,) = curve_bands(rows_of("m", 0, [1, 3], [0, 1]), window=2, points=2)
    assert smoothed.mean == pytest.approx([0.0, 0.5])
    (spl,) = curve_bands(rows_of("m", 0, [1, 3], [0, 1]), metric="spl", points=2)
    assert spl.mean == pytest.approx([0.0, 0.75])


def test_curve_bands_one_line_per_method_on_episodes_or_a_log_grid():
    rows = rows_of("a", 0, [5, 9, 20], [0, 1, 1]) + rows_of("b", 0, [1, 100], [0, 1])
    a, b = curve_bands(rows, x="episode", points=3)
    assert (a.method, b.method) == ("a", "b")
    assert a.x == pytest.approx([0, 1, 2]) and a.mean == pytest.approx([0, 1, 1])
    assert b.x == pytest.approx([0, 0.5, 1]) and b.mean == pytest.approx([0, 0.5, 1])
    _, logb = curve_bands(rows, points=3, spacing="log")
    assert logb.x == pytest.approx([1, 10, 100])
    assert logb.mean[1] == pytest.approx(9 / 99)  # linear interpolation in x


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"x": "ticks"}, "x must be one of"),
        ({"metric": "colour"}, "metric must be one of"),
        ({"points": 1}, "points"),
        ({"x": "episode", "spacing": "log"}, "log grid needs x > 0"),
    ],
)
def test_curve_bands_rejects_bad_settings(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        curve_bands(rows_of("m", 0, [1, 2], [0, 1]), **kwargs)


def test_plot_curves_writes_a_png(tmp_path):
    rows = []
    for seed in range(3):
        rows += rows_of("scratch", seed, [3, 6, 9, 12], [0, 0, 1, 1])
        rows += rows_of("transfer", seed, [1, 2, 3, 4], [1, 1, seed % 2, 1])
    path = plot_curves(rows, tmp_path / "plots" / "curves.png", window=2)
    assert path.read_bytes().startswith(PNG_SIGNATURE)
    assert [p.name for p in path.parent.iterdir()] == ["curves.png"]  # no temp file left
    log_path = plot_curves(rows, tmp_path / "log.png", metrics=("success",), xscale="log")
    assert log_path.read_bytes().startswith(PNG_SIGNATURE)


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
